"""The tool-kind recogniser the first-object chooser reads, on real survey renders."""

from __future__ import annotations

import numpy as np
import pytest

from executive.skills.classify import ModelFileError
from executive.skills.preference.selection import ObjectChooser
from executive.skills.preference.tool_kinds import ToolKinds, describe
from executive.training.tool_kinds import SURVEY_FROM_XY, survey_tools, train_tool_kinds
from executive.world.catalogue.preference import family_of

UNSEEN_SEEDS = range(9_100_000, 9_100_008)
"""Survey scenes neither the recogniser's training nor the bench draws."""


@pytest.fixture(scope="module")
def unseen_tools():
    return [tool for seed in UNSEEN_SEEDS for tool in survey_tools(seed)]


def test_the_committed_recogniser_names_unseen_tools_kinds(unseen_tools):
    recogniser = ToolKinds.load()
    described = describe([t.points for t in unseen_tools], SURVEY_FROM_XY, recogniser)
    named = [recogniser.kinds[i] for i in described.rows[:, :-1].argmax(axis=1)]
    truth = [family_of(t.spec) for t in unseen_tools]
    assert len(truth) >= 16
    assert np.mean([n == t for n, t in zip(named, truth, strict=True)]) >= 0.9
    assert np.allclose(described.rows[:, :-1].sum(axis=1), 1.0)
    assert np.all(described.confidence == described.rows[:, :-1].max(axis=1))
    distance = [np.hypot(*(t.points[:, :2].mean(axis=0) - SURVEY_FROM_XY)) for t in unseen_tools]
    assert np.allclose(described.rows[:, -1], distance)


def test_a_chooser_on_kinds_learns_which_kind_comes_first(unseen_tools):
    recogniser = ToolKinds.load()
    rows = describe([t.points for t in unseen_tools], SURVEY_FROM_XY, recogniser).rows
    rng = np.random.default_rng(0)
    # A planted rule on the true kinds: hammers first, then the nearest.
    hammer = np.array([family_of(t.spec) == "hammer" for t in unseen_tools])
    scenes = []
    for _ in range(40):
        pick = rng.choice(len(rows), int(rng.integers(2, 5)), replace=False)
        key = [(not hammer[i], rows[i, -1]) for i in pick]
        scenes.append((rows[pick], min(range(len(pick)), key=key.__getitem__)))
    chooser = ObjectChooser().fit(scenes[:20])
    agreement = np.mean([chooser.choose(f).index == k for f, k in scenes[20:]])
    assert agreement >= 0.85
    utility = dict(zip(recogniser.kinds, chooser.utility(np.eye(len(rows[0])))[:-1],
                       strict=True))
    assert max(utility, key=utility.get) == "hammer"


def test_training_twice_on_one_seed_writes_the_same_recogniser_file(tmp_path):
    paths = [tmp_path / "a" / "kinds.pt", tmp_path / "b" / "kinds.pt"]  # torch.save writes
    for path in paths:                                                  # the name in the file
        model, info = train_tool_kinds(4, seed=3)
        model.save(path)
    assert info["held_out_samples"] > 0 and "render_s" in info
    assert paths[0].read_bytes() == paths[1].read_bytes()
    again = ToolKinds.load(paths[0])
    assert again.kinds == model.kinds and again.info == model.info
    shape = np.random.default_rng(0).uniform(0.02, 0.3, (3, 6))
    assert np.allclose(again.probabilities(shape), model.probabilities(shape))


def test_a_missing_or_foreign_recogniser_file_is_named(tmp_path):
    with pytest.raises(ModelFileError, match="missing.pt.*train tool-kinds"):
        ToolKinds.load(tmp_path / "missing.pt")
    (tmp_path / "other.pt").write_bytes(b"not a model")
    with pytest.raises(ModelFileError, match="other.pt"):
        ToolKinds.load(tmp_path / "other.pt")
