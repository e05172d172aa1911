"""The one place that compiles the hot path: ``numba.njit`` with an on-disk cache.

The step runs a few hundred floating-point operations on 2-7 joints; in Python each of them
costs tens of nanoseconds and each numpy call about a microsecond, so the step's kernels
(chain pass and Jacobian, gain, mapping, limits, the rule generator's Eq. 16 loop) are
compiled. They stay plain Python source: ``NUMBA_DISABLE_JIT=1`` runs the very same code
uncompiled. The cache lives beside the sources (or in the user's cache directory when they
are read-only), one directory per version of them (:func:`cache_dir`; ``NUMBA_CACHE_DIR``
overrides it); ``make setup`` fills it (:mod:`fikm_ros.warm`).
"""
from collections.abc import Iterator
from contextlib import contextmanager
import hashlib
import os
from pathlib import Path
import sys
from typing import Any, Callable, TypeVar


@contextmanager
def _absent(*names: str) -> Iterator[None]:
    """Make ``import name`` fail (ImportError) inside, for each name not imported already."""
    hidden = [n for n in names if n not in sys.modules]
    for name in hidden:
        sys.modules[name] = None  # type: ignore[assignment]
    try:
        yield
    finally:
        for name in hidden:
            del sys.modules[name]


# numba imports coverage wherever it is installed (colcon's pytest-cov brings it to most ROS
# machines), to report compiled lines to it: 0.03 to 0.16 s of every node's start-up. And its
# array functions import scipy.linalg, to see whether BLAS is there (0.1 to 0.35 s), which
# no kernel uses (fikm_ros.small_linalg). Unless this process has them already, numba loads
# as if they were not installed; a kernel that used BLAS would import scipy at its first call.
with _absent('coverage', 'scipy'):
    import numba
    import numba.np.arraymath  # noqa: F401 - its BLAS check, here without scipy

F = TypeVar('F', bound=Callable[..., Any])
PACKAGE = Path(__file__).resolve().parent
PREFIX = 'kernels-'  #: the cache directories' names: this prefix and the sources' hash


def cache_dir(package: Path = PACKAGE) -> Path:
    """Return numba's cache directory for the package's sources as they are.

    numba checks a cached kernel against its own file only, and a kernel that calls (or
    inlines) another keeps that one's old code when only the other's file changed: after an
    edit of fk.py the lean step ran the chain pass as it was. So the cache goes in a directory
    named by a hash of the package's source files that compile kernels (those that import
    this module): a change in any of them starts a new one. Beside the sources when they are
    writable, else in the user's cache.
    """
    h = hashlib.sha1()
    for path in sorted(package.rglob('*.py')):
        data = path.read_bytes()
        if b'fikm_ros.compiled import' in data:
            h.update(path.relative_to(package).as_posix().encode())
            h.update(data)
    name = PREFIX + h.hexdigest()[:16]
    if os.access(package, os.W_OK):
        return package / '__pycache__' / name
    return Path.home() / '.cache' / 'fikm_ros' / name


CACHE = None if os.environ.get('NUMBA_CACHE_DIR') else cache_dir()  #: None: the user's choice
if CACHE is not None:
    numba.config.CACHE_DIR = str(CACHE)  # type: ignore[attr-defined]


def kernel(func: F) -> F:
    """Compile func in nopython mode, IEEE arithmetic (no fastmath), cached on disk."""
    return numba.njit(cache=True, nogil=True)(func)  # type: ignore[return-value]


def inlined(func: F) -> F:
    """:func:`kernel`, and inlined where another kernel calls it (numba ``inline='always'``).

    For the small steps of the cycle: a call between compiled functions passes each array as
    a struct and checks for an exception after it, which cost more than their arithmetic.
    Called from Python it is a kernel like any other.
    """
    return numba.njit(cache=True, nogil=True, inline='always')(func)  # type: ignore[return-value]

