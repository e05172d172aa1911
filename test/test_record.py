"""Recording to MCAP, reading back, exact replay, comparison and recovery (no DDS)."""
import json
import shutil

from conftest import BAGS
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
import pytest

from fikm_ros.cli.main import main
from fikm_ros.controller import ControllerConfig
from fikm_ros.gain import GainConfig
from fikm_ros.record.bag import BagError, read_bag, read_messages
from fikm_ros.record.definitions import full_text
from fikm_ros.record.replay import replay
from fikm_ros.record.sim_record import record_scenario
from fikm_ros.sim.simulate import prepare, simulate


@pytest.fixture(scope='module')
def sim_bag(tmp_path_factory):
    """The 4-DOF curved path simulated and recorded."""
    path = tmp_path_factory.mktemp('bags') / 'planar4.mcap'
    record_scenario(prepare('planar4_curve'), ControllerConfig(), path)
    return path


def test_bag_is_a_ros2_bag_readable_by_mcap(sim_bag):
    """The file has the ros2 profile, CDR channels with QoS, ros2msg schemas, and metadata."""
    with open(sim_bag, 'rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        assert reader.get_header().profile == 'ros2'
        summary = reader.get_summary()
        assert summary.statistics.message_count > 0
        for channel in summary.channels.values():
            assert channel.message_encoding == 'cdr'
            assert 'offered_qos_profiles' in channel.metadata
        names = {s.name for s in summary.schemas.values()}
        assert 'sensor_msgs/msg/JointState' in names
        assert all(s.encoding == 'ros2msg' for s in summary.schemas.values())
        assert all(c.compression == 'zstd' for c in summary.chunk_indexes)
        decoded = sum(1 for _ in reader.iter_decoded_messages())
        assert decoded == summary.statistics.message_count
        meta = {m.name: m.metadata for m in reader.iter_metadata()}
    run = meta['fikm_ros']
    assert run['robot'] == 'planar_4dof'
    assert json.loads(run['parameters'])['mode'] == 'indirect'
    assert {'package_version', 'git_revision', 'start_time'} <= set(run)


def test_definition_text_has_dependencies():
    """A schema holds the .msg text and each dependency after a MSG: line, as rosbag2 does."""
    text = full_text('geometry_msgs/msg/PoseStamped')
    for dep in ('std_msgs/Header', 'builtin_interfaces/Time', 'geometry_msgs/Pose',
                'geometry_msgs/Point', 'geometry_msgs/Quaternion'):
        assert f'\n{"=" * 80}\nMSG: {dep}\n' in text


def test_sim_recording_matches_the_simulator(sim_bag):
    """The recorded commands are the offline simulator's, so both drive the same step."""
    run = simulate(prepare('planar4_curve'), ControllerConfig())
    bag = read_bag(sim_bag)
    from fikm_ros.record.runs import series
    s = series(bag)
    assert s.commands.shape == run.command.shape
    assert (s.commands == run.command).all()


def test_replay_is_exact(sim_bag):
    """Replaying a recording reproduces every recorded output exactly."""
    r = replay(read_bag(sim_bag))
    assert r.matches and r.compared > 3 * r.cycles - 10 and r.cycles > 100


def test_replay_detects_a_different_algorithm(sim_bag, tmp_path):
    """Replay of a bag whose recorded parameters differ from what produced it fails."""
    bag = read_bag(sim_bag)
    params = json.loads(bag.run['parameters'])
    params['adaptive_gain'] = False
    bag.metadata['fikm_ros']['parameters'] = json.dumps(params)
    r = replay(bag)
    assert not r.matches and 'joint_commands differs' in r.first_mismatch


def test_compare_self_and_regression(sim_bag, tmp_path, capsys):
    """compare of a run with itself exits 0; a run without the adaptive gain exits 1."""
    worse = tmp_path / 'no_gain.mcap'
    record_scenario(prepare('planar4_curve'),
                    ControllerConfig(gain=GainConfig(adaptive_gain=False)), worse)
    assert main(['compare', str(sim_bag), str(sim_bag)]) == 0
    assert 'within tolerance' in capsys.readouterr().out
    plot = tmp_path / 'cmp.png'
    assert main(['compare', str(sim_bag), str(worse), '--plot', str(plot)]) == 1
    out = capsys.readouterr().out
    assert 'WORSE' in out and 'ē [cm]' in out
    assert plot.stat().st_size > 10_000


def test_report_writes_a_plot(sim_bag, tmp_path):
    """fikm report writes a PNG of one run."""
    out = tmp_path / 'report.png'
    assert main(['report', str(sim_bag), '-o', str(out)]) == 0
    assert out.read_bytes()[:4] == b'\x89PNG'


def test_truncated_and_foreign_files(sim_bag, tmp_path, capsys):
    """A truncated file is read by info (saying so), refused by replay; a foreign one refused."""
    data = sim_bag.read_bytes()
    cut = tmp_path / 'cut.mcap'
    cut.write_bytes(data[:len(data) * 2 // 3])
    foreign = tmp_path / 'notes.mcap'
    foreign.write_text('not a bag')
    assert main(['bag', 'info', str(cut)]) == 0
    assert 'incomplete: the file is cut after' in capsys.readouterr().out
    for args in (['replay', str(cut)],
                 ['compare', str(cut), str(sim_bag)], ['bag', 'info', str(foreign)],
                 ['replay', str(foreign)], ['bag', 'recover', str(foreign), 'x.mcap'],
                 ['bag', 'info', str(tmp_path / 'missing.mcap')]):
        assert main(args) == 2, args
        err = capsys.readouterr().err
        assert err.count('\n') == 1 and 'Traceback' not in err
        assert 'truncated' in err or 'not an MCAP file' in err or 'cannot open' in err
    fixed = tmp_path / 'fixed.mcap'
    assert main(['bag', 'recover', str(cut), str(fixed)]) == 0
    kept = int(capsys.readouterr().out.split()[1])
    assert 0 < kept == len(read_bag(fixed).messages)
    with pytest.raises(BagError, match='truncated'):
        read_bag(cut)


def test_sim_record_on_a_lagging_arm_with_feedforward_replays_exactly(tmp_path, capsys):
    """A run on a lagging, late arm, with feed-forward from the pose stream, replays exactly."""
    path = tmp_path / 'lag.mcap'
    assert main(['sim', '--scenario', 'arm7_line_2s', '--arm-tau', '0.15', '--arm-latency',
                 '0.05', '--loop', 'commanded', '--acceleration', '10', '--feedforward',
                 '--anticipate', '0.25', '--record', str(path)]) == 0
    assert 'recorded' in capsys.readouterr().err
    bag = read_bag(path)
    assert 'lag tau 0.15 s' in bag.run['source']
    r = replay(bag)
    assert r.matches and r.cycles > 100, r.first_mismatch


@pytest.mark.parametrize('name', sorted(p.name for p in BAGS.glob('*.mcap')))
def test_golden_bag_replays_exactly(name, tmp_path):
    """Each golden bag replays to exactly its recorded commands, and is under 2 MB."""
    path = BAGS / name
    assert path.stat().st_size < 2_000_000
    copy = tmp_path / name
    shutil.copy(path, copy)
    r = replay(read_bag(copy), tmp_path / 'out.mcap')
    assert r.matches, r.first_mismatch
    assert replay(read_bag(tmp_path / 'out.mcap')).matches


def test_golden_line_against_a_regression(tmp_path, capsys):
    """The golden 7-DOF line simulated without the adaptive gain is reported worse (exit 1)."""
    worse = tmp_path / 'no_gain.mcap'
    assert main(['sim', '--scenario', 'arm7_line_5s', '--no-adaptive-gain', '--record',
                 str(worse)]) == 0
    capsys.readouterr()
    assert main(['compare', str(BAGS / 'arm7_line_5s.mcap'), str(worse)]) == 1
    assert 'WORSE: e_max' in capsys.readouterr().out


def test_read_messages_filters_by_topic_and_time():
    """read_messages yields only the asked topics within [start, end), decoded, in order."""
    bag = BAGS / 'planar2_step.mcap'
    every = list(read_messages(bag))
    states = list(read_messages(bag, topics=['/joint_states']))
    assert states and all(m.topic == '/joint_states' for m in states)
    assert len(states) == sum(m.topic == '/joint_states' for m in every)
    start, end = states[5].log_time, states[10].log_time
    window = list(read_messages(bag, ['/joint_states'], start, end))
    assert [m.log_time for m in window] == [m.log_time for m in states[5:10]]
    assert list(window[0].message.position) == list(states[5].message.position)


def test_a_bag_cut_anywhere_is_read_and_recovered(tmp_path, capsys):
    """Any prefix of a bag: info and recover never raise, and recover keeps a growing prefix."""
    data = (BAGS / 'planar2_step.mcap').read_bytes()
    full = read_bag(BAGS / 'planar2_step.mcap').messages
    cut, out = tmp_path / 'cut.mcap', tmp_path / 'out.mcap'
    kept_before = 0
    for n in [*range(0, len(data), 61), len(data) - 1, len(data)]:
        cut.write_bytes(data[:n])
        code = main(['bag', 'info', str(cut)])
        assert code in (0, 2), n  # 2: not an MCAP file yet (a cut inside the magic)
        if code == 2:
            assert 'not an MCAP file' in capsys.readouterr().err
            continue
        printed = capsys.readouterr().out
        assert ('incomplete' in printed) == (n < len(data)), n
        assert main(['bag', 'recover', str(cut), str(out)]) == 0
        capsys.readouterr()
        kept = read_bag(out).messages
        assert [m.data for m in kept] == [m.data for m in full[:len(kept)]], n  # a prefix
        assert len(kept) >= kept_before, n
        kept_before = len(kept)
    assert kept_before == len(full)


@pytest.mark.parametrize('options, why', [({'rate': 0.0}, '--rate 0.0 must be > 0'),
                                          ({'priority': 100}, '--priority 100: use 1 to 99')])
def test_play_rejects_a_bad_option_before_it_starts(options, why):
    """fikm play names the bad option, before it creates a node."""
    from fikm_ros.nodes.play import play
    with pytest.raises(BagError, match=why):
        play(read_bag(BAGS / 'arm7_line_5s.mcap'), **options)


def test_a_recording_is_on_disk_up_to_its_last_flush(tmp_path):
    """What a process killed outright leaves: every message up to flush_period_s ago.

    The recorder keeps messages and hands them to the MCAP writer at each flush; a copy of
    the file taken before close (no summary, no footer) reads up to the last flush.
    """
    from fikm_ros.record.recorder import Recorder
    path = tmp_path / 'open.mcap'
    rec = Recorder(path, {'robot': 'none'}, flush_period_s=0.5)
    step = 10_000_000  # 10 ms of log time between messages
    for k in range(201):  # 2 s
        rec.write_cdr('/x', 'std_msgs/msg/Bool', b'\x00\x01\x00\x00' + bytes([k % 2]),
                      k * step)
    cut = tmp_path / 'cut.mcap'
    shutil.copy(path, cut)
    kept = read_bag(cut, strict=False).messages
    assert kept and kept[-1].log_time >= 2_000_000_000 - 500_000_000
    assert [m.sequence for m in kept] == list(range(1, len(kept) + 1))
    rec.close()
    whole = read_bag(path).messages
    assert [m.log_time for m in whole] == [k * step for k in range(201)]
    assert [m.data[4] for m in whole] == [k % 2 for k in range(201)]
