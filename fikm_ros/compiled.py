"""The one place that compiles the hot path: ``numba.njit`` with an on-disk cache.

The step runs a few hundred floating-point operations on 2-7 joints; in Python each of them
costs tens of nanoseconds and each numpy call about a microsecond, so the step's kernels
(chain pass and Jacobian, gain, mapping, limits, the rule generator's Eq. 16 loop) are
compiled. They stay plain Python source: ``NUMBA_DISABLE_JIT=1`` runs the very same code
uncompiled. The cache lives beside the sources (or in numba's per-user cache directory when
that is read-only); ``make setup`` fills it (:mod:`fikm_ros.warm`).
"""
from typing import Any, Callable, TypeVar

import numba

F = TypeVar('F', bound=Callable[..., Any])


def kernel(func: F) -> F:
    """Compile func in nopython mode, IEEE arithmetic (no fastmath), cached on disk."""
    return numba.njit(cache=True, nogil=True)(func)  # type: ignore[return-value]
