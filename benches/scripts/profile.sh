#!/usr/bin/env bash
# Where a cold solve's time goes, on the instruction set the solver really runs (callgrind,
# behind instructions.sh, cannot run AVX-512): perf samples (the cpu-clock software event,
# which needs no hardware counters) of `qp-dual solve FILE --repeat N`, each sample's address
# resolved through its inlined frames (addr2line), and the shares printed twice: by solver
# phase or kernel (the outermost frame of the solver that names one), and by innermost
# function. Needs perf, binutils and python3; a release build with debug info (the
# workspace's release profile has it).
# KEEP=FILE keeps the per-address sample counts ("ADDRESS COUNT" lines) for your own slicing.
# usage: [REPEAT=300000] [KEEP=FILE] benches/scripts/profile.sh QP_DUAL_BIN FILE.json[:INDEX] [qp-dual solve options]
set -eu
. "$(dirname "$0")/common.sh"
bin=$1; arg=$2; shift 2
work=$(mktemp -d)
trap '[ -n "${KEEP:-}" ] && cp "$work/costs" "$KEEP"; rm -rf "$work"' EXIT
one_problem "$arg" "$work/one.json"
perf record -q -e cpu-clock -F 20000 -o "$work/perf.data" \
  "$bin" solve "$work/one.json" --repeat "${REPEAT:-300000}" "$@" >/dev/null 2>&1
nm "$bin" > "$work/syms"
perf script -i "$work/perf.data" -F ip,sym,symoff,dso --no-demangle 2>/dev/null > "$work/samples"
# (each sample's address, from symbol + offset; samples outside the binary are counted apart)
python3 - "$bin" "$work" > "$work/costs" <<'EOF'
import sys
binary, work = sys.argv[1], sys.argv[2]
name = binary.rsplit('/', 1)[-1]
start = {}
for line in open(f'{work}/syms'):
    p = line.split()
    if len(p) == 3:
        start[p[2]] = int(p[0], 16)
outside = 0
for line in open(f'{work}/samples'):
    p = line.split()
    if len(p) < 3 or name not in p[-1] or '+0x' not in p[1]:
        outside += 1
        continue
    sym, off = p[1].rsplit('+0x', 1)
    if sym in start:
        print(hex(start[sym] + int(off, 16)), 1)
print(f'({outside} samples elsewhere: libc, kernel, vdso)', file=sys.stderr)
EOF
python3 "$(dirname "$0")/attribute.py" "$bin" "$work/costs" "samples in $(basename "$bin")"
