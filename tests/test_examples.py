"""The examples a reader is pointed to load as they are."""

from pathlib import Path

from executive.mission import validate
from executive.world.reality import load_reality

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def test_the_example_missions_validate():
    missions = sorted((EXAMPLES / "missions").glob("*.yaml"))
    assert missions
    assert validate([str(m) for m in missions]) == []


def test_the_example_realities_load():
    realities = sorted((EXAMPLES / "realities").glob("*.yaml"))
    assert realities
    for path in realities:
        assert load_reality(path).effects
