import numpy as np
import pytest

from fikm_ros.errors import ConfigError
from fikm_ros.gain import (
    HISTORY,
    READINGS,
    TABLE_I,
    AdaptiveGain,
    GainConfig,
    k_fuzzy,
    oscillating,
)

RELATIVE = GainConfig(reading='relative').code, GainConfig(reading='relative').peak_array()
AVERAGE = GainConfig(reading='average').code, GainConfig(reading='average').peak_array()


def test_table_i_consequents():
    """K is Table I's value where one membership is full (the relative reading)."""
    errors = np.ones(HISTORY)
    assert k_fuzzy(errors, 0.0, False, *RELATIVE) == pytest.approx(1.00)  # S
    assert k_fuzzy(errors, 0.5, False, *RELATIVE) == pytest.approx(1.80)  # S and M evenly
    assert k_fuzzy(errors, 1.0, False, *RELATIVE) == pytest.approx(2.60)  # M: at the average
    assert k_fuzzy(errors, 2.5, False, *RELATIVE) == pytest.approx(0.80)  # B: well above it
    assert k_fuzzy(errors, 2.5, True, *RELATIVE) == pytest.approx(0.03)
    assert k_fuzzy(errors, 1.5, False, *RELATIVE) < 2.6  # B is partly on above the mean
    errors[:5] = np.nan  # the mean is over the errors there are
    assert k_fuzzy(errors, 1.0, False, *RELATIVE) == pytest.approx(2.60)
    assert TABLE_I.shape == (2, 3)


def test_average_reading_takes_the_ten_cycle_mean_in_metres():
    """Paper mode (Fig. 5's caption): K follows d_avg on fixed peaks, not the present error."""
    errors = np.full(HISTORY, 0.025)  # M's peak
    for present in (0.0, 0.025, 0.3):
        assert k_fuzzy(errors, present, False, *AVERAGE) == pytest.approx(2.60)
    assert k_fuzzy(np.zeros(HISTORY), 0.3, False, *AVERAGE) == pytest.approx(1.00)  # S
    assert k_fuzzy(np.full(HISTORY, 3.0), 0.0, False, *AVERAGE) == pytest.approx(0.80)  # B
    # Scaled errors change K: the reading is not scale-free (Table III's trend needs that).
    small = k_fuzzy(np.full(HISTORY, 0.005), 0.005, False, *AVERAGE)
    large = k_fuzzy(np.full(HISTORY, 0.015), 0.015, False, *AVERAGE)
    assert small < large < 2.6
    assert k_fuzzy(np.full(HISTORY, 0.005), 0.005, False, *RELATIVE) == pytest.approx(
        k_fuzzy(np.full(HISTORY, 0.015), 0.015, False, *RELATIVE))


def test_relative_present_counts_the_present_error_in_the_mean():
    """relative-present: the mean is over the nine last errors and the present one."""
    cfg = GainConfig(reading='relative-present')
    errors = np.ones(HISTORY)
    # mean (9 * 1 + 2) / 10 = 1.1, x = 2 / 1.1 = 1.82 (relative: x = 2, B full)
    k = k_fuzzy(errors, 2.0, False, cfg.code, cfg.peak_array())
    assert 0.8 < k < 2.6
    assert k_fuzzy(errors, 2.0, False, *RELATIVE) == pytest.approx(0.80)


def test_unknown_reading_is_refused_with_the_choices():
    with pytest.raises(ConfigError, match='one of ' + ', '.join(READINGS)):
        GainConfig(reading='absolute')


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
