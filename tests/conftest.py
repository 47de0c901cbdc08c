"""Shared fixtures: a fresh nominal world per test, closed afterwards."""

import pytest

from executive.world.world import World


@pytest.fixture
def world():
    w = World(seed=0)
    yield w
    w.close()
