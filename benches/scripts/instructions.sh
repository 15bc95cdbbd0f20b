#!/usr/bin/env bash
# Instructions per cold solve (callgrind; independent of the machine's load) of one problem
# of a qp-json file: the difference between --repeat 1100 and --repeat 100, over 1000.
# With --by-phase, also where they go: each instruction address resolved through its inlined
# frames and the counts grouped by solver phase or kernel, as profile.sh groups perf samples
# (callgrind runs the AVX2 path; profile.sh shows the instruction set the host really runs).
# With --by-phase, KEEP=FILE keeps the last problem's per-address counts ("ADDRESS COUNT" lines).
# usage: [QP_ARGS="--precision f32"] benches/scripts/instructions.sh [--by-phase] QP_DUAL_BIN FILE.json[:INDEX] ...
set -eu
. "$(dirname "$0")/common.sh"
by_phase=
[ "$1" = --by-phase ] && { by_phase=1; shift; }
bin=$1; shift
work=$(mktemp -d)
trap '[ -n "${KEEP:-}" ] && cp "$work/costs" "$KEEP"; rm -rf "$work"' EXIT
# count N: instructions of `solve --repeat N`; with --by-phase, each address's own count
# (callgrind's self cost; the lines after calls= are inclusive and skipped) in $work/N.
count() {
  local out=/dev/null
  [ -n "$by_phase" ] && out="$work/cg.$1"
  valgrind --tool=callgrind --callgrind-out-file="$out" --dump-instr=yes --compress-pos=no \
    --compress-strings=no "$bin" solve "$work/one.json" --repeat "$1" ${QP_ARGS:-} 2>&1 >/dev/null \
    | sed -n 's/.*Collected : \([0-9]*\).*/\1/p'
  [ -z "$by_phase" ] || awk 'skip { skip = 0; next } /^calls=/ { skip = 1; next }
    /^0x/ { print $1, $3 }' "$work/cg.$1" > "$work/$1"
}
for arg in "$@"; do
  f=${arg%%:*}; k=0; [ "$arg" != "$f" ] && k=${arg##*:}
  one_problem "$arg" "$work/one.json"
  a=$(count 100); b=$(count 1100)
  printf "%-34s %8d instructions per solve\n" "$(basename "$f" .json):$k" $(( (b - a) / 1000 ))
  if [ -n "$by_phase" ]; then
    # (per solve: the counts of 1100 repeats less those of 100, over 1000)
    python3 - "$work" > "$work/costs" <<'EOF'
import collections, sys
d = collections.Counter()
for n, sign in (('1100', 1), ('100', -1)):
    for line in open(f'{sys.argv[1]}/{n}'):
        a, c = line.split()
        d[a] += sign * int(c)
for a, c in d.items():
    if c > 0:
        print(a, c // 1000)
EOF
    python3 "$(dirname "$0")/attribute.py" "$bin" "$work/costs" "instructions a solve (the counts below are rounded down per address)"
  fi
done
