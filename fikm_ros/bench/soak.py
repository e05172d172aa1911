"""``fikm soak``: a long live run at 50 Hz, recorded and split, checked for rate, memory, files.

Not part of ``make test`` (``make soak``: 20 minutes). fikm_node and sim_arm_node run as
processes; this process streams a moving target at 50 Hz and listens to the commands.
"""
from pathlib import Path
import tempfile
import time
from typing import Any

import numpy as np

from fikm_ros.record.bag import BagError, read_bag


def rss_mb(pid: int) -> float:
    """Return a process's resident memory [MB]."""
    for line in Path(f'/proc/{pid}/status').read_text().splitlines():
        if line.startswith('VmRSS:'):
            return int(line.split()[1]) / 1024
    return float('nan')


def soak(minutes: float, split_s: float, domain: int, say: Any = print) -> dict[str, Any]:
    """Run the soak; return its figures and whether each target is met."""
    from geometry_msgs.msg import PoseStamped

    from fikm_ros.live.session import LiveRun
    from fikm_ros.msgs.convert import pose_stamped
    from fikm_ros.sim.simulate import prepare
    folder = Path(tempfile.mkdtemp(prefix='fikm_soak_'))
    params = {'record_path': str(folder) + '/', 'record_split_s': split_s}
    centre = np.array([0.35, -0.5, 0.45])
    with LiveRun(prepare('arm7_line_10s'), domain, params) as run:
        run.wait_ready()
        m = run.monitor
        m.only_commands()
        pub = m.publisher(PoseStamped, 'target_pose')
        pid = run.procs.procs['fikm_node'].pid
        t0 = time.monotonic()

        def target() -> Any:
            t = time.monotonic() - t0  # a 0.1 m circle every 20 s
            p = centre + 0.1 * np.array([np.cos(0.314 * t), np.sin(0.314 * t), 0.0])
            return pose_stamped((p, np.eye(3)), 'base_link', m.get_clock().now().nanoseconds)

        memory = []
        for minute in range(int(np.ceil(minutes))):
            m.stream(pub, target, min(60.0, (minutes - minute) * 60.0), 50.0)
            memory.append(rss_mb(pid))
            say(f'soak: {minute + 1} min, fikm_node {memory[-1]:.1f} MB')
        stamps = np.array([c[1] for c in m.commands], dtype=np.int64)
    stamps = np.sort(stamps)[50:]  # from the second second on
    rate = (len(stamps) - 1) / ((stamps[-1] - stamps[0]) * 1e-9)
    files = sorted(folder.glob('*.mcap'))
    unreadable = []
    for f in files:
        try:
            read_bag(f)
        except BagError as exc:
            unreadable.append(f'{f.name}: {exc}')
    growth = float(memory[-1] - memory[0]) if len(memory) > 1 else 0.0
    error = float(abs(rate - 50.0) / 50.0 * 100)
    return {'minutes': minutes, 'rate_hz': float(rate), 'rate_error_pct': error,
            'rss_first_min_mb': float(memory[0]), 'rss_end_mb': float(memory[-1]),
            'rss_growth_mb': growth, 'splits': len(files), 'unreadable': unreadable,
            'folder': str(folder),
            'met': {'rate within 0.5 %': error <= 0.5,
                    'memory growth <= 10 MB after the first minute': growth <= 10.0,
                    'every split readable': not unreadable and len(files) > 0}}
