"""Rule bases for a robot: one per Jacobian row, by that row's Eq. 8 bound."""
from functools import lru_cache

from fikm_ros.errors import ConfigError
from fikm_ros.fuzzy.generate import GenerationConfig, generate
from fikm_ros.fuzzy.rulebase import RuleBase, load_rulebases
from fikm_ros.kinematics.chain import Chain
from fikm_ros.kinematics.fk import task_rows


def row_bounds(chain: Chain, task: str) -> list[float]:
    """Return J_ij,max for each task row (Eq. 8).

    Position rows: Σ|l_p| + Σ|d_q|max over the chain. Orientation rows of revolute joints:
    |z_j| = 1. (A prismatic column's position entries are bounded by 1 <= the same sum for
    any arm longer than 1 m; the row bound keeps the larger.)
    """
    reach = max(chain.reach_bound, 1.0)
    return [reach if row < 3 else 1.0 for row in task_rows(task)]


@lru_cache(maxsize=16)
def _cached(kind: str, j_max: float, config: GenerationConfig) -> RuleBase:
    """Generate once per (kind, bound, constants) in a process."""
    return generate(kind, j_max, config)


def robot_rulebases(chain: Chain, task: str, kind: str = 'direct',
                    config: GenerationConfig = GenerationConfig()) -> tuple[RuleBase, ...]:
    """Return the rule base of each task row (rows with equal bounds share one)."""
    return tuple(_cached(kind, round(b, 9), config) for b in row_bounds(chain, task))


def rulebases_of_kind(chain: Chain, task: str, kind: str,
                      rules_path: str = '') -> tuple[RuleBase, ...]:
    """Return the rule bases of kind for each task row: generated, or from a file.

    ``rules_path`` names a ``fikm rules -o`` file; empty: generate them.

    Raises:
        ConfigError: the file cannot be read, or has no rule base of kind for a row's bound.

    """
    if not rules_path:
        return robot_rulebases(chain, task, kind)
    named = load_rulebases(rules_path)
    out = []
    for bound in row_bounds(chain, task):
        rb = named.get(f'j_max_{bound:g}')
        if rb is None:
            raise ConfigError(f'{rules_path}: no rule base j_max_{bound:g} for this robot '
                              f'(has {sorted(named)}); write one with fikm rules -o')
        if rb.kind != kind:
            raise ConfigError(f'{rules_path}: j_max_{bound:g} is {rb.kind}; {kind} is needed')
        out.append(rb)
    return tuple(out)
