"""Automatic generation of a rule base from a data table (Sec. II-C, II-D, Fig. 3-4, Eq. 9-22).

Two generators, ``GenerationConfig.generator``:

- ``paper`` (the default): Fig. 3 as written, with the one reading that reproduces Table II.
  The table is swept in the paper's order (J_ij from J_min to J_max, at each J every dθ from
  -0.1/J_max up), splits are single, the regions' errors are Eq. 15's dθ terms, and e_inf
  (Eq. 17) is measured in dr units, mean |J_ij (dθ* - dθ)|: the error dr_i that the model's
  error makes through Eq. 3. w is kept odd in dr_i, as Table II is (its rows A and C are
  negatives, row B is zero), and not in J_ij (Table II's centre column is ±1.7134). Without
  it the sweep's order leaves |w| up to 0.035 at dr_i = 0, a command at zero error. The paper
  does not name the unit; with Table II's own w and dyadic J peaks (±1.5 / 2^k), e_inf is
  0.00106 in dr and 0.00242 in dθ, so only the dr reading lets the paper's table pass its
  own e_max = 0.0013. 14 J functions for any J_max (the table scales with it).
- ``symmetric`` (the first generator of this project): e_inf in dθ units as Eq. 17 is
  printed, a mirrored sweep, mirrored splits and w projected to be odd in dr_i and J_ij. It
  fits dθ_ij far closer near J_ij = 0 (87 functions for J_max 1.5), and is odd in J_ij too;
  it stops at ``max_functions`` above e_max for J_max near 1 (puma560).
"""
from dataclasses import dataclass, replace
import time
from typing import Callable, NamedTuple

import numpy as np

from fikm_ros.compiled import kernel
from fikm_ros.errors import ConfigError
from fikm_ros.fuzzy.membership import Memberships, infer, memberships
from fikm_ros.fuzzy.rulebase import RuleBase
from fikm_ros.kinematics.transforms import Array

#: The rule generators (module docstring).
GENERATORS = ('paper', 'symmetric')


@dataclass(frozen=True)
class GenerationConfig:
    """The constants of Sec. II-C/D.

    Attributes:
        generator: ``'paper'`` or ``'symmetric'`` (see the module's docstring).
        c_w: Learning rate of Eq. 16.
        e_max: Stop when the mean inference error (Eq. 17) is below this.
        de_max: Refine without new rules while e_inf falls by more than this (Δe_max).
        dr_range: Fuzzified dr range [m] (Eq. 10).
        j_steps: J is swept in j_max / j_steps increments (Eq. 9: 1000).
        dtheta_step: dθ is swept in dtheta_step / j_max increments (Eq. 9: 0.04).
        max_functions: Stop splitting J_ij beyond this many functions.
        max_iterations: Give up after this many passes over the data.

    """

    def __post_init__(self) -> None:
        """Reject an unknown generator."""
        if self.generator not in GENERATORS:
            raise ConfigError(f'generator {self.generator!r}: one of {", ".join(GENERATORS)}')

    generator: str = 'paper'
    c_w: float = 0.6
    e_max: float = 0.0013
    de_max: float = 5e-6
    dr_range: float = 0.1
    j_steps: int = 1000
    dtheta_step: float = 0.04
    max_functions: int = 101
    max_iterations: int = 3000


class DataTable(NamedTuple):
    """The input/output table of Eq. 9: rows (dr_i, J_ij, out)."""

    dr: Array  # (P,) [m]
    jac: Array  # (P,)
    out: Array  # (P,)


def data_table(kind: str, j_max: float,
               config: GenerationConfig = GenerationConfig()) -> DataTable:
    """Build Eq. 9's table for the direct (out = dθ) or indirect (out = J dr, Eq. 28) model.

    J is swept over [-j_max, j_max] in j_max/1000 steps and dθ over [-0.1/j_max, 0.1/j_max]
    in 0.04/j_max steps, so dr = J dθ stays in [-0.1, 0.1] (Eq. 10). The order matters to
    the online updates of Eq. 16. ``paper``: as Sec. II-C words it, J from J_min up and at
    each J the dθ from the lowest up. ``symmetric``: |J| from j_max down, each point with its
    three mirror images (-J, -dθ), (J, -dθ), (-J, dθ), so no side of the odd table is favoured.
    """
    lim = config.dr_range / j_max
    n_half = int(round(config.dr_range / config.dtheta_step))  # 0.1 / 0.04 -> 2, i.e. 3 values
    dtheta = np.linspace(lim, lim - n_half * config.dtheta_step / j_max, n_half + 1)
    rows: list[tuple[float, float]] = []
    if config.generator == 'paper':
        up = np.concatenate([-dtheta, dtheta[::-1]])  # -0.1, -0.06, -0.02, 0.02, 0.06, 0.1
        rows = [(jac, v) for jac in np.linspace(-j_max, j_max, 2 * config.j_steps + 1)
                for v in up]
    else:
        for jac in np.linspace(j_max, 0.0, config.j_steps + 1):
            for v in dtheta:
                if jac > 0:
                    rows += [(jac, v), (-jac, -v), (jac, -v), (-jac, v)]
                else:
                    rows += [(0.0, v), (0.0, -v)]
    table = np.array(rows)
    jj, tt = table[:, 0], table[:, 1]
    out = tt if kind == 'direct' else jj * jj * tt
    return DataTable(jj * tt, jj, out)


