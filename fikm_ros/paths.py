"""Where the package's installed data (config/, bags/) lives: colcon share dir or source tree."""
import os
from pathlib import Path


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
