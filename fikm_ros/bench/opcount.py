"""Operation counts: the paper's Table IV and the same counts for our code.

Ours are a hand count of the code's operations (a formula, below; the code is not
instrumented), per joint of :func:`fikm_ros.kinematics.fk.chain_pass` with a
z axis: p += R p_o 9 mul 9 add, R R_o 27 mul 18 add, R Rz(q) 12 mul 6 add and one sin/cos pair;
the tip adds 36 mul and 27 add; each position row of J costs 2 mul and 3 add per joint; the
mapping :func:`fikm_ros.mapping.fikm_indirect` costs m n + m + n mul/div and 3 m n add (the
|J_ij| not counted). Our kinematics is generic: it does not use the alpha in {0, ±90°}
structure the paper counts with (Eq. 42), which is why its counts are larger.
"""
from typing import Any

#: Table IV of the paper: mult/div, add/sub, sin/cos, inverse functions, sqrt, UCP.
TABLE_IV = [
    ('P560', 'closed form', 53, 26, 10, 8, 2, 176),
    ('P560', 'FIKM', 93, 64, 6, 0, 0, 144),
    ('7DOF', 'pseudo-inverse', 498, 362, 12, 0, 0, 679),
    ('7DOF', 'FIKM', 246, 173, 12, 0, 0, 364),
    ('8DOF', 'pseudo-inverse', 561, 410, 14, 0, 0, 768),
    ('8DOF', 'FIKM', 289, 204, 14, 0, 0, 427),
]


def ucp(mul: int, add: int, trig: int, inverse: int = 0, sqrt: int = 0) -> float:
    """Units of computing power (Eq. 44)."""
    return mul + add / 3 + 5 * trig + 7 * inverse + 4 * sqrt


def ours(n: int, m: int) -> dict[str, Any]:
    """Return our FIKM step's counts (Jacobian and mapping) for n joints and m task rows."""
    pos_rows = min(m, 3)
    mul = n * (9 + 27 + 12 + 2 * pos_rows) + 36 + (m * n + m + n)
    add = n * (9 + 18 + 6 + 3 * pos_rows) + 27 + 3 * m * n
    trig = 2 * n
    return {'mul_div': mul, 'add_sub': add, 'sin_cos': trig, 'ucp': round(ucp(mul, add, trig))}


def table_rows() -> list[dict[str, Any]]:
    """Return the paper's rows and ours for the P560 (pose, 6 rows) and the 7-DOF (xyz)."""
    rows = [{'robot': r, 'method': f'paper: {m}', 'mul_div': a, 'add_sub': b, 'sin_cos': c,
             'inverse': d, 'sqrt': e, 'ucp': u} for r, m, a, b, c, d, e, u in TABLE_IV]
    rows.append({'robot': 'P560', 'method': 'ours: FIKM', 'inverse': 0, 'sqrt': 0,
                 **ours(6, 6)})
    rows.append({'robot': '7DOF', 'method': 'ours: FIKM', 'inverse': 0, 'sqrt': 0,
                 **ours(7, 3)})
    return rows
