"""Sec. II-F read again: every reading of Fig. 5 on Table III's lines and the paper's paths.

Each reading (:data:`fikm_ros.gain.READINGS`, and the average reading with other peaks) runs
the paper-mode simulation of the three Table III lines, giving ē, e_max and when e_max
happens, and of every tracking path, giving the worst ē against the paper's.
"""
from typing import Any, NamedTuple

import numpy as np

from fikm_ros.controller import ControllerConfig
from fikm_ros.gain import READINGS, GainConfig
from fikm_ros.sim.simulate import prepare, simulate

#: Table III's lines, slowest first (Sec. V-A).
TABLE_III = ('arm7_line_10s', 'arm7_line_5s', 'arm7_line_2s')
#: The paper's tracking paths (Sec. IV-D) besides the lines.
PATHS = ('arm7_curve', 'arm7_complex', 'planar4_curve', 'planar2_curve')
#: Table III as the paper gives it: (ē, e_max) [cm] per line.
PAPER_TABLE_III = ((0.59, 1.10), (0.82, 1.57), (1.05, 3.07))


class Reading(NamedTuple):
    """One reading to try: its name and, for the average reading, other peaks [m]."""

    reading: str
    peaks: tuple[float, float, float] | None = None

    @property
    def label(self) -> str:
        """The reading's name, with its peaks in cm where they are not its own."""
        if self.peaks is None:
            return self.reading
        return f'{self.reading} ({", ".join(f"{100 * p:g}" for p in self.peaks)} cm)'


#: Every reading tried: the four, and the average one with M at 2 and 3 cm and B at 10 cm.
TRIED = tuple(Reading(r) for r in READINGS) + (
    Reading('average', (0.0, 0.02, 2.0)), Reading('average', (0.0, 0.03, 2.0)),
    Reading('average', (0.0, 0.025, 0.10)))


def run_reading(reading: Reading, paths: tuple[str, ...] = PATHS) -> dict[str, Any]:
    """Simulate the Table III lines and ``paths`` in paper mode under one reading.

    Returns a JSON-ready row: per line ē and e_max [cm] and the time of e_max [s] after the
    path's start, ē's growth from the 10 s to the 2 s line (×5 in speed; the paper: ×1.78),
    the largest ē / paper ē over the lines and ``paths``, and the large steps of Sec. IV-C
    (the 2-DOF arm within 1 mm and the 4-DOF within 0.1 mm, both in 1 s in the paper).
    """
    config = ControllerConfig(gain=GainConfig(reading=reading.reading, peaks=reading.peaks))
    steps = {'step2_1mm_s': simulate(prepare('planar2_step'), config).metrics.converge_1mm,
             'step4_0_1mm_s': simulate(prepare('planar4_step'), config).metrics.converge_01mm}
    lines: list[dict[str, Any]] = []
    worst = 0.0
    for name in TABLE_III + paths:
        prep = prepare(name)
        run = simulate(prep, config)
        m = run.metrics
        paper = prep.scenario.paper['e_avg_cm']
        worst = max(worst, m.e_avg * 100 / paper) if paper else worst
        if name in TABLE_III:
            error = np.linalg.norm(run.desired - run.actual, axis=1)
            lines.append({'scenario': name, 'e_avg_cm': round(m.e_avg * 100, 3),
                          'e_max_cm': round(m.e_max * 100, 3),
                          't_e_max_s': round(float(run.t[int(np.argmax(error))]), 2),
                          'duration_s': prep.scenario.duration})
    return {'reading': reading.label, 'lines': lines,
            'e_avg_growth': round(lines[2]['e_avg_cm'] / lines[0]['e_avg_cm'], 2),
            'worst_vs_paper': round(worst, 2),
            **{k: None if v is None else round(v, 2) for k, v in steps.items()}}


def study(tried: tuple[Reading, ...] = TRIED,
          paths: tuple[str, ...] = PATHS) -> list[dict[str, Any]]:
    """Return :func:`run_reading` of every reading in ``tried``."""
    return [run_reading(r, paths) for r in tried]