def inference_error(err: Array, jac: Array, generator: str) -> float:
    """Eq. 17: the mean of |err| over the table, err = out* - out (P,).

    ``paper`` measures the error in dr units, |J_ij err| (module docstring); ``symmetric`` in
    the output's.
    """
    if generator == 'paper':
        return float(np.mean(np.abs(jac * err)))
    return float(np.mean(np.abs(err)))


def generate(kind: str, j_max: float, config: GenerationConfig = GenerationConfig(),
             progress: Callable[[str], None] | None = None) -> RuleBase:
    """Generate the rule base of one dθ_ij (Fig. 3).

    Start from three evenly spaced functions per input and w = 0 (Eq. 11-13). Each pass
    updates the w_k point by point (Eq. 14-16), then computes e_inf (Eq. 17) and Δe_inf
    (Eq. 18). Stop when e_inf < e_max; keep refining while e_inf still falls by more than
    Δe_max; otherwise split the region of largest error (Fig. 4) and initialise the new
    rules from their neighbours (Eq. 19-22).

    Choices where the paper is open or loose, each kept small:

    - Fig. 3's test is read as its prose states it: refine while -Δe_inf > Δe_max, else split.
    - Regions are split along J_ij only: dθ_ij = dr_i / J_ij is linear in dr_i, so a new dr_i
      function cannot lower the error (the paper, too, ends with 3 functions for dr_i).
    - A region's error sums Eq. 15's terms |dθ* - dθ| over its rows (Sec. II-D's words).
    - New rules are the linear interpolation of their neighbours: Eq. 19's mean at a midpoint
      split, and the model's output is unchanged by the split.
    - The indirect model (Eq. 28) has no table in the paper; it is always made ``symmetric``.
    - After each pass w is projected onto functions odd in dr_i (``paper``), or odd in dr_i
      and in J_ij (``symmetric``, whose splits are mirrored too: a peak at c brings one at -c).
    """
    start = time.perf_counter()
    if kind == 'indirect':  # J dr is bilinear: symmetric makes it exact with 3 x 3 rules
        config = replace(config, generator='symmetric')
    data = data_table(kind, j_max, config)
    dr_b = np.linspace(-config.dr_range, config.dr_range, 3)
    j_b = np.linspace(-j_max, j_max, 3)
    w = np.zeros((3, 3))
    history: list[str] = []
    e_old = np.inf
    iterations = 0
    dr_m = memberships(dr_b, data.dr)  # the dr_i functions never change
    j_m = memberships(j_b, data.jac)
    symmetric = config.generator == 'symmetric'
    while True:
        w = _sweep(dr_m, j_m, w, data.out, config.c_w)
        w = _odd(w) if symmetric else (w - w[::-1]) / 2  # odd in dr_i (and J_ij)
        iterations += 1
        err = infer(w, dr_m, j_m) - data.out  # Eq. 14-15 at every row
        e_inf = inference_error(err, data.jac, config.generator)  # Eq. 17
        if e_inf < config.e_max or iterations >= config.max_iterations:
            break
        if e_inf - e_old > 0 or abs(e_inf - e_old) < config.de_max:  # Eq. 18, Fig. 3
            split = _split(dr_m, j_m, j_b, data, err, config.max_functions)
            if split is None:
                break
            where, frac = split
            peak = j_b[where] + frac * (j_b[where + 1] - j_b[where])
            j_b, w = _insert(j_b, w, where, frac, mirrored=symmetric)
            j_m = memberships(j_b, data.jac)
            at = f'+-{abs(peak):.4f}' if symmetric else f'{peak:+.4f}'
            history.append(f'pass {iterations}: e_inf {e_inf:.6f}, new J_ij function at '
                           f'{at} ({len(j_b)} in all)')
            if progress:
                progress(history[-1])
        e_old = e_inf
    return RuleBase(kind, dr_b, j_b, w, float(j_max), e_inf, iterations,
                    time.perf_counter() - start, history)


