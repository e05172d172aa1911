"""The robot host's observer of the two-host test: fikm_node's status and commands, as JSON.

Usage: two_hosts_observer.py SECONDS. Prints one JSON object: [receive s, state] of every
status and [receive s, positions] of every command, on the monotonic clock.
"""
import json
import sys
import time

import rclpy

from fikm_ros.live.monitor import Monitor


def main() -> None:
    """Listen for SECONDS after fikm_node is heard, then print what was seen."""
    seconds = float(sys.argv[1])
    rclpy.init()
    m = Monitor()
    m.spin_until(lambda: bool(m.status), 30.0)
    start = time.monotonic()
    states, commands = [], []
    seen_status, seen_commands = 0, 0
    while time.monotonic() - start < seconds:
        m.spin_for(0.02)
        now = time.monotonic() - start
        states += [[now, s[1]] for s in m.status[seen_status:]]
        commands += [[now, list(map(float, c[3]))] for c in m.commands[seen_commands:]]
        seen_status, seen_commands = len(m.status), len(m.commands)
    print(json.dumps({'states': states, 'commands': commands}))
    m.destroy_node()
    rclpy.try_shutdown()


if __name__ == '__main__':
    main()
