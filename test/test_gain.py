import numpy as np
import pytest

from fikm_ros.gain import HISTORY, TABLE_I, AdaptiveGain, GainConfig, k_fuzzy, oscillating


def test_table_i_consequents():
    """K is Table I's value where one membership is full."""
    errors = np.ones(HISTORY)
    assert k_fuzzy(errors, 0.0, False) == pytest.approx(1.00)  # S
    assert k_fuzzy(errors, 0.5, False) == pytest.approx(1.80)  # S and M evenly
    assert k_fuzzy(errors, 1.0, False) == pytest.approx(2.60)  # M: at the average
    assert k_fuzzy(errors, 2.5, False) == pytest.approx(0.80)  # B: well above the average
    assert k_fuzzy(errors, 2.5, True) == pytest.approx(0.03)
    assert k_fuzzy(errors, 1.5, False) < 2.6  # B starts as soon as the error exceeds the mean
    errors[:5] = np.nan  # the mean is over the errors there are
    assert k_fuzzy(errors, 1.0, False) == pytest.approx(2.60)
    assert TABLE_I.shape == (2, 3)


def test_oscillation_on_at_four_sign_changes():
    """Fig. 6: ON at 4 or more sign changes of a dθ_j in the last ten cycles."""
    g = AdaptiveGain()
    for s in (1, -1, 1, -1):
        g.record(np.array([s, 1.0]))
    assert not oscillating(g.changes)  # 3 changes
    g.record(np.array([1.0, 1.0]))
    assert oscillating(g.changes)  # 4 changes
    for _ in range(HISTORY - 1):  # the changes age out of the ten-cycle window
        g.record(np.array([1.0, 1.0]))
    assert not oscillating(g.changes)


def test_low_pass_filters_eq26_27():
    """Eq. 26-27: K and dr are filtered with weights 1/3 and 2/3."""
    g = AdaptiveGain(GainConfig(adaptive_gain=False))
    out1 = g.apply(np.array([0.3]))
    assert out1.dr[0] == pytest.approx(0.1)
    out2 = g.apply(np.array([0.3]))
    assert out2.dr[0] == pytest.approx(0.3 / 3 + 2 * 0.1 / 3)


def test_everything_off_is_identity():
    """With all modifications off, the mapping sees the raw error."""
    g = AdaptiveGain(GainConfig(False, False, False))
    np.testing.assert_allclose(g.apply(np.array([0.2, -0.1])).dr, [0.2, -0.1])
