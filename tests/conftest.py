"""Shared fixtures: a fresh nominal world per test, closed afterwards; the real PhoXi frames."""

from pathlib import Path

import pytest

from executive.world.world import World


@pytest.fixture
def world():
    w = World(seed=0)
    yield w
    w.close()


PHOXI = Path(__file__).resolve().parents[2] / "shared" / "realframes" / "phoxi"
"""Five real PhoXi frames from the gqcnn repository, kept out of the project (see its README)."""


@pytest.fixture(scope="session")
def phoxi() -> Path:
    """The folder of the real PhoXi frames; the test is skipped, saying so, when it is absent."""
    if not (PHOXI / "phoxi.intr").is_file():
        pytest.skip(f"the real PhoXi frames are not at {PHOXI} (../shared/realframes/phoxi "
                    "from the repository)")
    return PHOXI
