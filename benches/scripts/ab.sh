#!/usr/bin/env bash
# Two builds timed in alternation, for changes of a few per cent on a noisy shared host:
# ROUNDS rounds of `qp-dual solve FILE --repeat 1500` with A then B, and per build the
# lowest, the lower quartile and the median of the rounds' median solve_ns (the host's speed
# swings within minutes; the lowest rounds are its quiet moments). One problem per file
# argument (FILE.json[:INDEX]).
# usage: benches/scripts/ab.sh ROUNDS BIN_A BIN_B FILE.json[:INDEX] ...
set -eu
. "$(dirname "$0")/common.sh"
rounds=$1; a=$2; b=$3; shift 3
for arg in "$@"; do
  f=${arg%%:*}; k=0; [ "$arg" != "$f" ] && k=${arg##*:}
  one=$(mktemp --suffix=.json)
  one_problem "$arg" "$one"
  median() { "$1" solve "$one" --repeat 1500 | python3 -c "import json,sys; print(json.load(sys.stdin)['solve_ns']['median'])"; }
  ra=(); rb=()
  for _ in $(seq "$rounds"); do ra+=("$(median "$a")"); rb+=("$(median "$b")"); done
  python3 -c "
import statistics as st, sys
a = sorted(map(float, sys.argv[1].split())); b = sorted(map(float, sys.argv[2].split()))
q = lambda v: v[len(v) // 4]
print('%-28s lowest A %7.0f B %7.0f B/A %.3f | lower quartile B/A %.3f | median B/A %.3f'
      % (sys.argv[3], a[0], b[0], b[0] / a[0], q(b) / q(a), st.median(b) / st.median(a)))" \
    "${ra[*]}" "${rb[*]}" "$(basename "$f" .json):$k"
  rm -f "$one"
done
