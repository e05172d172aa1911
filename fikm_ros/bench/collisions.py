"""The collision stage's cost: per cycle on the Panda's jogs, start-up, and fikm_node live.

The Panda of example-robot-data with its self pairs and three scene boxes (the table of the
collision study, a wall beside it, a bin): the stage's time per cycle (both of its calls,
on the loop's step and on the command sent) over the study's jogs down onto the table,
along it and off it; the Panda's start-up with the matrix cached; and fikm_node's CPU at
50 Hz live, jogging onto the same table.
"""
import math
import time
from typing import Any

import numpy as np

from fikm_ros.sim import obstacles
from fikm_ros.teleop.inputs import CollisionObjectsIn


def boxes(run: obstacles.Run) -> list[dict[str, Any]]:
    """Return the three boxes: the study's table (added to run), a wall and a bin beside it."""
    obstacles.add_table(run)
    table = run.guard.scene.bodies()[0]
    x, y, top = table.transform[0, 3], table.transform[1, 3], table.transform[2, 3] + 0.05

    def marker(ns: str, position: tuple[float, ...], scale: tuple[float, ...]) -> dict[str, Any]:
        return {'ns': ns, 'id': 0, 'type': 1, 'action': 0, 'frame_id': '',
                'position': position, 'orientation': (0, 0, 0, 1), 'scale': scale}
    return [marker('table', tuple(table.transform[:3, 3]), (0.6, 0.6, 0.1)),
            marker('wall', (x + 0.35, y, top + 0.4), (0.05, 0.8, 0.8)),
            marker('bin', (x, y + 0.3, top + 0.1), (0.2, 0.2, 0.2))]


def bench_stage() -> dict[str, Any]:
    """Return the stage's time per cycle [µs] on the Panda's jogs, and what it checked."""
    run = obstacles.setup('panda')
    markers = boxes(run)
    assert run.teleop.handle(CollisionObjectsIn(run.t, tuple(markers[1:]))) is None
    guard, spent = run.guard, [0.0]
    limit = guard.limit

    def timed(*args: Any) -> Any:
        t0 = time.perf_counter()
        out = limit(*args)
        spent[0] += time.perf_counter() - t0
        return out
    guard.limit = timed  # type: ignore[method-assign,assignment]
    per_cycle: list[float] = []
    run.teleop = _Counted(run.teleop, spent, per_cycle)  # type: ignore[assignment]
    warm = obstacles.setup('panda')  # every kernel loaded, on a run of its own
    boxes(warm)
    obstacles.jog(warm, (0.0, 0.0, -obstacles.SPEED), 2.0, judge=False)
    per_cycle.clear()
    for linear, seconds in (((0.0, 0.0, -obstacles.SPEED), 4.0),
                            ((obstacles.SPEED, 0.0, 0.0), 2.0),
                            ((0.0, 0.0, obstacles.SPEED), 2.0)):
        obstacles.jog(run, linear, seconds, judge=False)
    t = np.array(per_cycle)
    return {'robot': 'panda', 'shapes': len(guard.shapes), 'self_pairs': len(guard.pairs),
            'scene_objects': len(guard.scene.objects), 'cycles': int(len(t)),
            'median_us': float(np.median(t)), 'p99_us': float(np.percentile(t, 99)),
            'max_us': float(t.max())}


class _Counted:
    """A loop whose cycles append the guard's time in each [µs] to per_cycle (spent: its sum).

    In front of the Teleop, whose methods cannot be replaced (compiled: fikm_ros.native).
    """

    def __init__(self, teleop: Any, spent: list[float], per_cycle: list[float]) -> None:
        self._teleop, self._spent, self._per_cycle = teleop, spent, per_cycle

    def __getattr__(self, name: str) -> Any:
        return getattr(self._teleop, name)

    def cycle(self, t: float) -> Any:
        """The loop's cycle at t [s], its guard's time counted."""
        self._spent[0] = 0.0
        out = self._teleop.cycle(t)
        self._per_cycle.append(self._spent[0] * 1e6)
        return out


