"""``fikm native``: compile the cycle's Python with mypyc, or say whether it is (native.py)."""
import argparse
import sys

from fikm_ros import native


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register native."""
    p = sub.add_parser('native', help="compile the cycle's Python modules with mypyc",
                       description="build: compile the cycle's Python modules to C in place "
                                   '(mypyc, about a minute; make setup does it), unless they '
                                   'are current. status: current, stale or not built.')
    p.add_argument('action', choices=('build', 'status'))
    p.add_argument('--force', action='store_true', help='build even when current')
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Build or report."""
    if args.action == 'status':
        state = 'current' if native.current() else ('stale' if native.built() else 'not built')
        print(f'{state}; this process runs them {"compiled" if native.active() else "as Python"}')
        return 0
    if native.current() and not args.force:
        print('fikm native: the compiled modules are current', file=sys.stderr)
        return 0
    print("fikm native: compiling the cycle's modules with mypyc (about a minute) ...",
          file=sys.stderr, flush=True)
    native.build(force=True)
    print('fikm native: done', file=sys.stderr)
    return 0
