"""Shared fixtures (the bundled robots, the test data folder) and the test layers.

Each test file is in one layer, marked here: ``live`` (real processes over DDS), ``bag``
(recordings) or else ``unit``. ``make test-unit`` runs ``-m unit``.
"""
import os
from pathlib import Path
import tempfile

import pytest

from fikm_ros.live.processes import PROFILE_VARIABLE, private_env
from fikm_ros.robots import bundled_robots, load_robot

DATA = Path(__file__).parent / 'data'
#: Fast DDS's discovery profile of fikm's launchers (config/fastdds_discovery.xml) for every
#: process of the run, this one and those it starts: a node started beside another one is
#: heard in 0.2 s, not after up to 3 s.
os.environ.setdefault(PROFILE_VARIABLE, private_env(0)[PROFILE_VARIABLE])


@pytest.fixture(params=bundled_robots())
def chain(request):
    """Each bundled robot in turn."""
    return load_robot(request.param)


BAGS = Path(__file__).parent.parent / 'bags'


@pytest.fixture(autouse=True, scope='session')
def _files_in_pytests_folder(tmp_path_factory):
    """The temporary files of the tests and of the processes they start (the nodes' logs,
    ROS's own log files) under pytest's base folder, which keeps the last three runs: not
    left in /tmp and ~/.ros/log, a folder for each process of every run."""
    folder = tmp_path_factory.mktemp('tmp')
    saved = {k: os.environ.get(k) for k in ('TMPDIR', 'ROS_LOG_DIR')}
    os.environ['TMPDIR'] = str(folder)
    os.environ['ROS_LOG_DIR'] = str(folder / 'ros_log')
    tempfile.tempdir = None  # tempfile reads TMPDIR again
    yield
    for key, value in saved.items():
        if value is None:
            os.environ.pop(key, None)
        else:
            os.environ[key] = value
    tempfile.tempdir = None


#: The files of the live and bag layers; every other test file is a unit test.
LIVE = {'test_live', 'test_bags_live', 'test_faults_live', 'test_lag_live', 'test_spin',
        'test_colcon_build', 'test_bench', 'test_private_apis', 'test_arm_stack_live',
        'test_two_hosts_live', 'test_view_live', 'test_view_meshes_live', 'test_operator_live',
        'test_physics_live', 'test_collision_live', 'test_sim_time_live'}
BAG = {'test_record', 'test_plain', 'test_native'}
#: Live files whose tests judge nothing by time (each counts, exits or merely reports): make
#: test runs them beside the unit and bag layers, on either worker. A test of another live
#: file that judges no time is marked ``@pytest.mark.beside`` in its file.
BESIDE = {'test_bench', 'test_colcon_build', 'test_private_apis', 'test_spin',
          'test_view_meshes_live', 'test_sim_time_live'}


@pytest.hookimpl(tryfirst=True)  # before pytest-xdist reads the xdist_group marks
def pytest_collection_modifyitems(items):
    """Mark each test with its layer, by its file; put the timed live tests first, as one group.

    The live tests that judge time (``live and not beside``) form one ``xdist_group``: under
    ``--dist loadgroup`` one worker runs them one after another, from the start, while the
    other takes the rest. A timed test thus never runs beside another timed test, only beside
    a unit test's computing or a ``beside`` test's nodes and browser (less than the two busy
    cores the live layer is run under), and each module's fixtures are set up once.
    """
    for item in items:
        module = item.path.stem
        layer = 'live' if module in LIVE else 'bag' if module in BAG else 'unit'
        item.add_marker(getattr(pytest.mark, layer))
        if module in BESIDE:
            item.add_marker(pytest.mark.beside)
        elif layer == 'live' and item.get_closest_marker('beside') is None:
            item.add_marker(pytest.mark.xdist_group('timed'))
    items.sort(key=lambda item: item.get_closest_marker('xdist_group') is None)
