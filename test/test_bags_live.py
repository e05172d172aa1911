"""Recording in the live node: valid files on SIGINT, recoverable on SIGKILL, played bags."""
import json
import signal
import time

from conftest import BAGS
from geometry_msgs.msg import PoseStamped
from live_helpers import DOMAIN_ID, judged_cycles, pose_msg, stream, too_little
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
import numpy as np
import pytest

from fikm_ros.bench.stalls import StallProbe
from fikm_ros.cli.main import main
from fikm_ros.live.monitor import PRIORITY
from fikm_ros.live.session import LiveRun
from fikm_ros.record.bag import read_bag
from fikm_ros.record.compare import compare
from fikm_ros.record.replay import replay
from fikm_ros.record.runs import series
from fikm_ros.sim.simulate import prepare

GOLDEN = BAGS / 'arm7_line_5s.mcap'


@pytest.fixture(scope='module')
def live_run(tmp_path_factory):
    """The golden line's inputs played live into fikm_node recording to a folder.

    Returns the recording and the StallProbe that watched the machine meanwhile.
    """
    folder = tmp_path_factory.mktemp('rec')
    with LiveRun(prepare('arm7_line_5s'), DOMAIN_ID, {'record_path': str(folder) + '/'}) as run:
        run.wait_ready()
        with StallProbe() as probe:
            # The player under SCHED_FIFO as the monitor streams (an operator's device
            # driver): normally scheduled beside two busy loops, it sent the line's first
            # targets 1.5 cycles late, and e_max grew by that (2.17 cm against 1.63 + 0.3).
            player = run.procs.start('fikm_play', ['fikm', 'play', str(GOLDEN), '--priority',
                                                   str(PRIORITY)])
            run.monitor.spin_until(lambda: player.poll() is not None, 30.0)
            assert player.returncode == 0, run.procs.log('fikm_play')
            run.monitor.spin_for(0.5)
    assert run.codes['fikm_node'] == 0  # stopped by SIGINT, cleanly
    files = list(folder.glob('fikm_*.mcap'))
    assert len(files) == 1
    return files[0], probe


@pytest.fixture(scope='module')
def live_recording(live_run):
    """The live node's recording of the golden line's inputs."""
    return live_run[0]


