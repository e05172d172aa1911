"""Inverse kinematic mappings dr -> dθ: FIKM (Sec. II-E, IV-A) and the usual baselines.

:data:`REGISTRY` is the one table of methods: everything that offers a choice of method
(the controller, fikm_node's ``mode``, the command line, the benchmark, rule generation)
reads it. A new method is one :class:`MethodSpec` there plus its mapping.
"""
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from fikm_ros.compiled import inlined
from fikm_ros.errors import ConfigError
from fikm_ros.fuzzy.robot_rules import rulebases_of_kind
from fikm_ros.fuzzy.rulebase import RuleBase
from fikm_ros.kinematics.chain import Chain
from fikm_ros.kinematics.transforms import Array


class Mapping(Protocol):
    """Maps a task-space step dr (m,) to a joint step dθ (n,) through J (m, n)."""

    def __call__(self, dr: Array, jac: Array) -> Array:
        """Return dθ (n,) for dr (m,) [m | rad] at the Jacobian jac (m, n)."""
        ...


def _row_col_sums(jac: Array) -> tuple[Array, Array]:
    """Return r_i = Σ_j |J_ij| (Eq. 23) and c_j = Σ_i |J_ij| (Eq. 24)."""
    a = np.abs(jac)
    return a.sum(axis=1), a.sum(axis=0)


#: Column and row sums below this are taken as the zero of Eq. 29-30 (rounding noise).
ZERO = 1e-9


def _combine(d_theta_hat: Array, jac: Array) -> Array:
    """Eq. 29-30: dθ_j = (1/c_j) Σ_i dθ̂_ij / r_i over rows with r_i != 0; 0 where c_j = 0."""
    r, c = _row_col_sums(jac)
    inv_r = np.divide(1.0, r, out=np.zeros_like(r), where=r > ZERO)
    inv_c = np.divide(1.0, c, out=np.zeros_like(c), where=c > ZERO)
    return inv_c * (inv_r @ d_theta_hat)


@inlined
def fikm_indirect(dr: Array, jac: Array) -> Array:
    """FIKM by the indirect method in closed form: dθ̂_ij = J_ij dr_i (Eq. 28), Eq. 29-30.

    dθ_j = (1/c_j) Σ_i J_ij dr_i / r_i with r_i = Σ_j |J_ij| (Eq. 23), c_j = Σ_i |J_ij|
    (Eq. 24); rows with r_i = 0 and joints with c_j = 0 give 0 (Eq. 29-30). dr (m,), jac
    (m, n); returns dθ (n,). Compiled: this is the hot path.
    """
    m, n = jac.shape
    w = np.zeros(m)
    for i in range(m):
        r = 0.0
        for j in range(n):
            r += abs(jac[i, j])
        if r > ZERO:
            w[i] = dr[i] / r
    out = np.zeros(n)
    for j in range(n):
        total = c = 0.0
        for i in range(m):
            total += jac[i, j] * w[i]
            c += abs(jac[i, j])
        if c > ZERO:
            out[j] = total / c
    return out


@dataclass(frozen=True)
class FikmRules:
    """FIKM evaluated through rule bases, one per Jacobian row (its Eq. 8 bound differs).

    With ``kind == 'direct'`` each dθ_ij is inferred from dr_i / J_ij's rule base (Eq. 14-15)
    and scaled by Eq. 25; with ``'indirect'`` dθ̂_ij is inferred from J_ij dr_i's rule base
    (Eq. 28) and combined by Eq. 29-30.
    """

    rulebases: tuple[RuleBase, ...]  # one per task row

    def __call__(self, dr: Array, jac: Array) -> Array:
        """Return dθ (n,)."""
        out = np.empty_like(jac)
        for i, rb in enumerate(self.rulebases):
            out[i] = rb.evaluate(np.full(jac.shape[1], dr[i]), jac[i])
        if self.rulebases[0].kind == 'indirect':
            return _combine(out, jac)
        # Eq. 25: dθ_j = (1/c_j) Σ_i (|J_ij| / r_i) |J_ij| dθ_ij.
        return _combine(np.abs(jac) ** 2 * out, jac)


