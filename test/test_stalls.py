"""The machine-stall probe (fikm_ros.bench.stalls): its gaps cover the time, its output."""
from fikm_ros.bench import stalls


def test_wake_gaps_cover_the_time_in_steps_of_about_the_sleep():
    gaps = stalls.wake_gaps(0.3)
    assert 0.3 <= sum(gaps) < 0.4, sum(gaps)
    assert min(gaps) >= 0.001 and 30 <= len(gaps) <= 300, (min(gaps), len(gaps))


def test_main_prints_the_distribution_stalls_and_steal(capsys):
    assert stalls.main(['--seconds', '0.2']) == 0
    out = capsys.readouterr().out
    assert 'wake-ups in 0.2 s, priority 0: p50' in out and 'stalls over 5 ms' in out, out
    assert stalls.steal_s() >= 0.0