def bench_startup(runs: int = 3) -> dict[str, Any]:
    """Return the Panda's start-up with the matrix cached, and arm_7dof's [s].

    The collision stage's build (best of 3), and fikm_node's process start to the node built
    and warmed up (median of ``runs``, with collision and without: ``fikm_ros.bench.startup``).
    """
    import statistics

    from fikm_ros.bench.startup import node_ready
    from fikm_ros.collision.load import collision_guard
    from fikm_ros.kinematics.urdf import load_urdf
    from fikm_ros.sim.singularity import EXAMPLE_ROBOTS
    from fikm_ros.teleop.params import default_parameters
    path, base, tool = obstacles.ARMS['panda'][:3]
    urdf = str(EXAMPLE_ROBOTS / path)
    p = {**default_parameters('fikm_node'), 'robot': urdf, 'base_link': base, 'tip_link': tool}
    chain = load_urdf(urdf, base, tool)
    collision_guard(p, chain)  # the matrix cached
    best = math.inf
    for _ in range(3):
        t0 = time.perf_counter()
        collision_guard(p, chain)
        best = min(best, time.perf_counter() - t0)
    out: dict[str, Any] = {'robot': 'panda', 'stage_build_s': best}
    robots: dict[str, dict[str, object]] = {
        'node_s': {'robot': urdf, 'base_link': base, 'tip_link': tool, 'collision': 'true'},
        'node_without_collision_s': {'robot': urdf, 'base_link': base, 'tip_link': tool,
                                     'collision': 'false'},
        'arm_7dof_node_s': {'robot': 'arm_7dof'}}
    for key, params in robots.items():
        out[key] = statistics.median(node_ready(params) for _ in range(runs))
    return out


def bench_live_collisions(seconds: float, domain_id: int,
                          collision: bool = True) -> dict[str, Any]:
    """Run fikm_node on the Panda with the three boxes, jogging down onto the table at 50 Hz.

    Returns its CPU [% of a core] over the jog (the monitor listens to the commands only, as
    in :func:`fikm_ros.bench.live.bench_live`), the time from its start to the first
    ~/status the monitor hears (DDS discovery included: 2 to 4 s) [s] and the least distance
    of the arm to the scene [m] (judged offline).
    """
    from geometry_msgs.msg import TwistStamped
    from sensor_msgs.msg import JointState
    from visualization_msgs.msg import Marker, MarkerArray

    from fikm_ros.bench.live import cpu_seconds
    from fikm_ros.live.session import ros_args, watching
    from fikm_ros.msgs.convert import to_stamp
    from fikm_ros.nodes.fikm_node import LATCHED
    from fikm_ros.sim.singularity import EXAMPLE_ROBOTS
    run = obstacles.setup('panda')
    markers = boxes(run)
    assert run.teleop.handle(CollisionObjectsIn(run.t, tuple(markers[1:]))) is None
    path, base, tool, q0, _ = obstacles.ARMS['panda']
    params: dict[str, object] = {
        'robot': str(EXAMPLE_ROBOTS / path), 'base_link': base, 'tip_link': tool,
        'initial_positions': '[' + ', '.join(map(str, q0)) + ']',
        'collision': str(collision).lower()}
    with watching(domain_id) as (monitor, procs):
        procs.start('sim_arm_node', ['sim_arm_node', *ros_args(params)])
        started = time.monotonic()
        procs.start('fikm_node', ['fikm_node', *ros_args(params)])
        monitor.spin_until(lambda: bool(monitor.status), 60.0)
        startup = time.monotonic() - started
        monitor.spin_until(lambda: monitor.last_state() == 'NO_TARGET', 30.0)
        array = MarkerArray()
        for m in markers:
            marker = Marker(ns=m['ns'], id=0, type=Marker.CUBE, action=Marker.ADD)
            p, s = marker.pose.position, marker.scale
            p.x, p.y, p.z = (float(v) for v in m['position'])
            s.x, s.y, s.z = (float(v) for v in m['scale'])
            marker.pose.orientation.w = 1.0
            array.markers.append(marker)
        monitor.create_publisher(MarkerArray, 'collision_objects', LATCHED).publish(array)
        pub = monitor.publisher(TwistStamped, 'target_twist')

        def twist() -> TwistStamped:
            msg = TwistStamped()
            msg.header.stamp = to_stamp(int(monitor.get_clock().now().nanoseconds))
            msg.header.frame_id = base
            msg.twist.linear.z = -obstacles.SPEED
            return msg
        monitor.stream(pub, twist, 1.0)
        monitor.only_commands()  # the node publishes no views nobody needs
        states: list[Any] = []

        def on_state(msg: Any) -> None:
            states.append(np.array(msg.position))
        monitor.create_subscription(JointState, 'joint_states', on_state, 100)
        pid = procs.procs['fikm_node'].pid
        cpu0, wall0 = cpu_seconds(pid), time.monotonic()
        monitor.stream(pub, twist, seconds)
        cpu = (cpu_seconds(pid) - cpu0) / (time.monotonic() - wall0)
    least = min(obstacles.scene_distance(run.guard, q) for q in states[::5]) if states \
        else math.nan
    return {'robot': 'panda', 'scene_objects': len(markers), 'cpu_pct_of_core': cpu * 100,
            'startup_s': startup, 'least_m': least}
