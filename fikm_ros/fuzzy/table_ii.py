"""The paper's Table II as a rule base, and a column-by-column comparison with a generated one.

Table II gives w for J_ij in [-1.5, 1.5] (Sec. III) but not where its 15 J functions peak.
Its columns fit peaks at 0 and ±1.5 / 2^k, k = 0..6: the midpoint splits of Sec. II-D taken
towards J = 0. With those peaks its e_inf over Eq. 9's table is 0.00106 in dr units and
0.00242 in dθ units (:func:`fikm_ros.fuzzy.generate.inference_error`).
"""
from typing import NamedTuple

import numpy as np

from fikm_ros.fuzzy.rulebase import RuleBase

#: Table II's first row, w for dr_i at -0.1 (M_1A); the third row is its negative, the
#: second (dr_i = 0) is zero.
ROW_A = (0.0667, 0.1163, 0.2502, 0.4749, 1.1398, 1.5197, 1.6174, -1.7134,
         -1.6174, -1.5197, -1.1398, -0.4749, -0.2502, -0.1163, -0.0667)

#: The J_ij range of Table II (Sec. III: "J_ij varies from -1.5 to 1.5").
J_MAX = 1.5


def table_ii() -> RuleBase:
    """Return Table II as a direct rule base over the inferred peaks (module docstring)."""
    half = [-J_MAX / 2 ** k for k in range(7)]
    j_breaks = np.array(half + [0.0] + [-v for v in reversed(half)])
    row = np.array(ROW_A)
    w = np.vstack([row, np.zeros_like(row), -row])
    return RuleBase('direct', np.array([-0.1, 0.0, 0.1]), j_breaks, w, J_MAX)


class Column(NamedTuple):
    """One J peak of either table; a w is None where that table has no function there."""

    j: float
    paper_w: float | None  # Table II's w at dr_i = -0.1
    ours_w: float | None  # the generated w at dr_i = -0.1


def compare(rb: RuleBase) -> list[Column]:
    """Pair the columns of ``rb`` with Table II's by where their J functions peak.

    ``rb`` must be fuzzified over J in ±1.5 with dr peaks at -0.1, 0, 0.1 (``fikm rules
    planar_2dof``). Returns one column per peak of either table, in order of J.
    """
    paper = table_ii()

    def at(r: RuleBase, j: float) -> float | None:
        hit = np.flatnonzero(np.isclose(r.j_breaks, j, rtol=0.0, atol=1e-9))
        return float(r.w[0, hit[0]]) if hit.size else None
    peaks = np.unique(np.round(np.concatenate([paper.j_breaks, rb.j_breaks]), 9))
    return [Column(float(j), at(paper, j), at(rb, j)) for j in peaks]
