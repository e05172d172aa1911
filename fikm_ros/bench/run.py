"""``fikm bench``: every measurement of issue 5 in one run, with progress on stderr."""
import os
import platform
import sys
import time
from typing import Any

from fikm_ros import native
from fikm_ros.bench.compute import (
    LAG_METHOD,
    NODE_METHOD,
    ROBOTS,
    bench_frames,
    bench_robot,
)
from fikm_ros.bench.opcount import table_rows
from fikm_ros.paths import share_dir


def machine() -> str:
    """Return a one-line description of this machine."""
    cpu = platform.processor() or platform.machine()
    try:
        for line in open('/proc/cpuinfo'):
            if line.startswith('model name'):
                cpu = line.split(':', 1)[1].strip()
                break
    except OSError:
        pass
    return f'{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}'


def _python_workload() -> float:
    """A fixed piece of object-heavy Python: 64 tuples in a dict, summed."""
    d = {k: (k * 0.5, str(k)) for k in range(64)}
    return sum(v[0] for v in d.values())


def host_python_us(n: int = 2000) -> float:
    """Return the median time [µs] of a fixed pure-Python workload: the host's speed for Python.

    The VM's speed moves within minutes, and the figures that are mostly Python (replay, the
    node's CPU) move with it, more than compiled code does. This reading, beside replay, tells
    a slower host from slower code.
    """
    clock, samples = time.perf_counter_ns, []
    for _ in range(n):
        t0 = clock()
        _python_workload()
        samples.append(clock() - t0)
    return float(sorted(samples)[n // 2]) * 1e-3


def bench_rules() -> list[dict[str, Any]]:
    """Return the time to generate each robot's rule bases (direct, every row), uncached."""
    from fikm_ros.fuzzy.generate import GenerationConfig, generate
    from fikm_ros.fuzzy.robot_rules import row_bounds
    from fikm_ros.robots import load_robot
    rows = []
    for robot in ROBOTS:
        chain = load_robot(robot)
        t0 = time.perf_counter()
        bounds = sorted(set(round(b, 9) for b in row_bounds(chain, chain.task)))
        sizes = [generate('direct', b, GenerationConfig()).j_breaks.size for b in bounds]
        rows.append({'robot': robot, 'seconds': time.perf_counter() - t0,
                     'rule_bases': len(bounds), 'j_functions': sizes})
    return rows


def bench_replay(quick: bool = False) -> dict[str, Any]:
    """Return the replay speed of the golden 7-DOF line bag: the best of five replays.

    The first replay in a process may also load the compiled kernels (about 0.25 s, in
    ``first_seconds``); the speed is that of the five after it. Then once more asleep
    :data:`ASLEEP_S` before each cycle, as fikm_node is at 50 Hz: a cycle's time, its inputs
    to its outputs compared, hot (``cycle_us``, of the best replay) and so (its CPU time,
    ``asleep_cycle_cpu_us``).
    """
    from fikm_ros.record.bag import read_bag
    from fikm_ros.record.replay import replay
    bag = read_bag(share_dir() / 'bags' / 'arm7_line_5s.mcap')
    first = replay(bag)
    r = min((replay(bag) for _ in range(5)), key=lambda x: x.seconds)
    asleep_s = ASLEEP_S / 4 if quick else ASLEEP_S
    asleep = replay(bag, asleep_s=asleep_s)
    return {'bag': 'arm7_line_5s.mcap', 'cycles': r.cycles, 'seconds': r.seconds,
            'first_seconds': first.seconds, 'cycles_per_s': r.cycles_per_s,
            'matches': r.matches and first.matches and asleep.matches,
            'cycle_us': r.seconds / r.cycles * 1e6, 'asleep_s': asleep_s,
            'asleep_cycle_cpu_us': asleep.cycle_cpu_us}


#: The sleep between two cycles of fikm_node at 50 Hz, less the cycle [s].
ASLEEP_S = 0.02


#: --quick's live runs [s]: each part runs and reports (make test), the figures are make bench's.
QUICK_S = 1.5


def run_bench(quick: bool, live: bool = True, domain: int | None = None,
              second_domain: int | None = None) -> dict[str, Any]:
    """Run everything; quick uses fewer samples and shorter live runs.

    domain: the ROS_DOMAIN_ID of the live runs; second_domain: that of the run beside it
    when two run at once (recording's cost); by default 100 from domain.
    """
    n = 300 if quick else 3000
    say = (lambda text: print(text, file=sys.stderr, flush=True))
    out: dict[str, Any] = {'date': time.strftime('%Y-%m-%d'), 'machine': machine(),
                           'native': native.active(), 'samples': n, 'compute': [],
                           'pinocchio': []}
    for robot in ROBOTS:
        say(f'per-cycle compute: {robot} ...')
        rows, ref = bench_robot(robot, n)
        out['compute'] += rows
        if ref is not None:
            out['pinocchio'].append(ref)
    out['frames'] = bench_frames(n)
    out['operations'] = table_rows()
    say('rule generation ...')
    out['rules'] = bench_rules()
    say('replay ...')
    out['replay'] = {**bench_replay(quick), 'host_python_us': host_python_us()}
    from fikm_ros.bench.collisions import bench_live_collisions, bench_stage, bench_startup
    say('collision stage: the Panda jogging onto a table, beside a wall and a bin ...')
    out['collisions'] = {'stage': bench_stage(), 'startup': bench_startup(1 if quick else 3)}
    from fikm_ros.bench.physics import bench_physics
    say('the physics arm ...')
    out['physics'] = bench_physics()
    out['live'] = []
    if live:
        from fikm_ros.bench.live import bench_live
        from fikm_ros.bench.recording import bench_recording
        domain = 1 + os.getpid() % 100 if domain is None else domain
        if second_domain is None:
            second_domain = domain + 100 if domain + 100 <= 232 else domain - 100
        say('live loop at 50 Hz over DDS ...')
        runs = sorted((bench_live(50.0, QUICK_S if quick else 10.0, domain)
                       for _ in range(1 if quick else 3)), key=lambda r: r['cpu_pct_of_core'])
        out['live'].append({**runs[len(runs) // 2],
                            'cpu_runs': [r['cpu_pct_of_core'] for r in runs]})
        from fikm_ros.bench.floor import bench_floor
        say('the same in turn with a bare node doing its I/O only (the floor) ...')
        out['floor'] = bench_floor(QUICK_S if quick else 10.0, domain, 1 if quick else 2)
        say('the same, recording and not recording at once ...')
        out['live_recorded'] = bench_recording(QUICK_S if quick else 10.0,
                                               (domain, second_domain), 1 if quick else 3)
        for rate, seconds in ((500.0, 10.0), (1000.0, 60.0)):
            say(f'live loop at {rate:g} Hz over DDS ...')
            out['live'].append(bench_live(rate, QUICK_S if quick else seconds, domain,
                                          listen=rate < 1000))
        from fikm_ros.bench.startup import bench_first_command
        say('start-up to the first command, arm_7dof and the Panda with collisions ...')
        out['startup'] = bench_first_command(domain, 1 if quick else 3, cold=not quick)
        from fikm_ros.bench.startup import description_startup
        from fikm_ros.kinematics.urdf_export import chain_to_urdf
        from fikm_ros.robots import load_robot
        say('start-up from /robot_description ...')
        out['startup']['robot_description_s'] = description_startup(
            domain, chain_to_urdf(load_robot('arm_7dof')))
        from fikm_ros.bench.physics import bench_physics_node
        say('sim_arm_node on the physics Panda ...')
        out['physics_node'] = bench_physics_node(QUICK_S if quick else 10.0, domain)
        say('fikm_node on the Panda with three boxes, live at 50 Hz ...')
        out['collisions']['live'] = bench_live_collisions(QUICK_S if quick else 10.0, domain)
        from fikm_ros.bench.view import bench_view
        say('fikm_view with a browser watching ...')
        out['view'] = bench_view(QUICK_S if quick else 10.0, domain)
    out['targets'] = targets(out)
    return out


def _row(out: dict[str, Any], robot: str, method: str) -> dict[str, Any]:
    return next(r for r in out['compute'] if r['robot'] == robot and r['method'] == method)


def targets(out: dict[str, Any]) -> list[dict[str, Any]]:
    """Return each target of issue 5 with the measured value and whether it is met."""
    fikm, dls = _row(out, 'arm_7dof', 'fikm'), _row(out, 'arm_7dof', 'dls')
    checks = [
        ('arm_7dof FIKM mapping / DLS mapping', fikm['mapping_median_us'] /
         dls['mapping_median_us'], '<=', 0.4),
        ('arm_7dof FIKM step / DLS step', fikm['step_median_us'] / dls['step_median_us'],
         '<=', 0.8),
        ('arm_7dof FIKM step median [µs]', fikm['step_median_us'], '<=', 25.0),
        ('arm_7dof FIKM step, lag loop (commanded, acceleration limits) median [µs]',
         _row(out, 'arm_7dof', LAG_METHOD)['step_median_us'], '<=', 5.0),
        ('arm_7dof step: lag loop - paper loop [µs]',
         _row(out, 'arm_7dof', LAG_METHOD)['step_median_us'] - fikm['step_median_us'], '<=',
         3.0),
        ('arm_7dof node default cycle (50 iterations) median [µs]',
         _row(out, 'arm_7dof', NODE_METHOD)['step_median_us'], '<=', 150.0),
        ('a pose in a moving frame - in the base [µs]',
         out['frames']['moving_median_us'] - out['frames']['base_median_us'], '<=', 2.0),
        ('replay [cycles/s]', out['replay']['cycles_per_s'], '>=', 20000.0),
        ('slowest rule generation [s]', max(r['seconds'] for r in out['rules']), '<=', 1.0),
    ]
    pin = [p for p in out['pinocchio'] if p['robot'] == 'arm_7dof']
    if pin:
        ref = pin[0]  # each against Pinocchio in the same turns (bench_robot)
        checks.insert(2, ('arm_7dof FIKM step / Pinocchio+DLS step, in turns',
                          ref['fikm_median_us'] / ref['step_median_us'], '<=', 2.0))
        checks.insert(3, ('arm_7dof FIKM lag-loop step / Pinocchio+DLS step, in turns',
                          ref['lag_median_us'] / ref['step_median_us'], '<=', 0.4))
    for live in out['live']:
        rate = live['rate_hz']
        checks.append((f'{rate:g} Hz: |rate error| [%]', abs(live['rate_error_pct']), '<=',
                       0.5 if rate == 50 else 2.0 if rate == 500 else 1.0))
        if rate == 50:
            checks.append(('50 Hz: timer jitter p99 [ms]', live['jitter_p99_ms'], '<=', 2.0))
            checks.append(('50 Hz: fikm_node CPU [% of a core]', live['cpu_pct_of_core'],
                           '<=', 5.0))
            if 'live_recorded' in out:
                checks.append(('50 Hz, recording: fikm_node CPU over not recording, at '
                               'once [points]', out['live_recorded']['cpu_over_plain'], '<=',
                               1.0))
        if rate == 1000:
            checks += [('1 kHz: cycle p99, publishing included [µs]', live['cycle_p99_us'],
                        '<=', 1000.0),
                       ('1 kHz: deadlines missed in a row, most', live['missed_in_a_row'],
                        '<=', 1.0)]
    col = out.get('collisions') or {}
    if col:
        checks += [('Panda collision stage, self pairs + 3 boxes, median [µs]',
                    col['stage']['median_us'], '<=', 100.0),
                   ('Panda collision stage, self pairs + 3 boxes, p99 [µs]',
                    col['stage']['p99_us'], '<=', 300.0),
                   ('Panda fikm_node start-up, matrix cached [s]',
                    col['startup']['node_s'], '<=', 3.0),
                   ('arm_7dof fikm_node start-up, process start to node ready [s]',
                    col['startup']['arm_7dof_node_s'], '<=', 1.5)]
    for row in out.get('physics', []):
        checks.append((f'{row["robot"]} physics arm, 1 ms steps: x real time',
                       row['real_time_factor'], '>=', 20.0))
    if 'physics_node' in out:
        checks.append(('sim_arm_node on physics (Panda): |joint_states rate error| [%]',
                       abs(out['physics_node']['rate_error_pct']), '<=', 1.0))
    if 'live' in col:
        checks += [('Panda + 3 boxes, 50 Hz: fikm_node CPU [% of a core]',
                    col['live']['cpu_pct_of_core'], '<=', 10.0)]
    start = out.get('startup') or {}
    if start:
        checks += [('arm_7dof: process start to first command, cache warm [s]',
                    start['arm_7dof_s'], '<=', 1.5),
                   ('Panda with collisions: process start to first command, cache warm [s]',
                    start['panda_collision_s'], '<=', 3.0),
                   ('arm_7dof: URDF on /robot_description to fikm_node built from it [s]',
                    start['robot_description_s'], '<=', 2.0)]
    view = out.get('view') or {}
    if 'view_cpu_pct_of_core' in view:
        checks.append(('fikm_view watched, 50 Hz joint states: CPU [% of a core]',
                       view['view_cpu_pct_of_core'], '<=', 25.0))
        checks.append(('fikm_node beside a watched view: |rate error| [%]',
                       abs(view['node_rate_hz'] - 50.0) / 50.0 * 100, '<=', 0.5))
    return [{'target': name, 'measured': value, 'limit': f'{op} {limit:g}',
             'met': value <= limit if op == '<=' else value >= limit}
            for name, value, op, limit in checks]
