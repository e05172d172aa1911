"""The run's context stored in the bag's metadata record: robot, parameters, version."""
from datetime import datetime, timezone
import json
from pathlib import Path
import subprocess
from typing import Any

from fikm_ros.version import __version__


def git_revision() -> str:
    """Return the git revision of the package source ('unknown' when not a checkout)."""
    try:
        out = subprocess.run(['git', 'rev-parse', 'HEAD'], cwd=Path(__file__).parent,
                             capture_output=True, text=True, timeout=5, check=False)
    except (OSError, subprocess.SubprocessError):
        return 'unknown'
    return out.stdout.strip() if out.returncode == 0 else 'unknown'


def run_metadata(robot: str, params: dict[str, Any], source: str,
                 topics: dict[str, str], task: str) -> dict[str, str]:
    """Return the metadata record of a run (all values strings, as MCAP requires).

    ``topics`` maps each role of :data:`fikm_ros.msgs.roles.ROLES` to the resolved topic
    name it was recorded under.
    """
    return {
        'robot': robot,
        'task': task,  # the loop's task space (the parameter's, or the robot's default)
        'parameters': json.dumps(params, sort_keys=True),
        'topics': json.dumps(topics, sort_keys=True),
        'package_version': __version__,
        'git_revision': git_revision(),
        'start_time': datetime.now(timezone.utc).isoformat(),
        'source': source,
    }
