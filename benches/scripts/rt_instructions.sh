#!/usr/bin/env bash
# Instructions per cold solve of eiquadprog-rt (the fixed-size C++ anchor of the team's
# `compare` tool), counted as instructions.sh counts ours: callgrind, the count of 1100 solves
# less that of 100, over 1000. Built as `compare` builds it but for x86-64-v3 (AVX2 + FMA):
# valgrind cannot run AVX-512. Needs the compare tool's directory (for its to_txt.py) and the
# venv it makes on its first run (eiquadprog's headers and library), g++ and Eigen.
# usage: benches/scripts/rt_instructions.sh COMPARE_DIR FILE.json[:INDEX] ...
set -eu
here=$(cd "$(dirname "$0")" && pwd)
anchors=$1; shift
cache=${XDG_CACHE_HOME:-$HOME/.cache}/qp-anchors
py=$cache/venv/bin/python
[ -x "$py" ] || { echo "rt_instructions: run compare once first (it makes $cache/venv)" >&2; exit 2; }
pre=$(ls -d "$cache"/venv/lib/python3*/site-packages/cmeel.prefix | head -1)
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
count() {
  valgrind --tool=callgrind --callgrind-out-file=/dev/null "$1" "$2" < "$3" 2>&1 >/dev/null \
    | sed -n 's/.*Collected : \([0-9]*\).*/\1/p'
}
for arg in "$@"; do
  f=${arg%%:*}; k=0; [ "$arg" != "$f" ] && k=${arg##*:}
  PYTHONPATH=$anchors "$py" "$anchors/to_txt.py" "$f" "$k" > "$work/one.txt"
  read -r n me mi < "$work/one.txt"
  exe=$work/rt_${n}_${me}_${mi}
  [ -x "$exe" ] || g++ -O3 -march=x86-64-v3 -DNDEBUG -DRT_N="$n" -DRT_ME="$me" -DRT_MI="$mi" \
    -I"$pre/include" -I/usr/include/eigen3 "$here/rt_solves.cpp" -L"$pre/lib" -leiquadprog \
    -Wl,-rpath,"$pre/lib" -o "$exe"
  "$exe" 1 < "$work/one.txt" > "$work/check" \
    || { echo "rt_instructions: eiquadprog-rt did not solve $arg: $(cat "$work/check")" >&2; exit 1; }
  a=$(count "$exe" 100 "$work/one.txt"); b=$(count "$exe" 1100 "$work/one.txt")
  printf "%-34s %8d instructions per eiquadprog-rt solve\n" "$(basename "$f" .json):$k" $(( (b - a) / 1000 ))
done