def pseudo_inverse(dr: Array, jac: Array) -> Array:
    """Resolved rate by the Moore-Penrose pseudo-inverse: dθ = J⁺ dr."""
    return np.linalg.pinv(jac, rcond=1e-6) @ dr


@dataclass(frozen=True)
class DampedLeastSquares:
    """Damped least squares: dθ = Jᵀ (J Jᵀ + λ² I)⁻¹ dr, λ = ``damping``."""

    damping: float = 0.05

    def __call__(self, dr: Array, jac: Array) -> Array:
        """Return dθ (n,)."""
        m = jac.shape[0]
        return jac.T @ np.linalg.solve(jac @ jac.T + self.damping ** 2 * np.eye(m), dr)


def jacobian_transpose(dr: Array, jac: Array) -> Array:
    """Jacobian transpose with the step that best fits dr: dθ = α Jᵀ dr, α = <e, JJᵀe>/|JJᵀe|²."""
    g = jac.T @ dr
    jg = jac @ g
    den = float(jg @ jg)
    return g * (float(dr @ jg) / den) if den > 0 else g * 0.0


@dataclass(frozen=True)
class MethodSpec:
    """One method of the registry.

    Attributes:
        name: Its name (``ControllerConfig.method``, ``fikm sim --method``).
        mode: fikm_node's ``mode`` parameter for it.
        build: Returns the mapping, given the rule bases (None unless ``rules``) and the
            damping λ.
        rules: The rule-base kind it evaluates (``direct`` or ``indirect``), or None.
        adaptive_gain: Whether Sec. II-F's gain and filters apply (the FIKM methods).
        closed_form: Whether the step after the error is one compiled call (Eq. 28-30).
        benchmarked: Whether ``fikm bench`` times it.

    """

    name: str
    mode: str
    build: Callable[[tuple[RuleBase, ...] | None, float], Mapping]
    rules: str | None = None
    adaptive_gain: bool = False
    closed_form: bool = False
    benchmarked: bool = True


def _rules(rulebases: tuple[RuleBase, ...] | None, _damping: float) -> Mapping:
    """Return FIKM through the rule bases."""
    if rulebases is None:
        raise ConfigError('a rule-based method needs rule bases')
    return FikmRules(rulebases)


REGISTRY: dict[str, MethodSpec] = {spec.name: spec for spec in (
    MethodSpec('fikm', 'indirect', lambda _r, _d: fikm_indirect, adaptive_gain=True,
               closed_form=True),
    MethodSpec('fikm-direct', 'direct', _rules, rules='direct', adaptive_gain=True),
    MethodSpec('fikm-rules', 'indirect-rules', _rules, rules='indirect', adaptive_gain=True,
               benchmarked=False),
    MethodSpec('pinv', 'pinv', lambda _r, _d: pseudo_inverse),
    MethodSpec('dls', 'dls', lambda _r, d: DampedLeastSquares(d)),
    MethodSpec('transpose', 'transpose', lambda _r, _d: jacobian_transpose),
)}
METHODS = tuple(REGISTRY)  #: the method names
MODES = {spec.mode: spec.name for spec in REGISTRY.values()}  #: fikm_node's mode -> method


def method_spec(name: str) -> MethodSpec:
    """Return the registry's entry of method name; ConfigError names the valid ones."""
    spec = REGISTRY.get(name)
    if spec is None:
        raise ConfigError(f'unknown method {name!r}: use one of {list(METHODS)}')
    return spec


def make_mapping(method: str, rulebases: tuple[RuleBase, ...] | None = None,
                 damping: float = 0.05) -> Mapping:
    """Return the mapping of ``method`` (one of METHODS); rule-based ones need ``rulebases``."""
    spec = method_spec(method)
    if spec.rules and rulebases is None:
        raise ConfigError(f'method {method!r} needs rule bases')
    return spec.build(rulebases, damping)


def rulebases_for(chain: Chain, task: str, method: str,
                  rules_path: str = '') -> tuple[RuleBase, ...] | None:
    """Return the rule bases method needs (None for one that needs none).

    Generated from the robot, or read from ``rules_path`` (a ``fikm rules -o`` file).
    """
    kind = method_spec(method).rules
    return None if kind is None else rulebases_of_kind(chain, task, kind, rules_path)
