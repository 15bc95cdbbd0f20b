#!/usr/bin/env bash
# The median of `qp-dual solve --repeat REPEAT` (default 3000) in each of RUNS processes in a
# row, on one problem: a host that runs solvers at one of two speeds from one process to the
# next (docs/benchmark-log.md, "The host runs every solver at one of two speeds") shows two
# clusters. Look before reading a compare round, whose every solver is one process.
# usage: [REPEAT=3000] benches/scripts/levels.sh QP_DUAL_BIN FILE.json[:INDEX] [RUNS]
set -eu
. "$(dirname "$0")/common.sh"
bin=$1; runs=${3:-12}
one=$(mktemp --suffix=.json); trap 'rm -f "$one"' EXIT
one_problem "$2" "$one"
for _ in $(seq "$runs"); do
  "$bin" solve "$one" --repeat "${REPEAT:-3000}" | python3 -c "
import json, sys; d = json.load(sys.stdin); print('%.2f' % (d['solve_ns']['median'] / 1000), end=' ')"
done
echo "(us, one process each)"
