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


def test_the_outside_effect_loads_as_a_candidate_and_removes_depth(monkeypatch):
    import numpy as np

    from executive.diagnosis.candidates import resolve_candidates
    from executive.robot.camera import Intrinsics

    monkeypatch.syspath_prepend(str(EXAMPLES / "effects"))
    (candidate,) = resolve_candidates("specular_dropout:SpecularDropout")
    effect = candidate.cls(fraction=0.5, radius=0.5)
    depth = np.full((48, 64), 0.9)
    k = Intrinsics(fx=50.0, fy=50.0, cx=32.0, cy=24.0, width=64, height=48)
    out = effect.on_depth(depth, k, np.random.default_rng(0))
    assert 0.05 < np.mean(out == 0) < 0.3 and np.all(out[0] == 0.9)  # the corners keep depth
