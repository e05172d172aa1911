"""The kernels' loops for small matrices (fikm_ros.small_linalg) against numpy's BLAS/LAPACK."""
import numpy as np
import pytest

from fikm_ros.small_linalg import dot, gram, matvec, mul_transposed, solve_spd_rows


@pytest.mark.parametrize('m, n', [(1, 1), (3, 3), (3, 7), (6, 7), (7, 2)])
def test_products_match_numpy(m, n):
    """a . b, a x, a b^T and J^T J + w I: as numpy computes them, to rounding."""
    rng = np.random.default_rng(m * 10 + n)
    a, b = rng.normal(size=(m, n)), rng.normal(size=(4, n))
    x, y = rng.normal(size=n), rng.normal(size=n)
    assert dot(x, y) == pytest.approx(float(x @ y), rel=1e-12, abs=1e-12)
    np.testing.assert_allclose(matvec(a, x), a @ x, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(mul_transposed(a, b), a @ b.T, rtol=1e-12, atol=1e-12)
    g = gram(a, 1e-3)
    np.testing.assert_allclose(g, a.T @ a + 1e-3 * np.eye(n), rtol=1e-12, atol=1e-12)
    assert np.array_equal(g, g.T)


@pytest.mark.parametrize('n, p', [(1, 1), (6, 3), (7, 5)])
def test_spd_solve_matches_numpy(n, p):
    """W^-1 rows[i] for W = J^T J + ε I, as the damper needs it: numpy's solve, to 1e-9."""
    rng = np.random.default_rng(n + p)
    jac, rows = rng.normal(size=(6, n)), rng.normal(size=(p, n))
    w = gram(jac, 1e-4)
    out = solve_spd_rows(w, rows)
    np.testing.assert_allclose(out, np.linalg.solve(w, rows.T).T, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(w @ out.T, rows.T, rtol=1e-9, atol=1e-9)
    near_singular = gram(np.zeros((6, n)), 1e-6)  # J = 0: only the weight
    np.testing.assert_allclose(solve_spd_rows(near_singular, rows), rows * 1e6, rtol=1e-12)
