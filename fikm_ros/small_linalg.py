"""Small dense linear algebra for the kernels, in loops: no BLAS, so numba needs no scipy.

numba calls BLAS (and LAPACK) through scipy for ``@``, ``np.dot`` and ``np.linalg``, and
imports ``scipy.linalg`` whenever its array functions load, to see whether BLAS is there: 0.1
to 0.35 s of every node's start-up on this machine. The kernels' matrices are at most 7 x 7,
where a BLAS call costs more than its arithmetic, so they use these instead, and
:mod:`fikm_ros.compiled` loads numba without scipy (a kernel that still used BLAS would
import it at its first call: ``test_api.py`` checks that a node's kernels do not).
"""
import math

import numpy as np

from fikm_ros.compiled import inlined
from fikm_ros.kinematics.transforms import Array


@inlined
def dot(a: Array, b: Array) -> float:
    """Return a . b of two vectors (n,)."""
    s = 0.0
    for i in range(a.shape[0]):
        s += a[i] * b[i]
    return s


@inlined
def matvec(a: Array, x: Array) -> Array:
    """Return a x (m,) of a (m, n) and x (n,)."""
    m, n = a.shape
    out = np.empty(m)
    for i in range(m):
        s = 0.0
        for j in range(n):
            s += a[i, j] * x[j]
        out[i] = s
    return out


@inlined
def mul_transposed(a: Array, b: Array) -> Array:
    """Return a b^T (m, p) of a (m, n) and b (p, n)."""
    m, n = a.shape
    p = b.shape[0]
    out = np.empty((m, p))
    for i in range(m):
        for k in range(p):
            s = 0.0
            for j in range(n):
                s += a[i, j] * b[k, j]
            out[i, k] = s
    return out


@inlined
def gram(jac: Array, weight: float) -> Array:
    """Return J^T J + weight I (n, n) of J (m, n): symmetric, positive definite for weight > 0."""
    m, n = jac.shape
    out = np.empty((n, n))
    for i in range(n):
        for k in range(i, n):
            s = 0.0
            for r in range(m):
                s += jac[r, i] * jac[r, k]
            out[i, k] = s
            out[k, i] = s
        out[i, i] += weight
    return out


@inlined
def solve_spd_rows(a: Array, rows: Array) -> Array:
    """Return X (p, n) with a X[i] = rows[i] for each row, a (n, n) symmetric positive definite.

    By Cholesky (a = L L^T), forward and back substitution per row; a is not changed.
    """
    n = a.shape[0]
    low = np.zeros((n, n))
    for j in range(n):
        s = a[j, j]
        for k in range(j):
            s -= low[j, k] * low[j, k]
        d = math.sqrt(s)
        low[j, j] = d
        for i in range(j + 1, n):
            t = a[i, j]
            for k in range(j):
                t -= low[i, k] * low[j, k]
            low[i, j] = t / d
    p = rows.shape[0]
    out = np.empty((p, n))
    y = np.empty(n)
    for r in range(p):
        for i in range(n):  # L y = b
            t = rows[r, i]
            for k in range(i):
                t -= low[i, k] * y[k]
            y[i] = t / low[i, i]
        for i in range(n - 1, -1, -1):  # L^T x = y
            t = y[i]
            for k in range(i + 1, n):
                t -= low[k, i] * out[r, k]
            out[r, i] = t / low[i, i]
    return out
