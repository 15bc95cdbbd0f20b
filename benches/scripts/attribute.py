"""Shares of a cost (perf samples or callgrind instructions) by solver phase and by function.

usage: python3 attribute.py BINARY COSTS_FILE UNIT
COSTS_FILE has one "ADDRESS COST" pair a line (hexadecimal address in BINARY, any number of
lines per address). Each address is resolved through its inlined frames (addr2line) and its
cost counted once under the solver phase or kernel that the outermost frame naming one gives,
and once under the innermost function of the solver's own.
Used by profile.sh and instructions.sh --by-phase.
"""
import collections
import re
import subprocess
import sys

PHASES = ['validate', 'cholesky', 'equality_normal', 'equality_qr', 'enter_range_space',
          'range_step_direction', 'step_direction', 'most_violated', 'add_constraint',
          'drop_constraint', 'primal_step', 'move_multipliers', 'solve_on_active_set',
          'correct_primal', 'finish', 'primal_residual', 'u_space_normal', 'reset']


def frames_of(binary, addrs):
    """Function names at each address, innermost first."""
    out = subprocess.run(['addr2line', '-f', '-i', '-C', '-a', '-e', binary]
                         + [hex(a) for a in addrs], capture_output=True, text=True).stdout
    frames = {}
    for block in out.split('\n0x'):
        lines = [l for l in block.split('\n') if l]
        if lines:
            frames[int(lines[0].replace('0x', ''), 16)] = lines[1::2]
    return frames


def phase_of(names):
    for fn in reversed(names):  # outermost first
        hit = [p for p in PHASES if re.search(r'(::|^)' + p + r'(<|$|::\{)', fn)]
        if hit:
            return hit[0]
    kernel = next((m.group(1) for fn in names
                   for m in [re.search(r'kernels::call::(\w+)<', fn)] if m), None)
    return 'kernel ' + kernel if kernel else 'other'


def main(binary, costs_file, unit):
    costs = collections.Counter()
    for line in open(costs_file):
        a, c = line.split()
        costs[int(a, 16)] += int(c)
    costs = {a: c for a, c in costs.items() if c > 0}
    frames = frames_of(binary, sorted(costs))
    by_phase, by_function = collections.Counter(), collections.Counter()
    for addr, c in costs.items():
        names = frames.get(addr, ['?'])
        by_phase[phase_of(names)] += c
        # (the innermost function of the solver's own, past the lanes' one-instruction wrappers)
        inner = next((fn for fn in names if 'qp_dual::' in fn and 'simd::' not in fn), names[0])
        by_function[re.sub(r'qp_dual::|kernels::imp::', '', inner)[:90]] += c
    total = sum(costs.values())
    print(f'{total} {unit}')
    for title, table in (('by phase or kernel', by_phase), ('by innermost function', by_function)):
        print(f'{title}:')
        for k, v in table.most_common(20):
            print(f'  {100 * v / total:5.1f} %  {v:>9}  {k}')


if __name__ == '__main__':
    main(*sys.argv[1:4])
