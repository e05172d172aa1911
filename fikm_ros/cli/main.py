"""``fikm``: rule generation, simulation, the paper's reproduction and one-shot IK."""
import argparse
import sys

from fikm_ros.cli import (
    cmd_bag,
    cmd_bench,
    cmd_collisions,
    cmd_defaults,
    cmd_demo,
    cmd_lag,
    cmd_native,
    cmd_payload,
    cmd_rules,
    cmd_sim,
    cmd_singularity,
    cmd_soak,
    cmd_solve,
)
from fikm_ros.errors import FikmError
from fikm_ros.version import __version__


def build_parser() -> argparse.ArgumentParser:
    """Return the parser with one sub-parser per command."""
    parser = argparse.ArgumentParser(
        prog='fikm', description='Fuzzy Inverse Kinematic Mapping (Xu and Nechyba) tools.')
    parser.add_argument('--version', action='version', version=f'fikm_ros {__version__}')
    sub = parser.add_subparsers(dest='command', required=True, metavar='COMMAND')
    cmd_rules.add_parser(sub)
    cmd_sim.add_parsers(sub)
    cmd_demo.add_parser(sub)
    cmd_lag.add_parser(sub)
    cmd_native.add_parser(sub)
    cmd_payload.add_parser(sub)
    cmd_singularity.add_parser(sub)
    cmd_defaults.add_parser(sub)
    cmd_collisions.add_parser(sub)
    cmd_bag.add_parsers(sub)
    cmd_bench.add_parser(sub)
    cmd_soak.add_parser(sub)
    cmd_solve.add_parser(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the command line; a FikmError is one line on stderr and exit code 2."""
    args = build_parser().parse_args(argv)
    try:
        return int(args.run(args))
    except FikmError as exc:
        print(f'fikm {args.command}: error: {exc}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f'fikm {args.command}: interrupted', file=sys.stderr)
        return 130


if __name__ == '__main__':
    sys.exit(main())
