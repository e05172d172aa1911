"""The robot host's observer of the two-host test: fikm_node's status and commands, as JSON.

Usage: two_hosts_observer.py MAX_SECONDS. Prints ``tracking`` when fikm_node first tracks,
``resumed`` when it tracks again after STALE_TARGET, and last one JSON object: [receive s,
state] of every status and [receive s, positions] of every command, on the monotonic clock.
It ends 1 s after ``resumed``, or MAX_SECONDS after fikm_node was first heard.
"""
import json
import sys
import time

import rclpy

from fikm_ros.live.monitor import Monitor

RUNNING = ('TRACKING', 'CONVERGED')


def main() -> None:
    """Listen until fikm_node resumed after a stale target (or MAX_SECONDS); print it."""
    seconds = float(sys.argv[1])
    rclpy.init()
    m = Monitor()
    m.spin_until(lambda: bool(m.status), 60.0)
    start = time.monotonic()
    states, commands = [], []
    seen_status, seen_commands = 0, 0
    tracked = stale = False
    resumed: float | None = None
    while time.monotonic() - start < seconds and (resumed is None or
                                                  time.monotonic() - resumed < 1.0):
        m.spin_for(0.02)
        now = time.monotonic() - start
        new = [s[1] for s in m.status[seen_status:]]
        states += [[now, s] for s in new]
        commands += [[now, list(map(float, c[3]))] for c in m.commands[seen_commands:]]
        seen_status, seen_commands = len(m.status), len(m.commands)
        for state in new:
            if state in RUNNING and not tracked:
                tracked = True
                print('tracking', flush=True)
            stale = stale or (tracked and state == 'STALE_TARGET')
            if stale and state in RUNNING and resumed is None:
                resumed = time.monotonic()
                print('resumed', flush=True)
    print(json.dumps({'states': states, 'commands': commands}), flush=True)
    m.destroy_node()
    rclpy.try_shutdown()


if __name__ == '__main__':
    main()
