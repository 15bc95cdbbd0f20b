#!/usr/bin/env bash
# Where a cold solve's time goes, on the instruction set the solver really runs (callgrind,
# behind instructions.sh, cannot run AVX-512): perf samples (the cpu-clock software event,
# which needs no hardware counters) of `qp-dual solve FILE --repeat N`, each sample's address
# resolved through its inlined frames (addr2line), and the shares printed twice: by solver
# phase or kernel (the outermost frame of the solver that names one), and by innermost
# function. Needs perf, binutils and python3; a release build with debug info (the
# workspace's release profile has it).
# usage: [REPEAT=300000] benches/scripts/profile.sh QP_DUAL_BIN FILE.json[:INDEX] [qp-dual solve options]
set -eu
. "$(dirname "$0")/common.sh"
bin=$1; arg=$2; shift 2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
one_problem "$arg" "$work/one.json"
perf record -q -e cpu-clock -F 20000 -o "$work/perf.data" \
  "$bin" solve "$work/one.json" --repeat "${REPEAT:-300000}" "$@" >/dev/null 2>&1
nm "$bin" > "$work/syms"
perf script -i "$work/perf.data" -F ip,sym,symoff,dso --no-demangle 2>/dev/null > "$work/samples"
python3 - "$bin" "$work" <<'EOF'
import collections, re, subprocess, sys
binary, work = sys.argv[1], sys.argv[2]
name = binary.rsplit('/', 1)[-1]
start = {}
for line in open(f'{work}/syms'):
    p = line.split()
    if len(p) == 3:
        start[p[2]] = int(p[0], 16)
counts, outside = collections.Counter(), 0
for line in open(f'{work}/samples'):
    p = line.split()
    if len(p) < 3 or name not in p[-1] or '+0x' not in p[1]:
        outside += 1
        continue
    sym, off = p[1].rsplit('+0x', 1)
    if sym in start:
        counts[start[sym] + int(off, 16)] += 1
addrs = sorted(counts)
out = subprocess.run(['addr2line', '-f', '-i', '-C', '-a', '-e', binary] + [hex(a) for a in addrs],
                     capture_output=True, text=True).stdout
frames = {}
for block in out.split('\n0x'):
    lines = [l for l in block.split('\n') if l]
    if not lines:
        continue
    addr = int(lines[0].replace('0x', ''), 16)
    frames[addr] = [l for l in lines[1::2]]  # function names, innermost first
phases = ['validate', 'cholesky', 'equality_normal', 'equality_qr', 'enter_range_space',
          'range_step_direction', 'step_direction', 'most_violated', 'add_constraint',
          'drop_constraint', 'primal_step', 'move_multipliers', 'solve_on_active_set',
          'correct_primal', 'finish', 'primal_residual', 'u_space_normal', 'reset']
by_phase, by_function = collections.Counter(), collections.Counter()
for addr, c in counts.items():
    names = frames.get(addr, ['?'])
    phase = None
    for fn in reversed(names):  # outermost first
        hit = [p for p in phases if re.search(r'(::|^)' + p + r'(<|$|::\{)', fn)]
        if hit:
            phase = hit[0]
            break
    if phase is None:
        kernel = next((m.group(1) for fn in names
                       for m in [re.search(r'kernels::call::(\w+)<', fn)] if m), None)
        phase = 'kernel ' + kernel if kernel else 'other'
    by_phase[phase] += c
    # (the innermost function of the solver's own, past the lanes' one-instruction wrappers)
    inner = next((fn for fn in names if 'qp_dual::' in fn and 'simd::' not in fn), names[0])
    by_function[re.sub(r'qp_dual::|kernels::imp::', '', inner)[:90]] += c
total = sum(counts.values())
print(f'{total} samples in {name} ({outside} elsewhere: libc, kernel, vdso)')
print('by phase or kernel:')
for k, v in by_phase.most_common(20):
    print(f'  {100 * v / total:5.1f} %  {k}')
print('by innermost function:')
for k, v in by_function.most_common(20):
    print(f'  {100 * v / total:5.1f} %  {k}')
EOF
