"""``fikm bench``: cost per cycle, rule generation, replay speed and the live loop."""
import argparse
from typing import Any

from fikm_ros.cli.table import dumps, table


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register bench."""
    b = sub.add_parser('bench', help='measure cost per cycle, replay speed and the live loop',
                       description='Benchmark FIKM against DLS, the pseudo-inverse, the '
                                   'transpose and Pinocchio + DLS in one run; rule '
                                   'generation; replay speed; the live loop over DDS.')
    b.add_argument('--quick', action='store_true', help='fewer samples, short live runs')
    b.add_argument('--no-live', action='store_true', help='skip the live loop over DDS')
    b.add_argument('--json', action='store_true', help='print JSON')
    b.add_argument('--domain-id', type=int, default=None, metavar='ID',
                   help='ROS_DOMAIN_ID of the live runs (default: from the pid)')
    b.add_argument('--second-domain-id', type=int, default=None, metavar='ID',
                   help='ROS_DOMAIN_ID of the run beside it, when two run at once to '
                        "measure recording's cost (default: 100 from --domain-id)")
    b.add_argument('--output', default='bench.json', metavar='PATH',
                   help='also write the results as JSON here (default: %(default)s; '
                        "'' for none)")
    b.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Run the benchmark and print it."""
    from fikm_ros.bench.run import run_bench
    out = run_bench(args.quick, not args.no_live, args.domain_id, args.second_domain_id)
    if args.output:
        with open(args.output, 'w') as f:
            f.write(dumps(out) + '\n')
    if args.json:
        print(dumps(out))
        return 0
    print(render(out))
    return 0


