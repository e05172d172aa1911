"""The one-call step (fikm_ros.lean) is the controller's step, bit for bit, state and all."""
import numpy as np
import pytest

from fikm_ros.controller import Controller, ControllerConfig, Target
from fikm_ros.robots import load_robot

LOOPS = {
    'paper': {},
    'lagging arm': {'loop': 'commanded', 'acceleration': (10.0,)},
    'commanded, no acceleration limits': {'loop': 'commanded', 'max_lead_s': 0.05},
    'capped error, no filters': {'max_error': 0.02},
    # fikm_node's default cycle: iterated, the stall hold and the settle stage (lean_converge)
    'node default': {'loop': 'commanded', 'acceleration': (10.0,), 'iterations': 50,
                     'settle_gain': 2.0, 'stall_cycles': 25, 'max_error': 0.1},
    'iterated, measured': {'iterations': 50, 'stall_cycles': 25},
    'iterated, commanded, no acceleration limits': {'loop': 'commanded', 'iterations': 20},
}


def _drive(controller, chain, seed, sag=0.0):
    """Step 400 cycles toward jumping targets, some out of reach; brake, reset, forget, scale.

    The arm lags its command, and sags by sag [rad] at its second joint (the settle stage).
    """
    rng = np.random.default_rng(seed)
    sag = np.eye(chain.n)[1] * sag
    q = chain.home.copy()
    home = controller.kinematics.fk(q).position
    results = []
    for k in range(400):
        if k % 50 == 0:
            goal = home + rng.normal(0.0, 0.3, 3)  # some beyond reach: limits, UNREACHABLE
            if chain.task == 'xy':
                goal[2] = 0.0
        if k == 120:
            controller.set_speed_scale(0.3)
        if k in (150, 151):
            results.append(controller.brake(q))
            continue
        if k == 200:
            controller.reset()
        if k == 260:
            controller.command.forget()
        r = controller.step(q, Target(goal))
        results.append(r)
        q = 0.7 * q + 0.3 * (r.command + sag)  # an arm that lags its command, and sags
    return results


def _same(a, b):
    if isinstance(a, np.ndarray):
        return a.shape == b.shape and np.array_equal(a, b, equal_nan=True)
    if isinstance(a, tuple):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    return a == b or (a != a and b != b)


@pytest.mark.parametrize('robot', ['arm_7dof', 'planar_2dof', 'planar_4dof'])
@pytest.mark.parametrize('loop', list(LOOPS))
def test_the_lean_step_is_the_step(robot, loop):
    """Each field of every step, the gain's history and the command state are identical."""
    chain = load_robot(robot)
    options = dict(LOOPS[loop])
    if loop == 'capped error, no filters':
        from fikm_ros.gain import GainConfig
        options['gain'] = GainConfig(filters=False)
    lean = Controller(chain, ControllerConfig(task=chain.task, **options))
    plain = Controller(chain, ControllerConfig(task=chain.task, **options))
    assert lean._lean is not None
    plain._lean = None  # the composed step of Controller.step
    sag = 0.002 if lean.settle.gain else 0.0
    a, b = _drive(lean, chain, 7, sag), _drive(plain, chain, 7, sag)
    states = {r.state for r in a if hasattr(r, 'state')}
    if loop != 'capped error, no filters':  # that one only tracks, 2 cm a cycle at most
        assert len(states) >= 2, states  # the run went through more than one state
    for k, (x, y) in enumerate(zip(a, b)):
        assert _same(tuple(x), tuple(y)), f'cycle {k}: {x} != {y}'
    for name in ('errors', 'k_applied', 'dr_previous', 'last_step', 'changes'):
        assert _same(getattr(lean.gain, name), getattr(plain.gain, name)), name
    for name in ('command', 'velocity', 'virtual'):
        assert _same(getattr(lean.command, name), getattr(plain.command, name)), name


def test_the_lean_step_is_not_taken_where_the_step_is_more_than_one_mapping():
    """The pose task, settling without iterations and the baselines keep the composed step."""
    chain = load_robot('arm_7dof')
    assert Controller(chain, ControllerConfig(task='pose'))._lean is None
    assert Controller(chain, ControllerConfig(task='pose', iterations=5))._lean is None
    assert Controller(chain, ControllerConfig(task='xyz', loop='commanded',
                                              settle_gain=2.0))._lean is None
    assert Controller(chain, ControllerConfig(task='xyz', method='dls'))._lean is None


def test_a_step_from_the_measured_joints_starts_from_that_very_array():
    """As the composed step: Teleop reads the pose off the result only when start is q."""
    chain = load_robot('arm_7dof')
    for options in ({}, {'loop': 'commanded', 'acceleration': (10.0,)}):
        controller = Controller(chain, ControllerConfig(task='xyz', **options))
        q = chain.home.copy()
        first = controller.step(q, Target(np.array([0.3, -0.4, 0.5])))
        assert first.start is q  # no command yet: from the measured joints
        second = controller.step(q, Target(np.array([0.3, -0.4, 0.5])))
        assert (second.start is q) == (options == {}), options
