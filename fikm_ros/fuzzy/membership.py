"""Triangular membership functions that sum to one (Sec. II-D, Fig. 7-8)."""
import numpy as np
from numpy.typing import NDArray

from fikm_ros.kinematics.transforms import Array

#: What :func:`memberships` gives: the left function's index k (P,) and t (P,) in [0, 1].
Memberships = tuple[NDArray[np.intp], Array]


def memberships(breakpoints: Array, x: Array) -> Memberships:
    """Evaluate a triangular partition at x.

    The m-th function peaks (value 1) at ``breakpoints[m]`` and falls linearly to 0 at its
    neighbours; the outer two are shoulders, and x is clamped into the range, so the functions
    sum to 1 everywhere. At most two are non-zero: function ``k`` with ``1 - t`` and ``k + 1``
    with ``t``.

    Args:
        breakpoints: Sorted peaks (N,), N >= 2.
        x: Inputs (P,).

    Returns:
        k (P,) int, the left function's index, and t (P,) in [0, 1].

    """
    b = breakpoints
    xc = np.clip(x, b[0], b[-1])
    k = np.clip(np.searchsorted(b, xc, side='right') - 1, 0, len(b) - 2)
    t = (xc - b[k]) / (b[k + 1] - b[k])
    return k, t


def infer(w: Array, dr_m: Memberships, j_m: Memberships) -> Array:
    """Eq. 14-15: Σ_k μ_k w_k over the four rules around each input, from both memberships.

    w (N_dr, N_J) holds the consequents; dr_m and j_m are :func:`memberships` of the inputs.
    """
    (kq, tq), (kr, tr) = dr_m, j_m
    return ((1 - tq) * ((1 - tr) * w[kq, kr] + tr * w[kq, kr + 1])
            + tq * ((1 - tr) * w[kq + 1, kr] + tr * w[kq + 1, kr + 1]))
