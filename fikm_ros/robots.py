"""Finding robots: bundled names in config/robots/, DH YAML paths, URDF files or strings."""
from dataclasses import replace
from pathlib import Path

from fikm_ros.errors import RobotFileError
from fikm_ros.kinematics.chain import Chain
from fikm_ros.kinematics.dh import load_dh
from fikm_ros.kinematics.urdf import load_urdf
from fikm_ros.paths import config_dir


def bundled_robots() -> list[str]:
    """Return the names of the robots shipped in config/robots/."""
    return sorted(p.stem for p in (config_dir() / 'robots').glob('*.yaml'))


def load_robot(robot: str, base_link: str = 'base_link', tip_link: str = 'tool0',
               task: str | None = None) -> Chain:
    """Load a robot by bundled name, DH YAML path or URDF path.

    Raises:
        RobotFileError: no such robot or file, or a broken one.

    """
    path = Path(robot)
    if path.suffix in ('.urdf', '.xml'):
        return load_urdf(path, base_link, tip_link, task or 'pose')
    if path.suffix in ('.yaml', '.yml'):
        chain = load_dh(path)
    else:
        bundled = config_dir() / 'robots' / f'{robot}.yaml'
        if not bundled.exists():
            raise RobotFileError(f'no robot {robot!r}: use a bundled name '
                                 f'({", ".join(bundled_robots())}) or a .yaml/.urdf path')
        chain = load_dh(bundled)
    if task is not None and task != chain.task:
        chain = replace(chain, task=task)
    return chain
