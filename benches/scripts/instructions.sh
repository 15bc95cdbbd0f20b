#!/usr/bin/env bash
# Instructions per cold solve (callgrind; independent of the machine's load) of one problem
# of a qp-json file: the difference between --repeat 1100 and --repeat 100, over 1000.
# usage: [QP_ARGS="--precision f32"] benches/scripts/instructions.sh QP_DUAL_BIN FILE.json[:INDEX] ...
set -eu
. "$(dirname "$0")/common.sh"
bin=$1; shift
for arg in "$@"; do
  f=${arg%%:*}; k=0; [ "$arg" != "$f" ] && k=${arg##*:}
  one=$(mktemp --suffix=.json)
  one_problem "$arg" "$one"
  count() {
    valgrind --tool=callgrind --callgrind-out-file=/dev/null "$bin" solve "$one" --repeat "$1" ${QP_ARGS:-} 2>&1 >/dev/null \
      | sed -n 's/.*Collected : \([0-9]*\).*/\1/p'
  }
  a=$(count 100); b=$(count 1100)
  printf "%-34s %8d instructions per solve\n" "$(basename "$f" .json):$k" $(( (b - a) / 1000 ))
  rm -f "$one"
done