def _sweep(dr_m: Memberships, j_m: Memberships, w: Array, out: Array, c_w: float) -> Array:
    """One pass over the table, updating w point by point by Eq. 16; returns the new w."""
    (kq, tq), (kr, tr) = dr_m, j_m
    n_j = w.shape[1]
    flat = w.ravel().copy()
    _update(flat, kq * n_j + kr, (1 - tq) * (1 - tr), (1 - tq) * tr, tq * (1 - tr), tq * tr,
            out, n_j, c_w)
    return flat.reshape(w.shape)


@kernel
def _update(flat: Array, i00: Array, m00: Array, m01: Array, m10: Array, m11: Array, out: Array,
            n_j: int, c_w: float) -> None:
    """Eq. 16 at every row p in order: w_k -= c_w (Σ μ_k w_k - out_p) μ_k, in place.

    Row p touches the four rules of its cell: flat[i], flat[i + 1], flat[i + n_j] and
    flat[i + n_j + 1] with i = i00[p] and truth values m00..m11 (P,). The updates are
    sequential (each sees the last), as the paper's online rule is; compiled, as there are
    about a million of them per rule base.
    """
    for p in range(out.shape[0]):
        a, b, c, d, i = m00[p], m01[p], m10[p], m11[p], i00[p]
        k = i + n_j
        g = c_w * (a * flat[i] + b * flat[i + 1] + c * flat[k] + d * flat[k + 1] - out[p])
        flat[i] -= g * a
        flat[i + 1] -= g * b
        flat[k] -= g * c
        flat[k + 1] -= g * d


def _split(dr_m: Memberships, j_m: Memberships, j_b: Array, data: DataTable, err: Array,
           max_functions: int) -> tuple[int, float] | None:
    """Choose the region of largest summed error and where to split it along J (Fig. 4).

    Returns (index of the region's lower J function, fraction of the region at which the
    new function goes), or None when no region can be split.
    """
    if len(j_b) + 2 > max_functions:
        return None
    kq, kr = dr_m[0], j_m[0]
    n_j = len(j_b) - 1
    cell = kq * n_j + kr
    region_err = np.bincount(cell, weights=np.abs(err), minlength=(int(kq.max()) + 1) * n_j)
    for flat in np.argsort(-region_err):
        r = int(flat) % n_j
        if region_err[flat] <= 0:
            break
        frac = _split_fraction(j_b[r], j_b[r + 1], data.jac[cell == flat])
        if frac is not None:
            return r, frac
    return None


def _split_fraction(lo: float, hi: float, x: Array) -> float | None:
    """Return where to split [lo, hi]: the half, else 1/4 or 3/4, and so on (Sec. II-D).

    The split must leave at least one data point on each side; None if none does.
    """
    a, b = lo, hi
    for _ in range(12):
        mid = (a + b) / 2
        left, right = np.any(x < mid), np.any(x > mid)
        if left and right:
            return (mid - lo) / (hi - lo)
        if not left and not right:
            return None
        a, b = (mid, b) if right else (a, mid)
    return None


def _insert(j_b: Array, w: Array, idx: int, frac: float,
            mirrored: bool) -> tuple[Array, Array]:
    """Insert a J function between functions idx and idx + 1, and its mirror (Eq. 19-22).

    The new rules' consequents are interpolated from the adjoining rules (Eq. 19, 22); the
    old rules after them shift by one (Eq. 20). Without ``mirrored``, only the one function.
    """
    value = j_b[idx] + frac * (j_b[idx + 1] - j_b[idx])
    for peak in (value, -value) if mirrored else (value,):
        if np.any(np.isclose(j_b, peak, rtol=0.0, atol=1e-12)):
            continue
        k = int(np.searchsorted(j_b, peak)) - 1
        f = (peak - j_b[k]) / (j_b[k + 1] - j_b[k])
        column = (1 - f) * w[:, k] + f * w[:, k + 1]
        j_b = np.insert(j_b, k + 1, peak)
        w = np.insert(w, k + 1, column, axis=1)
    return j_b, w


def _odd(w: Array) -> Array:
    """Project w onto tables odd in dr_i and in J_ij (peaks symmetric about 0)."""
    return (w - w[:, ::-1] - w[::-1] + w[::-1, ::-1]) / 4
