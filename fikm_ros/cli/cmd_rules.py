"""``fikm rules ROBOT``: generate the rule bases and print them like Table II."""
import argparse
import sys

import numpy as np

from fikm_ros.cli.table import dumps, table
from fikm_ros.fuzzy.generate import GENERATORS, GenerationConfig, data_table, inference_error
from fikm_ros.fuzzy.robot_rules import robot_rulebases, row_bounds
from fikm_ros.fuzzy.rulebase import RuleBase, save_rulebases
from fikm_ros.fuzzy.table_ii import J_MAX, compare, table_ii
from fikm_ros.robots import load_robot


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register the command."""
    p = sub.add_parser('rules', help="generate a robot's rule base (Sec. II-C/D, Table II)",
                       description='Generate the FIKM rule bases of a robot from its DH table '
                                   "or URDF and print each as a grid like the paper's Table II.")
    p.add_argument('robot', help='bundled robot name, DH .yaml or .urdf path')
    p.add_argument('--base', default='base_link', help='URDF base link (default base_link)')
    p.add_argument('--tip', default='tool0', help='URDF tip link (default tool0)')
    p.add_argument('--task', choices=('xy', 'xyz', 'pose'), help='task space (robot default)')
    p.add_argument('--kind', choices=('direct', 'indirect'), default='direct',
                   help='direct: dθ_ij = dr_i / J_ij (Eq. 4); indirect: J_ij dr_i (Eq. 28)')
    p.add_argument('--dr-range', type=float, default=0.1,
                   help='fuzzified dr range [m] (Eq. 10: 0.1; Sec. III extends it by scaling)')
    p.add_argument('--generator', choices=GENERATORS, default='paper',
                   help='paper: Fig. 3 as Table II implies it, e_inf in dr units (default); '
                        'symmetric: e_inf in dθ units, odd-symmetric w (more functions)')
    p.add_argument('--table-ii', action='store_true',
                   help="print the J_max 1.5 rule base beside the paper's Table II, column "
                        "by column, with both tables' e_inf in dr and in dθ units")
    p.add_argument('-o', '--output', help='write the rule bases to this YAML file')
    p.add_argument('--json', action='store_true', help='print JSON')
    p.set_defaults(run=run)


def grid(rb: RuleBase) -> str:
    """Return the consequent table w as a Table II-like grid (rows dr, columns J)."""
    headers = ['dr \\ J'] + [f'{v:+.4f}' for v in rb.j_breaks]
    rows = [[f'{d:+.3f}'] + [f'{v:+.4f}' for v in row] for d, row in zip(rb.dr_breaks, rb.w)]
    return table(headers, rows)


def run(args: argparse.Namespace) -> int:
    """Generate, print, optionally save."""
    chain = load_robot(args.robot, args.base, args.tip, args.task)
    task = args.task or chain.task
    print(f'generating rule bases for {chain.name} ({task}) ...', file=sys.stderr)
    config = GenerationConfig(generator=args.generator)
    base = robot_rulebases(chain, task, args.kind, config)
    factor = args.dr_range / 0.1
    rbs = tuple(rb.scaled(factor) if factor != 1.0 else rb for rb in base)
    bounds = row_bounds(chain, task)
    unique: dict[float, RuleBase] = {}
    for b, rb in zip(bounds, rbs):
        unique.setdefault(b, rb)
    if args.output:
        save_rulebases(args.output, {f'j_max_{b:g}': rb for b, rb in unique.items()})
    if args.table_ii:
        one = unique.get(J_MAX)
        if one is None or one.kind != 'direct' or factor != 1.0:
            print(f'--table-ii needs a direct rule base for J_max {J_MAX:g} at --dr-range 0.1 '
                  f'({chain.name} has J_max {", ".join(f"{b:g}" for b in unique)}); '
                  'try fikm rules planar_2dof --table-ii', file=sys.stderr)
            return 2
        print(side_by_side(one, config))
        return 0
    if args.json:
        print(dumps([{'j_max': b, 'n_dr': len(rb.dr_breaks), 'n_j': len(rb.j_breaks),
                      'n_rules': rb.n_rules, 'e_inf': rb.e_inf, 'iterations': rb.iterations,
                      'seconds': rb.seconds, 'rulebase': rb.to_dict()}
                     for b, rb in unique.items()]))
        return 0
    for b, rb in unique.items():
        met = 'met' if rb.e_inf < config.e_max else 'NOT met'
        unit = ('dθ' if args.generator == 'symmetric' else 'dr') if rb.kind == 'direct' \
            else 'output'
        print(f'\nJ_ij in [-{b:g}, {b:g}] ({rb.kind}, {args.generator}): {len(rb.dr_breaks)} '
              f'functions for dr_i, {len(rb.j_breaks)} for J_ij, {rb.n_rules} rules; '
              f'e_inf = {rb.e_inf:.6f} in {unit} units (e_max 0.0013 {met}) after '
              f'{rb.iterations} passes in {rb.seconds:.2f} s')
        print(grid(rb))
    return 0


def errors(rb: RuleBase, config: GenerationConfig) -> tuple[float, float]:
    """Return rb's e_inf over the paper-ordered Eq. 9 table in dr and in dθ units."""
    data = data_table('direct', rb.j_max, config)
    err = rb.evaluate(data.dr, data.jac) - data.out
    return inference_error(err, data.jac, 'paper'), inference_error(err, data.jac, 'symmetric')


def side_by_side(rb: RuleBase, config: GenerationConfig) -> str:
    """Return the generated rule base beside Table II, w at dr_i = -0.1, with differences."""
    def f(v: float | None, fmt: str = '+.4f') -> str:
        return '' if v is None else format(v, fmt)
    rows = []
    for c in compare(rb):
        diff = '' if c.paper_w is None or c.ours_w is None else f(c.ours_w - c.paper_w)
        rows.append([f(c.j), f(c.paper_w), f(c.ours_w), diff])
    paper = table_ii()
    lines = ['w at dr_i = -0.1 (row M_1A) for each J_ij function of either table; blank: '
             "no function there. Table II's J peaks are inferred (0, ±1.5/2^k).",
             table(['J_ij peak', 'Table II w', 'ours w', 'ours - paper'], rows), '']
    for name, r in (('Table II', paper), (f'ours ({config.generator})', rb)):
        e_dr, e_dt = errors(r, config)
        mid = float(np.max(np.abs(r.w[1])))
        lines.append(f'{name:<18} {len(r.j_breaks):>3} J functions  e_inf {e_dr:.5f} in dr, '
                     f'{e_dt:.5f} in dθ  (e_max {config.e_max})  max |w| at dr_i = 0: {mid:.4f}')
    return '\n'.join(lines)
