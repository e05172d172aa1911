"""The package imports downward only: no import cycle between modules or between parts."""
import ast
from pathlib import Path

import fikm_ros

ROOT = Path(fikm_ros.__file__).parent


def _modules() -> dict[str, Path]:
    """Return {dotted name: file} of every module of the package."""
    out = {}
    for path in ROOT.rglob('*.py'):
        parts = path.relative_to(ROOT.parent).with_suffix('').parts
        name = '.'.join(parts[:-1] if parts[-1] == '__init__' else parts)
        out[name] = path
    return out


MODULES = _modules()


def imports(name: str) -> set[str]:
    """Return the package modules name imports anywhere in its file (lazy imports too)."""
    path = MODULES[name]
    package = name if path.name == '__init__.py' else name.rpartition('.')[0]
    found: set[str] = set()
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ''
            if node.level:
                up = package.split('.')[:len(package.split('.')) - node.level + 1]
                base = '.'.join(up + ([node.module] if node.module else []))
            found.add(base)
            found.update(f'{base}.{a.name}' for a in node.names)
        elif isinstance(node, ast.Constant) and isinstance(node.value, str) \
                and node.value.startswith('fikm_ros.'):
            found.add(node.value)  # import_module('fikm_ros.x') by name
    return {m for m in found if m in MODULES and m != name}


def part(name: str) -> str:
    """Return the top-level part of a module: its subpackage, or the root module itself."""
    pieces = name.split('.')
    return pieces[1] if len(pieces) > 1 else 'fikm_ros'


def cycle(graph: dict[str, set[str]]) -> list[str]:
    """Return one cycle of the directed graph as a list of nodes ([] when there is none)."""
    state: dict[str, int] = {}  # 1: on the path, 2: done
    path: list[str] = []

    def visit(v: str) -> list[str]:
        state[v] = 1
        path.append(v)
        for w in sorted(graph.get(v, ())):
            if state.get(w) == 1:
                return path[path.index(w):] + [w]
            if w not in state:
                found = visit(w)
                if found:
                    return found
        state[v] = 2
        path.pop()
        return []

    for v in sorted(graph):
        if v not in state:
            found = visit(v)
            if found:
                return found
    return []


GRAPH = {name: imports(name) for name in MODULES}


def test_no_module_import_cycle():
    """No module imports one that imports it back, directly or through others, lazily or not."""
    assert cycle(GRAPH) == []


def test_no_cycle_between_parts():
    """The subpackages and root modules import each other in one direction only."""
    parts: dict[str, set[str]] = {}
    for name, deps in GRAPH.items():
        if name == 'fikm_ros':
            continue  # the package's public API names what it exports, lazily
        parts.setdefault(part(name), set()).update(part(d) for d in deps if part(d) != part(name))
    assert cycle(parts) == []


def test_the_core_never_imports_ros():
    """The core modules (all but nodes, live, cli and bench) import neither rclpy nor messages."""
    ros = ('rclpy', 'geometry_msgs', 'sensor_msgs', 'std_msgs', 'diagnostic_msgs')
    for name, path in MODULES.items():
        if part(name) in ('nodes', 'live', 'cli', 'bench', 'msgs', 'record'):
            continue
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                [node.module or ''] if isinstance(node, ast.ImportFrom) else []
            assert not any(n.split('.')[0] in ros for n in names), (name, names)


def test_the_checker_finds_a_cycle():
    """The cycle finder is not vacuous: a -> b -> c -> a is found."""
    assert cycle({'a': {'b'}, 'b': {'c'}, 'c': {'a'}}) == ['a', 'b', 'c', 'a']
    assert cycle({'a': {'b'}, 'b': set()}) == []