def render(out: dict[str, Any]) -> str:
    """Return the benchmark as plain tables."""
    f1 = (lambda v: None if v is None else round(v, 1))
    compiled = 'compiled' if out.get('native') else 'interpreted'
    parts = [f'fikm bench, {out["date"]}, {out["machine"]}, the cycle\'s Python {compiled} '
             f'(fikm_ros.native), {out["samples"]} samples per row\n',
             'Per-cycle compute [µs] (whole step: FK, Jacobian, mapping, gain, limits):',
             table(['robot', 'rows', 'method', 'step p50', 'step p99', 'mapping p50',
                    'mapping p99'],
                   [[r['robot'], r['rows'], r['method'], f1(r['step_median_us']),
                     f1(r['step_p99_us']), f1(r['mapping_median_us']), f1(r['mapping_p99_us'])]
                    for r in out['compute']] +
                   [[p['robot'], '', p['method'], f1(p['step_median_us']),
                     f1(p['step_p99_us']), '', ''] for p in out['pinocchio']] +
                   [[p['robot'], '', f'{p["method"]} alone', f1(p['alone_median_us']), '', '',
                     ''] for p in out['pinocchio']]),
             f'\nA pose target taken [µs, median]: in the base frame '
             f'{out["frames"]["base_median_us"]:.1f}, in a moving frame (link7) '
             f'{out["frames"]["moving_median_us"]:.1f}',
             '\nOperations per cycle (Table IV; ours: a hand count of the code, opcount.py):',
             table(['robot', 'method', 'mul/div', 'add/sub', 'sin/cos', 'inverse', 'sqrt',
                    'UCP'],
                   [[r['robot'], r['method'], r['mul_div'], r['add_sub'], r['sin_cos'],
                     r['inverse'], r['sqrt'], r['ucp']] for r in out['operations']]),
             '\nRule generation (direct rule bases, every row bound):',
             table(['robot', 'seconds', 'rule bases', 'J functions'],
                   [[r['robot'], round(r['seconds'], 3), r['rule_bases'],
                     str(r['j_functions'])] for r in out['rules']]),
             f'\nReplay of {out["replay"]["bag"]}: {out["replay"]["cycles"]} cycles, '
             f'{out["replay"]["cycles_per_s"]:.0f} cycles/s (best of 5), '
             f'{"exact" if out["replay"]["matches"] else "NOT exact"}; a fixed piece of Python '
             f'beside it (the host\'s speed): {out["replay"].get("host_python_us", 0.0):.2f} µs'
             f'\nA replayed cycle, its inputs to its outputs compared: '
             f'{out["replay"]["cycle_us"]:.1f} µs hot, '
             f'{out["replay"]["asleep_cycle_cpu_us"]:.1f} µs of CPU after '
             f'{out["replay"]["asleep_s"] * 1e3:g} ms asleep (as fikm_node at 50 Hz)']
    if out['live']:
        parts += ['\nLive loop over DDS (fikm_node + sim_arm_node, target_pose at 50 Hz; '
                  "'-': not listened to, fikm_node's own /diagnostics; steal: the time the "
                  "host took this machine's CPUs meanwhile):",
                  table(['rate', 's', 'achieved', 'jitter p50', 'p99', 'max [ms]',
                         'latency p50', 'p99 [ms]', 'cycle p99 [µs]', 'missed',
                         'in a row', 'CPU [%]', 'steal [s]'],
                        [[r['rate_hz'], r['seconds'], round(r['achieved_hz'], 2),
                          *(round(r[k], 3) if k in r else '-' for k in (
                              'jitter_p50_ms', 'jitter_p99_ms', 'jitter_max_ms',
                              'latency_p50_ms', 'latency_p99_ms')), f1(r['cycle_p99_us']),
                          r['missed_deadlines'], r['missed_in_a_row'],
                          round(r['cpu_pct_of_core'], 1), round(r.get('steal_s', 0.0), 2)]
                         for r in out['live']])]
        if 'live_recorded' in out:
            rec = out['live_recorded']
            pairs = '; '.join(f'{r:.1f} and {p:.1f}' for r, p in rec.get('pairs', ()))
            plain = ', '.join(f'{c:.1f}' for c in out['live'][0].get('cpu_runs', ()))
            parts.append(f'50 Hz runs alone: fikm_node {plain} % of a core (the table: the '
                         f'median run).\nRecording (MCAP), beside a run not recording at '
                         f'once: fikm_node {rec["cpu_over_plain"]:+.1f} points (the median '
                         f'difference; recording and not: {pairs} % of a core)')
    floor = out.get('floor')
    if floor:
        turns = '; '.join(f'{f:.1f} and {n:.1f}' for f, n in zip(
            floor['floor_pct_of_core'], floor['node_pct_of_core']))
        parts.append(f"The floor, a bare rclpy node doing fikm_node's I/O only at 50 Hz "
                     f'(fikm_ros.bench.floor), in turn with fikm_node: {turns} % of a core; '
                     f'fikm_node {floor["over_floor_points"]:+.1f} points over it (the median)')
    start = out.get('startup')
    if start:
        parts.append('\nProcess start to the first command [s], DDS included: ' + ', '.join(
            f'{k[:-2].replace("_", " ")} {v:.2f}' for k, v in start.items()))
    view = out.get('view')
    if view and 'skipped' in view:
        parts.append(f'\nfikm_view: skipped ({view["skipped"]})')
    elif view:
        parts.append(
            f'\nfikm_view watched by headless chromium, joint states at 50 Hz, the arm moving: '
            f'fikm_view {view["view_cpu_pct_of_core"]:.1f} % of a core, fikm_node '
            f'{view["node_cpu_pct_of_core"]:.1f} % at {view["node_rate_hz"]:.2f} Hz; the page '
            f'draws {view["page_fps"]:.1f} frames/s (SwiftShader: WebGL without a GPU)')
    parts += ['\nTargets:',
              table(['target', 'measured', 'limit', 'met'],
                    [[t['target'], round(t['measured'], 3), t['limit'],
                      'yes' if t['met'] else 'NO'] for t in out['targets']])]
    return '\n'.join(parts)