def test_live_recording_decodes_with_its_own_schemas(live_recording):
    """Every message of the node's recording decodes with the schema stored in the file."""
    with open(live_recording, 'rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        count = sum(1 for _ in reader.iter_decoded_messages())
        assert count == reader.get_summary().statistics.message_count > 500
        topics = {c.topic for c in reader.get_summary().channels.values()}
        meta = {m.name: m.metadata for m in reader.iter_metadata()}
    assert {'/target_pose', '/joint_states', '/joint_commands', '/fikm_node/ee_pose',
            '/fikm_node/status'} <= topics
    assert json.loads(meta['fikm_ros']['parameters'])['robot'] == 'arm_7dof'


def test_live_recording_replays_exactly(live_recording):
    """fikm replay of the live node's recording gives its commands exactly."""
    r = replay(read_bag(live_recording))
    assert r.matches and r.cycles > 200, r.first_mismatch


def summary_line(figures):
    """One run's compared figures on one line."""
    return ', '.join(f'{k} {v:.3g}' if isinstance(v, float) else f'{k} {v}'
                     for k, v in figures.items())


def test_played_golden_inputs_track_like_the_recording(live_run):
    """The golden bag's targets played into a live node track within tolerance of it.

    0.3 cm: live, a target can reach the node a cycle early or late (3.7 mm of this line).
    The cycles the machine's own stalls touched are left out (fikm_ros.sim.tracking.excusing):
    a CPU stopped, and the target ran on meanwhile.
    """
    path, probe = live_run
    live = series(read_bag(path))
    windows = judged_cycles(live.tracking, probe)
    golden, judged = series(read_bag(GOLDEN)), series(read_bag(path), excused=windows)
    c = compare(golden, judged, 0.3)
    worse = c.worse
    # Settling is judged on the cycles the stalls left after the golden run's own time to 1
    # mm (and compare's 0.2 s): a stall near the path's end, with its recovery, can leave
    # none in the short hold, and then the last cycle kept is one still on its way.
    settled_by = judged.motion[1] + (golden.metrics.converge_1mm or 0.0) + 0.2
    left = int(np.sum(judged.tracking.t > settled_by))
    if left < 5:
        worse = [w for w in worse if not w.startswith('to 1 mm')]
        if not worse:
            too_little(f'{left} cycles left {settled_by - judged.motion[1]:.2f} s after the '
                       f'motion to judge its settling ({len(windows)} stalls)')
    assert not worse, (f'{worse}: live {summary_line(c.candidate)}; golden '
                       f'{summary_line(c.base)}; {len(windows)} stalls')


def test_sigkill_leaves_a_recoverable_file(tmp_path, capsys):
    """Killed outright after 6 s, the recording loses at most the last second."""
    path = tmp_path / 'killed.mcap'
    with LiveRun(prepare('arm7_line_5s'), DOMAIN_ID, {'record_path': str(path)}) as run:
        run.wait_ready()
        m = run.monitor
        pub = m.publisher(PoseStamped, 'target_pose')
        start = np.array([0.2, -0.6, 0.6])
        t0 = time.monotonic()
        stream(m, pub, lambda: pose_msg(m, start + 0.01 * np.sin(time.monotonic() - t0)), 6.0)
        killed_ns = int(m.get_clock().now().nanoseconds)
        run.procs.stop('fikm_node', signal.SIGKILL)
    assert main(['bag', 'info', str(path)]) == 0  # what is there, and that it is cut
    assert 'incomplete: the file is cut after' in capsys.readouterr().out
    assert main(['replay', str(path)]) == 2
    assert 'truncated' in capsys.readouterr().err
    fixed = tmp_path / 'fixed.mcap'
    assert main(['bag', 'recover', str(path), str(fixed)]) == 0
    bag = read_bag(fixed)
    last = max(msg.log_time for msg in bag.messages)
    first = min(msg.log_time for msg in bag.messages)
    assert killed_ns - last <= 1.0e9, (killed_ns - last) * 1e-9
    assert last - first > 4.5e9


def test_unwritable_recording_keeps_control(tmp_path):
    """A record_path that cannot be written is reported in ~/status; the arm stays controlled."""
    bad = tmp_path / 'no' / 'such' / 'dir' / 'run.mcap'
    with LiveRun(prepare('arm7_line_5s'), DOMAIN_ID, {'record_path': str(bad)}) as run:
        run.wait_ready()
        m = run.monitor
        pub = m.publisher(PoseStamped, 'target_pose')
        stream(m, pub, lambda: pose_msg(m, (0.25, -0.55, 0.55)), 1.5)
        assert m.status[-1][2]['recording'].startswith('failed: cannot record to')
        assert m.commands and m.last_state() in ('TRACKING', 'CONVERGED')
    assert 'recording failed' in run.procs.log('fikm_node')


@pytest.mark.beside  # files and their replay: no time judged
def test_split_recording_is_one_run(tmp_path, capsys):
    """record_split_s: splits that sort in order, each readable, the folder replayed exactly."""
    folder = tmp_path / 'splits'
    folder.mkdir()
    params = {'record_path': str(folder) + '/', 'record_split_s': 1.0}
    with LiveRun(prepare('arm7_line_5s'), DOMAIN_ID, params) as run:
        run.wait_ready()
        assert run.play() == 0
    assert all(code in (0, -2) for code in run.codes.values()), run.codes
    files = sorted(folder.glob('*.mcap'))
    assert len(files) >= 4, files
    assert [f.name[-10:] for f in files] == [f'_{k:04d}.mcap' for k in range(len(files))]
    for f in files:
        assert read_bag(f).complete  # each split finished on its own
    assert main(['bag', 'info', str(folder)]) == 0
    assert 'incomplete' not in capsys.readouterr().out
    assert main(['replay', str(folder)]) == 0
    assert 'identical' in capsys.readouterr().out
