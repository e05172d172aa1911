"""The parameter tables of the documentation, generated from what the nodes declare.

``python -m fikm_ros.nodes.param_doc`` writes ``doc/parameters/<node>.md`` for each node from
the defaults and descriptors the node declares (:func:`fikm_ros.nodes.parameters._descriptor`
over ``config/<node>.yaml``), so the table cannot disagree with the node; ``--check`` exits 1
when a file differs (``test_docs.py`` runs it).
"""
import argparse
from pathlib import Path
import sys
from typing import Any

from rcl_interfaces.msg import ParameterType

from fikm_ros.nodes.parameters import _descriptor, descriptions
from fikm_ros.paths import share_dir
from fikm_ros.teleop.params import default_parameters

NODES = ('fikm_node', 'sim_arm_node', 'fikm_view')
TYPE_NAMES = {ParameterType.PARAMETER_BOOL: 'bool', ParameterType.PARAMETER_INTEGER: 'int',
              ParameterType.PARAMETER_DOUBLE: 'double', ParameterType.PARAMETER_STRING: 'string',
              ParameterType.PARAMETER_DOUBLE_ARRAY: 'double[]',
              ParameterType.PARAMETER_STRING_ARRAY: 'string[]',
              ParameterType.PARAMETER_NOT_SET: 'string or bool'}


def _cell(value: Any) -> str:
    """Return a value as a table cell (code, pipes escaped)."""
    text = repr(value) if isinstance(value, str) else str(value).lower() \
        if isinstance(value, bool) else str(value)
    return '`' + text.replace('|', '\\|') + '`'


def parameter_table(node: str) -> str:
    """Return the Markdown page of node's parameters, as the node declares them."""
    defaults = default_parameters(node)
    notes = descriptions(node)
    lines = [f'# {node} parameters', '',
             f'Generated from what {node} declares (`config/{node}.yaml`, '
             '`python -m fikm_ros.nodes.param_doc`); a test fails when they differ. '
             'Read-only ones are read at start-up.', '',
             '| parameter | type | default | range | set at run time | what |',
             '|---|---|---|---|---|---|']
    for name, default in defaults.items():
        d = _descriptor(name, default, notes.get(name, ''))
        if d.floating_point_range:
            r = d.floating_point_range[0]
            span = f'[{r.from_value:g}, {r.to_value:g}]'
        elif d.integer_range:
            r = d.integer_range[0]
            span = f'[{r.from_value}, {r.to_value}]'
        else:
            span = ''
        what = d.description.replace('|', '\\|')
        lines.append(f'| `{name}` | {TYPE_NAMES[d.type]} | {_cell(default)} | {span} | '
                     f'{"no" if d.read_only else "yes"} | {what} |')
    return '\n'.join(lines) + '\n'


def main(argv: list[str] | None = None) -> int:
    """Write (or, with --check, compare) doc/parameters/<node>.md for every node."""
    parser = argparse.ArgumentParser(description='Generate the parameter pages of doc/.')
    parser.add_argument('--check', action='store_true',
                        help='exit 1 when a page differs from what the nodes declare')
    parser.add_argument('--out', type=Path, default=share_dir() / 'doc' / 'parameters')
    args = parser.parse_args(argv)
    stale = []
    for node in NODES:
        path = args.out / f'{node}.md'
        text = parameter_table(node)
        if args.check:
            if not path.exists() or path.read_text() != text:
                stale.append(str(path))
        else:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text)
    for path in stale:
        print(f'{path} differs from what the node declares: run '
              'python -m fikm_ros.nodes.param_doc', file=sys.stderr)
    return 1 if stale else 0


if __name__ == '__main__':
    sys.exit(main())
