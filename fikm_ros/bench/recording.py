"""What recording costs fikm_node at 50 Hz: two runs at once, one recording, one not.

A run's CPU moves by one to three points from one run to the next on this VM (the host's
other guests), more than recording adds, and it moves within seconds: runs taken in turn
still differ by whatever changed between them. Two runs at the same time, each its own
fikm_node, arm and monitor on its own domain, see the same machine: their difference is
what recording costs (the figure is the median difference of the pairs). The recording run
is in turn the one in this process and the one in a child process
(``python -m fikm_ros.bench.recording``), so that whatever the two sides differ in cancels.
"""
import json
import statistics
import subprocess
import sys
import tempfile
from typing import Any

from fikm_ros.bench.live import bench_live

RATE_HZ = 50.0


def _child(seconds: float, domain_id: int, record: bool) -> tuple[subprocess.Popen[str], Any]:
    """Start a run of bench_live in a child process; its output goes to a file (returned)."""
    output = tempfile.TemporaryFile('w+')  # noqa: SIM115 - closed by _result
    child = subprocess.Popen(
        [sys.executable, '-m', 'fikm_ros.bench.recording', str(seconds), str(domain_id),
         'record' if record else 'plain'],
        stdout=output, stderr=subprocess.STDOUT, text=True)
    return child, output


def _result(child: subprocess.Popen[str], output: Any) -> dict[str, Any]:
    """Return a child's run (its last line of output); RuntimeError when it failed."""
    child.wait()
    output.seek(0)
    lines = output.read().splitlines()
    output.close()
    if child.returncode != 0 or not lines:
        raise RuntimeError(f'the benchmark run beside failed ({child.returncode}):\n'
                           + '\n'.join(lines[-30:]))
    return dict(json.loads(lines[-1]))


def bench_recording(seconds: float, domains: tuple[int, int], pairs: int) -> dict[str, Any]:
    """Run fikm_node at 50 Hz recording and not recording at once, pairs times.

    domains: two DDS domains, one for each run of a pair. Returns the recording run whose
    CPU is the median of the recording runs, with every pair's CPU (``pairs``: recording,
    not recording [% of a core]) and the median of their differences (``cpu_over_plain``
    [points]).
    """
    runs: list[tuple[dict[str, Any], dict[str, Any]]] = []
    for k in range(pairs):
        child_records = k % 2 == 0
        child, output = _child(seconds, domains[1], child_records)
        try:
            mine = bench_live(RATE_HZ, seconds, domains[0], record=not child_records)
        finally:
            theirs = _result(child, output)
        runs.append((theirs, mine) if child_records else (mine, theirs))
    recorded = sorted((r for r, _ in runs), key=lambda r: r['cpu_pct_of_core'])
    return {**recorded[len(recorded) // 2],
            'pairs': [(r['cpu_pct_of_core'], p['cpu_pct_of_core']) for r, p in runs],
            'cpu_over_plain': statistics.median(
                r['cpu_pct_of_core'] - p['cpu_pct_of_core'] for r, p in runs)}


def main() -> int:
    """One run for bench_recording: SECONDS DOMAIN record|plain; its JSON on stdout."""
    seconds, domain, kind = sys.argv[1:4]
    print(json.dumps(bench_live(RATE_HZ, float(seconds), int(domain), record=kind == 'record')))
    return 0


if __name__ == '__main__':
    sys.exit(main())
