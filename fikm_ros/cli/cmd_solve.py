"""``fikm solve``: one-shot IK by running the mapping to convergence."""
import argparse

import numpy as np

from fikm_ros.cli.table import dumps, table
from fikm_ros.controller import ControllerConfig
from fikm_ros.errors import ConfigError, NotConverged
from fikm_ros.kinematics.transforms import quat_to_matrix
from fikm_ros.robots import load_robot
from fikm_ros.sim.solve import Solution, solve


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register the command."""
    p = sub.add_parser('solve', help='one-shot IK to a target',
                       description="Run the FIKM mapping from the robot's home (or --seed) "
                                   'until the end-effector is at the target. Exits 1 when it '
                                   'does not converge (out of reach, say).')
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument('--robot', help='bundled robot name or DH .yaml path')
    src.add_argument('--urdf', help='URDF file (with --base and --tip)')
    src.add_argument('--random-set', action='store_true',
                     help='solve the 24 random targets on the Panda, UR5, Kinova and Z1 URDFs '
                          'of example-robot-data (sim/solve_set.py); print each, and exit 1 '
                          'unless every one is within 1 mm and 0.01 rad')
    p.add_argument('--base', default='base_link', help='URDF base link')
    p.add_argument('--tip', default='tool0', help='URDF tip link')
    p.add_argument('--target', type=float, nargs='+', metavar='V',
                   help='X Y Z [m], then QX QY QZ QW for --task pose')
    p.add_argument('--task', choices=('xy', 'xyz', 'pose'), help='task space (robot default)')
    p.add_argument('--seed', type=float, nargs='+', help='start joint positions')
    p.add_argument('--method', default='fikm', help='mapping (default fikm)')
    p.add_argument('--tolerance', type=float, default=1e-4, help='error tolerance [m]')
    p.add_argument('--max-cycles', type=int, default=3000, help='give up after this many')
    p.add_argument('--iterations', type=int, default=50,
                   help="mapping iterations a cycle (fikm_node's iterations; 1: the paper's "
                        'one step a cycle)')
    p.add_argument('--restarts', type=int, default=10,
                   help='start again from random joints this many times when stuck '
                        '(default 10)')
    p.add_argument('--json', action='store_true', help='print JSON')
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Solve and print."""
    if args.random_set:
        return _random_set(args)
    if args.target is None:
        raise ConfigError('--target X Y [Z] [QX QY QZ QW] is needed (or --random-set)')
    chain = load_robot(args.urdf or args.robot, args.base, args.tip, args.task)
    task = args.task or chain.task
    if len(args.target) not in (2, 3, 7):
        raise ConfigError(f'--target takes X Y [Z] [QX QY QZ QW], got {len(args.target)} values')
    position = np.zeros(3)
    position[:min(3, len(args.target))] = args.target[:3]
    rotation = None
    if len(args.target) == 7:
        quat = np.array(args.target[3:])
        if np.linalg.norm(quat) < 1e-9:
            raise ConfigError('--target quaternion is zero')
        rotation = quat_to_matrix(quat / np.linalg.norm(quat))
    elif task == 'pose':
        raise ConfigError('--task pose needs --target X Y Z QX QY QZ QW')
    seed = None
    if args.seed is not None:
        if len(args.seed) != chain.n:
            raise ConfigError(f'--seed has {len(args.seed)} values for {chain.n} joints')
        seed = np.array(args.seed)
    config = ControllerConfig(task=task, method=args.method, iterations=args.iterations)
    try:
        sol, ok = solve(chain, position, rotation, seed, config, args.tolerance,
                        args.max_cycles, args.restarts), True
    except NotConverged as exc:
        assert isinstance(exc.result, Solution)
        sol, ok = exc.result, False
    if args.json:
        print(dumps({'robot': chain.name, 'joints': dict(zip(chain.joint_names,
                                                             sol.q.round(6).tolist())),
                     'error_m': sol.error, 'cycles': sol.cycles, 'converged': ok}))
    else:
        print(table(['joint', 'position'], list(zip(chain.joint_names, sol.q.tolist()))))
        print(f'residual error {sol.error * 1000:.4f} mm after {sol.cycles} cycles: '
              + ('converged' if ok else f'NOT converged within {args.tolerance * 1000:g} mm'))
    return 0 if ok else 1


def _random_set(args: argparse.Namespace) -> int:
    """Solve the random set; print a row each and the worst figures."""
    from fikm_ros.sim.solve_set import solve_set
    rows = solve_set(args.iterations)
    if not rows:
        raise ConfigError('--random-set needs example-robot-data (make setup installs it)')
    good = [r['converged'] and r['position_mm'] < 1.0 and r['orientation_rad'] < 0.01
            for r in rows]
    if args.json:
        print(dumps(rows))
    else:
        print(table(['arm', 'task', 'converged', 'mm', 'rad', 'cycles', 's'],
                    [[r['arm'], r['task'], r['converged'], round(r['position_mm'], 4),
                      round(r['orientation_rad'], 5), r['cycles'], round(r['seconds'], 3)]
                     for r in rows]))
        print(f'{sum(good)} of {len(rows)} within 1 mm and 0.01 rad; slowest '
              f'{max(r["seconds"] for r in rows):.3f} s')
    return 0 if all(good) else 1
