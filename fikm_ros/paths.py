"""Where the package's installed data (config/, bags/) lives, and how its YAML is read."""
import os
from pathlib import Path
from typing import Any

import yaml

#: libyaml's parser where PyYAML has it (about 20 times faster: 0.7 ms for fikm_node.yaml
#: against 15.6), else PyYAML's own; both build the same documents (yaml.safe_load's).
_SAFE_LOADER = getattr(yaml, 'CSafeLoader', yaml.SafeLoader)


def load_yaml(text: str) -> Any:
    """Parse YAML text as ``yaml.safe_load`` does; raises yaml.YAMLError where it is not."""
    return yaml.load(text, Loader=_SAFE_LOADER)


def yaml_problem(exc: yaml.YAMLError) -> str:
    """Return what is wrong in a YAML text, and where, on one line (PyYAML's takes several)."""
    problem = getattr(exc, 'problem', None) or str(exc)
    mark = getattr(exc, 'problem_mark', None)
    where = f' at line {mark.line + 1}, column {mark.column + 1}' if mark is not None else ''
    return ' '.join(f'{problem}{where}'.split())


def share_dir() -> Path:
    """Return the directory holding ``config/`` and ``bags/``.

    Order: ``$FIKM_SHARE_DIR``; the ament index (a colcon install); the source tree (the venv's
    editable install).
    """
    env = os.environ.get('FIKM_SHARE_DIR')
    if env:
        return Path(env)
    source = Path(__file__).resolve().parent.parent
    if (source / 'config').is_dir():
        return source
    try:
        from ament_index_python.packages import get_package_share_directory

        return Path(get_package_share_directory('fikm_ros'))
    except Exception:  # noqa: BLE001 - no ament index: fall back to the source tree
        return source


def config_dir() -> Path:
    """Return the ``config/`` directory."""
    return share_dir() / 'config'


def resolve(uri: str, base_dir: Path | None) -> Path | None:
    """Return the file a mesh URI names, or None where none exists.

    ``package://pkg/path`` is looked up as ``<prefix>/share/pkg/path`` for each prefix of
    ``AMENT_PREFIX_PATH`` (ROS 2), then as ``<dir>/pkg/path`` and ``<dir>/path`` (a ``dir``
    that is the package itself) for each directory of ``ROS_PACKAGE_PATH`` (ROS 1 style),
    then in the folder of that name above the URDF (a package used from where it lies).
    ``file://`` and plain paths are taken as they are, relative ones from base_dir (the
    URDF's directory).
    """
    if uri.startswith('package://'):
        pkg, _, rest = uri[len('package://'):].partition('/')
        candidates = [Path(p) / 'share' / pkg / rest
                      for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]
        for d in (d for d in os.environ.get('ROS_PACKAGE_PATH', '').split(os.pathsep) if d):
            candidates += [Path(d) / pkg / rest, Path(d) / rest] if Path(d).name == pkg else \
                [Path(d) / pkg / rest]
        for up in [base_dir, *base_dir.parents] if base_dir is not None else []:
            candidates += [up / rest] if up.name == pkg else []  # the URDF's own package
        return next((c for c in candidates if c.is_file()), None)
    path = Path(uri[len('file://'):] if uri.startswith('file://') else uri)
    if not path.is_absolute() and base_dir is not None:
        path = base_dir / path
    return path if path.is_file() else None
