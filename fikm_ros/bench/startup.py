"""Start-up of fikm_node, without DDS discovery: process start to the node built, warmed up.

``python -m fikm_ros.bench.startup --ros-args -p robot:=...`` builds the node as
``fikm_node`` does (parameters, robot, rule bases, collision stage, kernels warmed up) and
prints the seconds since its process started (the kernel's start time of the process).
"""
import os
import sys


def since_process_start() -> float:
    """Return the seconds since this process started."""
    fields = open('/proc/self/stat').read().rsplit(')', 1)[1].split()
    started = int(fields[19]) / os.sysconf('SC_CLK_TCK')
    uptime = float(open('/proc/uptime').read().split()[0])
    return uptime - started


def main() -> int:
    """Build fikm_node once and print how long the process took to get there."""
    import rclpy

    from fikm_ros.nodes.fikm_node import FikmNode
    rclpy.init(args=sys.argv)
    node = FikmNode()
    print(f'{since_process_start():.3f}')
    node.destroy_node()
    rclpy.shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
