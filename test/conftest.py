"""Shared fixtures: the bundled robots and the test data folder."""
from pathlib import Path

import pytest

from fikm_ros.robots import bundled_robots, load_robot

DATA = Path(__file__).parent / 'data'


@pytest.fixture(params=bundled_robots())
def chain(request):
    """Each bundled robot in turn."""
    return load_robot(request.param)

BAGS = Path(__file__).parent.parent / 'bags'
