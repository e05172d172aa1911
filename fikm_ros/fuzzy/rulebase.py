"""A two-input rule base (Eq. 11-15) with the dr range extension of Sec. III; YAML load/save."""
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from fikm_ros.errors import ConfigError
from fikm_ros.fuzzy.membership import infer, memberships
from fikm_ros.kinematics.transforms import Array
from fikm_ros.paths import load_yaml, yaml_problem


@dataclass(frozen=True)
class RuleBase:
    """Rules "if dr_i is M_1q and J_ij is M_2r then out is w[q, r]" (Eq. 13).

    Attributes:
        kind: ``'direct'`` (out = dθ_ij = dr_i / J_ij, Eq. 4) or ``'indirect'``
            (out = dθ̂_ij = J_ij dr_i, Eq. 28).
        dr_breaks: Peaks of the dr_i membership functions (N_dr,) [m] (or [rad]).
        j_breaks: Peaks of the J_ij membership functions (N_J,).
        w: Consequents (N_dr, N_J); rule k = q * N_J + r holds w[q, r] (Eq. 13).
        j_max: The Eq. 8 bound the rule base was generated for.
        e_inf: Mean inference error over the data table (Eq. 17).
        iterations: Passes over the data table (Eq. 16 sweeps).
        seconds: Generation time [s].

    """

    kind: str
    dr_breaks: Array  # (N_dr,)
    j_breaks: Array  # (N_J,)
    w: Array  # (N_dr, N_J)
    j_max: float
    e_inf: float = 0.0
    iterations: int = 0
    seconds: float = 0.0
    history: list[str] = field(default_factory=list, compare=False)

    @property
    def n_rules(self) -> int:
        """N = N_dr x N_J (Eq. 12)."""
        return int(self.w.size)

    def evaluate(self, dr: Array, jac: Array) -> Array:
        """Infer the output at (dr, J) elementwise (Eq. 14-15), any equal shapes.

        Inputs beyond the fuzzified dr range are handled by Sec. III's scaling: with
        s = |dr| / dr_range > 1, out = s * f(dr / s, J), exact because the output is linear
        in dr. J is clamped into [-j_max, j_max], which Eq. 8 guarantees anyway.
        """
        dr = np.asarray(dr, dtype=float)
        jac = np.asarray(jac, dtype=float)
        dr_range = float(self.dr_breaks[-1])
        s = np.maximum(np.abs(dr) / dr_range, 1.0)
        out = infer(self.w, memberships(self.dr_breaks, (dr / s).ravel()),
                    memberships(self.j_breaks, jac.ravel()))
        return (out * s.ravel()).reshape(dr.shape)

    def scaled(self, factor: float) -> 'RuleBase':
        """Return the rule base fuzzified over ``factor`` times the dr range (Sec. III).

        The dr peaks and every w_k are multiplied by ``factor``; no accuracy is lost because
        the output is linear in dr_i.
        """
        return RuleBase(self.kind, self.dr_breaks * factor, self.j_breaks.copy(),
                        self.w * factor, self.j_max, self.e_inf, self.iterations, self.seconds)

    def to_dict(self) -> dict[str, Any]:
        """Return a YAML-ready mapping."""
        return {
            'kind': self.kind,
            'j_max': float(self.j_max),
            'e_inf': float(self.e_inf),
            'iterations': int(self.iterations),
            'seconds': round(float(self.seconds), 4),
            'dr_breaks': [round(float(v), 9) for v in self.dr_breaks],
            'j_breaks': [round(float(v), 9) for v in self.j_breaks],
            'w': [[round(float(v), 9) for v in row] for row in self.w],
        }

    @staticmethod
    def from_dict(data: dict[str, Any], source: str = 'rule base') -> 'RuleBase':
        """Build a rule base from :meth:`to_dict` output; raise ConfigError naming the problem."""
        try:
            rb = RuleBase(str(data['kind']), np.array(data['dr_breaks'], dtype=float),
                          np.array(data['j_breaks'], dtype=float),
                          np.array(data['w'], dtype=float), float(data['j_max']),
                          float(data.get('e_inf', 0.0)), int(data.get('iterations', 0)),
                          float(data.get('seconds', 0.0)))
        except (KeyError, TypeError, ValueError) as exc:
            raise ConfigError(f'{source}: not a rule base ({exc})') from None
        if rb.w.shape != (rb.dr_breaks.size, rb.j_breaks.size) or rb.kind not in (
                'direct', 'indirect') or not np.all(np.isfinite(rb.w)):
            raise ConfigError(f'{source}: rule base of kind {rb.kind!r} has w of shape '
                              f'{rb.w.shape} for {rb.dr_breaks.size} x {rb.j_breaks.size} '
                              'membership functions, or non-finite values')
        for name, b in (('dr_breaks', rb.dr_breaks), ('j_breaks', rb.j_breaks)):
            if b.size < 2 or np.any(np.diff(b) <= 0):
                raise ConfigError(f'{source}: {name} must be at least 2 increasing values')
        return rb


def save_rulebases(path: str | Path, rulebases: dict[str, RuleBase]) -> None:
    """Write named rule bases to a readable YAML file."""
    Path(path).write_text(yaml.safe_dump({k: v.to_dict() for k, v in rulebases.items()},
                                         sort_keys=False, width=120))


def load_rulebases(path: str | Path) -> dict[str, RuleBase]:
    """Read named rule bases written by :func:`save_rulebases`."""
    try:
        data = load_yaml(Path(path).read_text())
    except OSError as exc:
        raise ConfigError(f'{path}: cannot read rule base file ({exc})') from None
    except yaml.YAMLError as exc:
        raise ConfigError(f'{path}: rule base file not valid YAML ({yaml_problem(exc)})') \
            from None
    if not isinstance(data, dict):
        raise ConfigError(f'{path}: a rule base file is a mapping of name to rule base')
    return {str(k): RuleBase.from_dict(v, f'{path}: {k}') for k, v in data.items()}
