"""fikm_node's /diagnostics: one DiagnosticStatus per period, for diagnostic_aggregator.

The same level as ``~/status`` (OK, WARN, ERROR from the state), over the period: the
achieved rate, the cycle time's 99th percentile, the deadlines the cycle missed, the age of
each input, and the last cycle's error, gain and arm latency.
"""
import math

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
import numpy as np

from fikm_ros.msgs.convert import to_stamp
from fikm_ros.teleop.output import CycleOutput

NAME = 'fikm_node: IK loop'  #: the status's name (its first word names the node)


def _fmt(v: float, digits: int = 6) -> str:
    """Format a value ('' when not known)."""
    return f'{v:.{digits}g}' if math.isfinite(v) else ''


class Diagnostics:
    """Collects the cycles of a period and builds the DiagnosticArray."""

    def __init__(self, hardware_id: str) -> None:
        """Start an empty period for the robot named hardware_id."""
        self.hardware_id = hardware_id
        self._cycle_us: list[float] = []
        self._first_ns: int | None = None
        self._last_ns = 0
        self._last: CycleOutput | None = None

    def cycle(self, out: CycleOutput, ns: int, cycle_us: float) -> None:
        """Count a cycle at ns [ns] that took cycle_us [µs]."""
        self._cycle_us.append(cycle_us)
        self._first_ns = ns if self._first_ns is None else self._first_ns
        self._last_ns = ns
        self._last = out

    def array(self, ns: int, input_ns: dict[str, int],
              missed: tuple[int, int] | None = None) -> DiagnosticArray:
        """Return the period's DiagnosticArray at ns [ns] and start a new period.

        input_ns: the receive time [ns] of the last message of each input role. missed: the
        cycle clock's deadlines skipped since start, and the longest run of them in a row in
        the period (:class:`fikm_ros.nodes.ticker.Ticker`; None under simulated time).
        """
        status = DiagnosticStatus(name=NAME, hardware_id=self.hardware_id)
        out, times = self._last, self._cycle_us
        if out is None:
            status.level, status.message = DiagnosticStatus.WARN, 'no cycle in the period'
        else:
            status.level, status.message = bytes([out.level]), f'{out.state}: {out.detail}'
        # From the period's first cycle to its last (to the publish time instead, a period of
        # N cycles read up to one cycle long: 49 Hz for 50).
        span = (self._last_ns - self._first_ns) * 1e-9 if self._first_ns is not None else 0.0
        values = {
            'rate_hz': _fmt((len(times) - 1) / span if span > 0 and times else math.nan, 5),
            'cycle_time_p99_us': _fmt(float(np.percentile(times, 99)) if times else math.nan, 4),
            'state': str(out.state) if out else '',
            'error_m': _fmt(out.error_m) if out else '',
            'gain': _fmt(out.gain) if out else '',
            'arm_latency_s': _fmt(out.arm_latency_s) if out else '',
            'arm_lag_s': _fmt(out.arm_lag_s) if out else '',
            'nearest_m': _fmt(out.nearest_m) if out else '',  # the collision stage's
            'nearest_pair': out.nearest_pair if out else '',
        }
        if missed is not None:
            values['missed_deadlines'], values['missed_in_a_row'] = str(missed[0]), \
                str(missed[1])
        for role, received in sorted(input_ns.items()):
            values[f'{role}_age_s'] = _fmt((ns - received) * 1e-9, 4)
        status.values = [KeyValue(key=k, value=v) for k, v in values.items()]
        msg = DiagnosticArray(status=[status])
        msg.header.stamp = to_stamp(ns)
        self._cycle_us, self._first_ns = [], None
        return msg
