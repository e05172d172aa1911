"""Start-up of fikm_node: process start to the node built, and to its first command.

``python -m fikm_ros.bench.startup --ros-args -p robot:=...`` builds the node as
``fikm_node`` does (parameters, robot, rule bases, collision stage, kernels warmed up) and
prints the seconds since its process started (the kernel's start time of the process),
without DDS discovery. :func:`bench_first_command` times the real thing: process start to
the first joint_commands heard, discovery included, warm and cold (numba's cache empty).
"""
import os
import sys
from typing import Any


def since_process_start(pid: int | str = 'self') -> float:
    """Return the seconds since process pid started (this one by default), to 1/CLK_TCK.

    From the kernel's start time of the process and the uptime, both since boot (the
    boot's own time, ``btime``, is in whole seconds).
    """
    fields = open(f'/proc/{pid}/stat').read().rsplit(')', 1)[1].split()
    started = int(fields[19]) / os.sysconf('SC_CLK_TCK')
    uptime = float(open('/proc/uptime').read().split()[0])
    return uptime - started


def node_ready(params: dict[str, object]) -> float:
    """Return a new process's start to fikm_node built and warmed up with params [s]."""
    import subprocess

    from fikm_ros.live.session import ros_args
    done = subprocess.run([sys.executable, '-m', 'fikm_ros.bench.startup', *ros_args(params)],
                          capture_output=True, text=True, check=True, timeout=120)
    return float(done.stdout.split()[-1])


def main() -> int:
    """Build fikm_node once and print how long the process took to get there."""
    import rclpy

    from fikm_ros.nodes.fikm_node import FikmNode
    rclpy.init(args=sys.argv)
    node = FikmNode()
    print(f'{since_process_start():.3f}')
    node.close()  # its cycle's thread
    node.destroy_node()
    rclpy.shutdown()
    return 0


def first_command(params: dict[str, object], domain_id: int, cold: bool = False) -> float:
    """Return fikm_node's process start to its first joint_commands [s], DDS included.

    sim_arm_node is started first and heard, so the figure is fikm_node's own; an operator
    holds still from the start (a zero target_twist at 50 Hz), so fikm_node commands from
    its first cycle with a target. The command's stamp is its cycle's time on the system
    clock. cold: numba's cache is a new, empty folder (every kernel compiles in the process).
    """
    import shutil
    import tempfile
    import time

    from geometry_msgs.msg import TwistStamped

    from fikm_ros.live.session import ros_args, watching
    from fikm_ros.msgs.convert import to_stamp
    with watching(domain_id) as (monitor, procs):
        twists = monitor.create_publisher(TwistStamped, 'target_twist', 10)

        def hold() -> None:
            msg = TwistStamped()
            msg.header.stamp = to_stamp(int(monitor.get_clock().now().nanoseconds))
            twists.publish(msg)
        monitor.create_timer(0.02, hold)
        procs.start('sim_arm_node', ['sim_arm_node', *ros_args(params)])
        if not monitor.spin_until(lambda: bool(monitor.states), 60.0):
            raise RuntimeError(f'sim_arm_node: no joint_states in 60 s:\n'
                               f'{procs.log("sim_arm_node")[-2000:]}')
        cache = tempfile.mkdtemp(prefix='fikm_numba_') if cold else None
        if cache is not None:
            procs.env = {**procs.env, 'NUMBA_CACHE_DIR': cache}
        monitor.commands.clear()
        proc = procs.start('fikm_node', ['fikm_node', *ros_args(params)])
        started = time.time() - since_process_start(proc.pid)
        ok = monitor.spin_until(lambda: bool(monitor.commands), 300.0 if cold else 60.0)
        if cache is not None:
            shutil.rmtree(cache, ignore_errors=True)
        if not ok:
            raise RuntimeError(f'fikm_node: no command in time:\n{procs.log("fikm_node")[-2000:]}')
        return monitor.commands[0][1] * 1e-9 - started


def bench_first_command(domain_id: int, runs: int = 3, cold: bool = True) -> dict[str, Any]:
    """Return the start-up to the first command [s] of arm_7dof and the Panda with collisions.

    Warm (numba's cache filled: the median of runs) and, with cold, cold (one run each).
    """
    import statistics

    from fikm_ros.sim import obstacles
    from fikm_ros.sim.singularity import EXAMPLE_ROBOTS
    path, base, tool, q0, _ = obstacles.ARMS['panda']
    robots: dict[str, dict[str, object]] = {
        'arm_7dof': {'robot': 'arm_7dof'},
        'panda_collision': {'robot': str(EXAMPLE_ROBOTS / path), 'base_link': base,
                            'tip_link': tool, 'collision': 'true',
                            'initial_positions': '[' + ', '.join(map(str, q0)) + ']'}}
    out: dict[str, Any] = {}
    for name, params in robots.items():
        out[f'{name}_s'] = statistics.median(
            first_command(params, domain_id) for _ in range(runs))
        if cold:
            out[f'{name}_cold_s'] = first_command(params, domain_id, cold=True)
    return out


def description_startup(domain_id: int, urdf: str) -> float:
    """Return the URDF published on /robot_description to fikm_node built from it [s].

    fikm_node is started with ``robot:=''`` and heard waiting (NO_ROBOT_DESCRIPTION); the
    time runs from the latched publish to its first status in another state, as a
    robot_state_publisher started after it would see it.
    """
    import time

    from std_msgs.msg import String

    from fikm_ros.live.session import ros_args, watching
    from fikm_ros.nodes.description import LATCHED
    params: dict[str, object] = {'robot': "''", 'base_link': 'base_link',
                                 'tip_link': 'tool0', 'collision': 'false'}
    with watching(domain_id) as (monitor, procs):
        procs.start('fikm_node', ['fikm_node', *ros_args(params)])
        if not monitor.spin_until(lambda: monitor.last_state() == 'NO_ROBOT_DESCRIPTION',
                                  60.0):
            raise RuntimeError(f'fikm_node never waited for a URDF:\n'
                               f'{procs.log("fikm_node")[-2000:]}')
        latched = monitor.create_publisher(String, 'robot_description', LATCHED)
        sent = time.monotonic()
        latched.publish(String(data=urdf))
        if not monitor.spin_until(lambda: monitor.last_state() not in (
                '', 'NO_ROBOT_DESCRIPTION'), 60.0):
            raise RuntimeError(f'fikm_node not built from /robot_description:\n'
                               f'{procs.log("fikm_node")[-2000:]}')
        return time.monotonic() - sent


if __name__ == '__main__':
    sys.exit(main())
