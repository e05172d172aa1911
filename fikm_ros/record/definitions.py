"""Full message definition texts, as rosbag2 stores them in an MCAP schema (``ros2msg``).

The text of the type's .msg file, then each dependency (depth first, each once) after a
line of 80 ``=`` and ``MSG: pkg/Type``.
"""
from functools import lru_cache
import os
from pathlib import Path
import re
import sys

from fikm_ros.errors import ConfigError

PRIMITIVES = {'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16',
              'int32', 'uint32', 'int64', 'uint64', 'string', 'wstring'}
DELIMITER = '=' * 80


def share_dirs() -> list[Path]:
    """Return the folders that hold ``<pkg>/msg/*.msg``: the AMENT_PREFIX_PATH and the venv."""
    prefixes = [p for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]
    prefixes.append(sys.prefix)
    return [Path(p) / 'share' for p in prefixes]


@lru_cache(maxsize=None)
def msg_text(pkg: str, name: str) -> str:
    """Return the text of pkg/msg/name.msg; raise ConfigError if no share folder has it."""
    for share in share_dirs():
        path = share / pkg / 'msg' / f'{name}.msg'
        if path.exists():
            return path.read_text()
    raise ConfigError(f'no message definition {pkg}/msg/{name}.msg in {share_dirs()}')


def dependencies(pkg: str, text: str) -> list[str]:
    """Return the message types (``pkg/Type``) the fields of a .msg text use, in order."""
    deps: list[str] = []
    for line in text.splitlines():
        line = line.split('#', 1)[0].strip()
        if not line:
            continue
        if re.match(r'^\S+\s+\w+\s*=', line):
            continue  # a constant
        field_type = line.split()[0]
        base = re.sub(r'\[.*\]$', '', field_type)
        base = re.sub(r'<=\d+$', '', base)
        if base in PRIMITIVES:
            continue
        dep = base if '/' in base else f'{pkg}/{base}'
        dep = dep.replace('/msg/', '/')
        if dep not in deps:
            deps.append(dep)
    return deps


@lru_cache(maxsize=None)
def full_text(schema_name: str) -> str:
    """Return the full definition of ``pkg/msg/Type`` with its dependencies."""
    pkg, _msg, name = schema_name.split('/')
    seen: set[str] = set()
    parts = [msg_text(pkg, name)]

    def visit(type_pkg: str, text: str) -> None:
        for dep in dependencies(type_pkg, text):
            if dep in seen:
                continue
            seen.add(dep)
            dep_pkg, dep_name = dep.split('/')
            dep_text = msg_text(dep_pkg, dep_name)
            parts.append(f'\n{DELIMITER}\nMSG: {dep}\n{dep_text}')
            visit(dep_pkg, dep_text)

    visit(pkg, parts[0])
    return ''.join(parts)
