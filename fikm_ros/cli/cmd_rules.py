"""``fikm rules ROBOT``: generate the rule bases and print them like Table II."""
import argparse
import sys

from fikm_ros.cli.table import dumps, table
from fikm_ros.fuzzy.generate import GenerationConfig
from fikm_ros.fuzzy.robot_rules import robot_rulebases, row_bounds
from fikm_ros.fuzzy.rulebase import RuleBase, save_rulebases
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
    base = robot_rulebases(chain, task, args.kind, GenerationConfig())
    factor = args.dr_range / 0.1
    rbs = tuple(rb.scaled(factor) if factor != 1.0 else rb for rb in base)
    bounds = row_bounds(chain, task)
    unique: dict[float, RuleBase] = {}
    for b, rb in zip(bounds, rbs):
        unique.setdefault(b, rb)
    if args.output:
        save_rulebases(args.output, {f'j_max_{b:g}': rb for b, rb in unique.items()})
    if args.json:
        print(dumps([{'j_max': b, 'n_dr': len(rb.dr_breaks), 'n_j': len(rb.j_breaks),
                      'n_rules': rb.n_rules, 'e_inf': rb.e_inf, 'iterations': rb.iterations,
                      'seconds': rb.seconds, 'rulebase': rb.to_dict()}
                     for b, rb in unique.items()]))
        return 0
    for b, rb in unique.items():
        met = 'met' if rb.e_inf < GenerationConfig().e_max else 'NOT met'
        print(f'\nJ_ij in [-{b:g}, {b:g}] ({rb.kind}): {len(rb.dr_breaks)} functions for dr_i, '
              f'{len(rb.j_breaks)} for J_ij, {rb.n_rules} rules; e_inf = {rb.e_inf:.6f} '
              f'(e_max 0.0013 {met}) after {rb.iterations} passes in {rb.seconds:.2f} s')
        print(grid(rb))
    return 0
