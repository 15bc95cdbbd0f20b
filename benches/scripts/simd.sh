#!/usr/bin/env bash
# AVX2 against AVX-512 on each problem: ROUNDS rounds of `qp-dual solve FILE --repeat
# REPEAT` (default 3000) with `--simd avx2` then `--simd avx512`, and per problem the lowest
# of the rounds' minimum solve times, the median of their medians, and avx512 / avx2 of
# each. The data behind `SimdLevel::Auto`'s choice by size (`docs/benchmark-log.md`, "The
# stop of 795853e and 3c9d425"); with QP_ARGS="--precision f32", in f32. A level the CPU
# lacks falls back to the one below it.
# usage: [REPEAT=3000] [QP_ARGS=...] benches/scripts/simd.sh ROUNDS QP_DUAL_BIN FILE.json[:INDEX] ...
set -eu
. "$(dirname "$0")/common.sh"
rounds=$1; bin=$2; shift 2
one=$(mktemp --suffix=.json); trap 'rm -f "$one"' EXIT
for arg in "$@"; do
  f=${arg%%:*}; k=0; [ "$arg" != "$f" ] && k=${arg##*:}
  one_problem "$arg" "$one"
  for _ in $(seq "$rounds"); do
    for level in avx2 avx512; do
      printf "%s " "$level"
      "$bin" solve "$one" --repeat "${REPEAT:-3000}" --simd "$level" ${QP_ARGS:-} | python3 -c "
import json, sys; d = json.load(sys.stdin); print(d['solve_ns']['min'], d['solve_ns']['median'])"
    done
  done | python3 -c "
import statistics, sys
t = {'avx2': [], 'avx512': []}
for line in sys.stdin:
    level, lo, med = line.split(); t[level].append((int(lo), int(med)))
lo = {k: min(v)[0] / 1000 for k, v in t.items()}
med = {k: statistics.median(m for _, m in v) / 1000 for k, v in t.items()}
print('%-28s lowest avx2 %7.2f avx512 %7.2f ratio %.3f | median avx2 %7.2f avx512 %7.2f ratio %.3f' % (
    sys.argv[1], lo['avx2'], lo['avx512'], lo['avx512'] / lo['avx2'],
    med['avx2'], med['avx512'], med['avx512'] / med['avx2']))" "$(basename "$f" .json):$k"
done
