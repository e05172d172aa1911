"""``fikm collisions``: a robot's collision shapes and allowed-collision matrix, and the study."""
import argparse
from pathlib import Path
import sys

from fikm_ros.cli.table import dumps, table

STUDY_HEADERS = ['arm', 'arm model', 'mode', 'least to table [cm]', 'stopped at [cm]',
                 'along [%]', 'off [%]', 'fold: base [cm]', 'fold: upper arm [cm]']


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register collisions."""
    p = sub.add_parser(
        'collisions', help="a robot's collision shapes and allowed-collision matrix",
        description="Print the collision shapes of a URDF (with how far each mesh's convex "
                    'hull reaches beyond the mesh) and its allowed-collision matrix: every '
                    'pair of links that is not checked, and why (adjacent, default: in '
                    'contact at home, never or always in contact over 2000 random '
                    'configurations). The matrix is cached; the first run samples (a few '
                    'seconds). With --study, run the collision study on the Panda and UR5 of '
                    'example-robot-data instead (about 30 s).')
    p.add_argument('robot', nargs='?', help='a URDF file, or panda / ur5 (example-robot-data)')
    p.add_argument('--base-link', default=None, help="the chain's base link")
    p.add_argument('--tip-link', default=None, help="the chain's tip link")
    p.add_argument('--study', action='store_true', help='run the table/along/off/fold study')
    p.add_argument('--json', action='store_true', help='print JSON')
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Print the shapes and the matrix, or the study."""
    from fikm_ros.errors import ConfigError
    if args.study:
        return _study(args.json)
    if not args.robot:
        raise ConfigError('give a robot (a URDF path, panda or ur5), or --study')
    from fikm_ros.collision import matrix
    from fikm_ros.collision.guard import CollisionConfig, build_guard
    from fikm_ros.collision.shapes import hull_gap
    from fikm_ros.kinematics.urdf import load_urdf
    from fikm_ros.sim.obstacles import ARMS
    from fikm_ros.sim.singularity import EXAMPLE_ROBOTS
    base, tip = args.base_link, args.tip_link
    if args.robot in ARMS:
        path_in, arm_base, arm_tip = ARMS[args.robot][:3]
        path = EXAMPLE_ROBOTS / path_in
        base, tip = base or arm_base, tip or arm_tip
    else:
        path = Path(args.robot)
    if not base or not tip:
        raise ConfigError('give --base-link and --tip-link for a URDF file')
    chain = load_urdf(path, base, tip)
    guard, dropped = build_guard(chain, path.read_text(), CollisionConfig(), path.resolve().parent,
                                 where=str(path), progress=True)
    if guard is None:
        print(f'{path}: no <collision> shapes on the chain {base} -> {tip}')
        return 0
    shapes = [{'link': s.link, 'kind': s.kind, 'frame': s.k, 'points': len(s.points),
               'hull_beyond_mesh_mm': round(hull_gap(s) * 1e3, 2)} for s in guard.shapes]
    pairs = [{'a': a, 'b': b, 'dropped': why} for (a, b), why in sorted(dropped.items())]
    checked = sorted({matrix._pair(guard.shapes[i].link, guard.shapes[j].link)
                      for i, j in guard.pairs})
    if args.json:
        print(dumps({'shapes': shapes, 'dropped': pairs, 'checked': checked}))
        return 0
    print(table(['link', 'shape', 'frame', 'points', 'hull beyond mesh [mm]'],
                [list(s.values()) for s in shapes]))
    print(f'\nallowed-collision matrix: {len(pairs)} link pairs dropped, {len(checked)} checked '
          f'(cache: {matrix.cache_dir()})')
    print(table(['link', 'link', 'dropped because'], [list(p.values()) for p in pairs]))
    print('\nchecked: ' + ', '.join(f'{a} - {b}' for a, b in checked))
    return 0


def _study(as_json: bool) -> int:
    """Run the study and print it."""
    from fikm_ros.sim.obstacles import study
    rows = study(progress=lambda s: print(s, file=sys.stderr))
    if as_json:
        print(dumps(rows))
        return 0

    def cm(v: object) -> object:
        return None if v is None else round(float(v) * 100, 2)  # type: ignore[arg-type]
    print(table(STUDY_HEADERS, [[r['arm'], r['dynamics'], r['mode'], cm(r['least_arm_m']),
                                 cm(r['stop_m']), round(r['along'] * 100, 1),
                                 round(r['off'] * 100, 1), cm(r.get('fold base')),
                                 cm(r.get('fold upper arm'))] for r in rows]))
    print('(jogs at 5 cm/s: down onto a box under the hand for 4 s, then 2 s along its top and '
          '2 s up; least to table: of the arm at the measured joints; along, off: the speed '
          'over the last second, of the commanded; fold: the least distance of the checked '
          'self pairs on a pose target into the base or the upper arm. scene_min_distance '
          '2 cm, self_min_distance 1 cm; lag: tau 0.15 s, latency 0.05 s)')
    return 0
