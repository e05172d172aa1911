"""settle.py: the measured offset at rest shifts the goal, and only then."""
import numpy as np

from fikm_ros.settle import MAX_SHIFT_M, Settle

GOAL = np.array([0.5, 0.0, 0.3])


def tip_of(q):
    return np.asarray(q, dtype=float)[:3]  # a toy arm whose tip is its first three joints


def test_a_moving_arm_is_not_integrated_and_a_sagging_one_is_until_it_settles():
    s = Settle(2.0, 0.02)
    q = np.array([0.4, 0.0, 0.3, 0.0])
    for _ in range(10):  # the arm approaches: never at rest, nothing integrated
        q = q + np.array([0.005, 0, 0, 0])
        s.update(q, tip_of, GOAL, True, 1e-4)
    assert not s.engaged and np.all(s.shift == 0)
    sag = np.array([0.0, 0.0, -0.01])
    q = np.concatenate([GOAL + sag, [0.0]])
    for _ in range(200):  # at rest, 1 cm low: engaged; the arm follows its shift, less the sag
        s.update(q, tip_of, GOAL, True, 1e-4)
        q = np.concatenate([GOAL + s.shift + sag, [0.0]])
    assert s.engaged
    assert np.linalg.norm(tip_of(q) - GOAL) < 1e-4 and np.allclose(s.shift, -sag, atol=1e-4)


def test_a_new_goal_disengages_and_the_shift_is_bounded():
    s = Settle(2.0, 0.02)
    q = np.concatenate([GOAL + [0.0, 0.0, -0.04], [0.0]])
    for _ in range(3):
        s.update(q, tip_of, GOAL, True, 1e-4)
    assert s.engaged
    s.update(q + 0.01, tip_of, GOAL + 0.001, True, 1e-4)  # the goal moved, the arm too
    assert not s.engaged
    for _ in range(2000):  # an arm that never follows: the shift stops at its bound
        s.update(q, tip_of, GOAL + 0.001, True, 1e-4)
    assert np.linalg.norm(s.shift) <= MAX_SHIFT_M + 1e-12
    s.forget()
    assert not s.engaged and np.all(s.shift == 0)


def test_off_or_within_the_dead_band_nothing_moves():
    off, near = Settle(0.0, 0.02), Settle(2.0, 0.02)
    q = np.concatenate([GOAL + [0.0, 0.0, -5e-5], [0.0]])
    for _ in range(50):
        off.update(q, tip_of, GOAL, True, 1e-4)
        near.update(q, tip_of, GOAL, True, 1e-4)
    assert np.all(off.shift == 0) and np.all(near.shift == 0)
