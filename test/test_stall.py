"""The stall detector (stall.py): hold when the error stops falling, until the target moves."""
import numpy as np

from fikm_ros.stall import TARGET_MOVED, StallDetector

GOAL = np.array([1.0, 0.5, 0.0])


def test_latches_after_cycles_without_progress():
    """An error stuck above the floor for `cycles` cycles latches; falling errors never do."""
    d = StallDetector(cycles=5, progress=1e-4, floor=1e-3)
    assert not any(d.update(GOAL, 0.5 - 0.01 * k) for k in range(20))  # progress
    held = [d.update(GOAL, 0.3) for _ in range(7)]
    assert held[:5] == [False] * 5 and held[-1] and d.stalled


def test_never_below_the_floor():
    """A converged error (below the floor) never holds, however still it is."""
    d = StallDetector(cycles=3, progress=1e-4, floor=1e-3)
    assert not any(d.update(GOAL, 5e-4) for _ in range(50))


def test_a_moved_target_or_reset_releases():
    """Moving the target by more than TARGET_MOVED, or reset(), ends the hold."""
    d = StallDetector(cycles=3, progress=1e-4, floor=1e-3)
    for _ in range(5):
        d.update(GOAL, 0.3)
    assert d.stalled
    assert d.update(GOAL + TARGET_MOVED / 2, 0.3)  # a jitter of the same target: still held
    assert not d.update(GOAL + 2 * TARGET_MOVED, 0.3)  # moved: released, history new
    for _ in range(5):
        d.update(GOAL, 0.3)
    d.reset()
    assert not d.stalled and not d.update(GOAL, 0.3)


def test_a_target_that_gains_a_rotation_is_a_new_target():
    """A position-only target, then one with a rotation (more entries): no error, a new one."""
    d = StallDetector(cycles=3, progress=1e-4, floor=1e-3)
    for _ in range(5):
        d.update(GOAL, 0.3)
    assert d.stalled
    assert not d.update(np.concatenate([GOAL, np.eye(3).ravel()]), 0.3)


def test_pose_controller_after_warm_up_takes_a_rotation_target():
    """fikm_node's start: warm_up (a position target), then a pose target with a rotation."""
    from fikm_ros.controller import Controller, ControllerConfig, Target
    from fikm_ros.kinematics.fk import Kinematics
    from fikm_ros.robots import load_robot
    chain = load_robot('puma560')
    c = Controller(chain, ControllerConfig(task='pose', stall_cycles=25, max_error=0.1))
    c.warm_up()
    pose = Kinematics(chain).fk(chain.home + 0.1)
    result = c.step(chain.home, Target(pose.position, pose.rotation))
    assert result.state == 'TRACKING'
