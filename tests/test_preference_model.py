"""The preference model: the crop VAE, the GPs on its latents, object choice, and the
human_guided policy's ranking (synthetic crops and stand-in planners: no long training)."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch

from executive.cli import main
from executive.robot.camera import XTION
from executive.robot.observation import Observation
from executive.skills.control import GraspPose
from executive.skills.grasping import human_guided
from executive.skills.grasping.human_guided import HumanGuidedPlanner, load_preference
from executive.skills.grasping.planner import GraspCandidate
from executive.skills.grasping.policies import POLICIES
from executive.skills.preference.gp import (
    CorrectionGP,
    GoodBadGP,
    ScoreGP,
    corrected_grasp,
    most_uncertain,
    nearest_candidate,
)
from executive.skills.preference.labels import LabelFileError, write_frame
from executive.skills.preference.model import LabelledLatents, PreferenceModel, to_grasp_frame
from executive.skills.preference.selection import ObjectChooser, shape_features
from executive.skills.preference.vae import CropVAE, LossWeights, TrainedVAE, vae_loss
from executive.training.preference_vae import VaeSettings, train_vae


def synthetic_crops(n: int, seed: int = 0) -> np.ndarray:
    """Crops of a floor of one colour and depth, each channel's level drawn at random."""
    rng = np.random.default_rng(seed)
    levels = rng.uniform(0.1, 0.9, (n, 4, 1, 1)).astype(np.float32)
    return np.broadcast_to(levels, (n, 4, 100, 100)).copy()


def test_vae_reconstructs_better_than_the_mean_image():
    vae = train_vae(synthetic_crops(64), VaeSettings(latent_dim=8, epochs=20, batch=16,
                                                     held_out=0.25, learning_rate=3e-3,
                                                     threads=1))
    held_out = vae.info["held_out"]
    assert held_out["reconstruction_mse"] < 0.8 * held_out["mean_image_mse"]
    assert vae.encode(synthetic_crops(3, seed=1)).shape == (3, 8)


def test_vae_ic_loss_adds_the_weighted_classification_term():
    torch.manual_seed(0)
    net = CropVAE(8)
    x, turned = torch.randn(4, 4, 100, 100), torch.tensor([0, 1, 0, 1])
    with torch.no_grad():
        torch.manual_seed(1)
        plain = vae_loss(net, x, turned, LossWeights(1.0, 0.0))
        torch.manual_seed(1)
        ic = vae_loss(net, x, turned, LossWeights(0.6, 0.4))
    assert float(ic["classification"]) > 0
    expected = 0.6 * (plain["total"] - 0.0) + 0.4 * ic["classification"]
    assert float(ic["total"]) == pytest.approx(float(expected), rel=1e-5)


def test_vae_file_round_trip(tmp_path):
    vae = TrainedVAE(CropVAE(8), {"command": "x"}, np.zeros(8), np.ones(8))
    vae.save(tmp_path / "v.pt")
    back = TrainedVAE.load(tmp_path / "v.pt")
    crops = synthetic_crops(2)
    assert np.allclose(back.encode(crops), vae.encode(crops))
    assert back.info["command"] == "x"


def planted(n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    z = rng.normal(size=(n, 24))
    good = z[:, 0] + 0.5 * z[:, 1] > 0
    score = 1 / (1 + np.exp(-2 * z[:, 0]))
    correction = np.column_stack([4 * z[:, 2], 2 * z[:, 3], 0.3 * z[:, 0]])
    return z, good, score, correction


def test_gps_separate_a_planted_preference():
    z, good, score, correction = planted(260, 0)
    train, test = slice(0, 60), slice(60, None)
    accuracy = (GoodBadGP().fit(z[train], good[train]).predict(z[test]) == good[test]).mean()
    assert accuracy > 0.8
    predicted = ScoreGP().fit(z[train], score[train]).predict(z[test])
    assert np.median(np.abs(predicted - score[test]) / score[test]) < 0.2
    moved = CorrectionGP().fit(z[train], correction[train]).predict(z[test])
    assert np.mean(np.abs(moved - correction[test])) < 0.5 * np.mean(np.abs(correction[test]))


def test_the_grasp_to_ask_about_next_lies_on_the_learned_boundary():
    z, good, _, _ = planted(260, 0)
    labelled = np.arange(30)
    classifier = GoodBadGP().fit(z[labelled], good[labelled])
    ask = most_uncertain(classifier, z, labelled)
    assert ask not in labelled
    p = classifier.prob_good(z)
    assert abs(p[ask] - 0.5) == np.abs(np.delete(p, labelled) - 0.5).min()
    with pytest.raises(ValueError, match="every grasp"):
        most_uncertain(classifier, z[:30], labelled)


def test_one_class_labels_give_that_class():
    z = np.random.default_rng(0).normal(size=(5, 3))
    assert np.all(GoodBadGP().fit(z, np.ones(5, bool)).prob_good(z) == 1.0)


def test_correction_moves_to_the_nearest_candidate():
    grasp = np.array([[10.0, 0.0, np.pi / 2]])  # jaw axis along +y
    moved = corrected_grasp(grasp, np.array([[2.0, 3.0, 0.0]]))  # 2 along, 3 across
    assert np.allclose(moved[0, :2], [10.0 - 3.0, 2.0])
    candidates = np.array([[0.0, 0.0, 0.0], [7.0, 2.0, np.pi / 2 + 0.05], [7.0, 2.0, 0.0]])
    assert nearest_candidate(moved[0], candidates) == 1
    image = np.array([[3.0, 4.0, 0.0]])
    assert np.allclose(to_grasp_frame(image, np.array([np.pi / 2])), [[4.0, -3.0, 0.0]])


def test_object_chooser_learns_a_planted_first_pick():
    rng = np.random.default_rng(3)
    scenes = []
    for _ in range(70):
        f = rng.normal(size=(int(rng.integers(2, 6)), 7))
        scenes.append((f, int(np.argmax(f[:, 0]))))
    chooser = ObjectChooser().fit(scenes[:20])
    agreement = np.mean([chooser.choose(f).index == k for f, k in scenes[20:]])
    assert agreement >= 0.85
    assert chooser.choose(scenes[20][0], [0.1] * 7).ask_operator  # the detector is unsure


def test_a_feature_the_demonstrations_never_vary_does_not_swing_the_choice():
    rng = np.random.default_rng(4)
    scenes = []
    for _ in range(20):  # the first feature decides; the second is all but constant
        f = np.column_stack([rng.normal(size=4), rng.normal(0.0, 1e-6, 4)])
        scenes.append((f, int(np.argmax(f[:, 0]))))
    chooser = ObjectChooser().fit(scenes)
    unseen = np.array([[1.0, 0.0], [0.0, 1.0]])  # the second object shows the unseen feature
    assert chooser.choose(unseen).index == 0
    assert abs(chooser.utility(unseen)[1]) < abs(chooser.utility(unseen)[0])


def test_shape_features_find_the_head():
    handle = np.column_stack([np.linspace(-0.15, 0.0, 300), np.zeros(300), np.full(300, 0.02)])
    yy, xx = np.meshgrid(np.linspace(-0.05, 0.05, 20), np.linspace(0.0, 0.04, 20))
    head = np.column_stack([xx.ravel(), yy.ravel(), np.full(400, 0.03)])
    handle[:, 1] += np.tile([-0.01, 0.01], 150)
    f = shape_features(np.concatenate([handle, head]), (1.0, 0.0))
    length, head_width, head_length, neck = f[:4]
    assert length == pytest.approx(0.19, abs=0.01)
    assert head_width == pytest.approx(0.10, abs=0.01)
    assert neck == pytest.approx(0.02, abs=0.005)
    assert 0.02 < head_length < 0.06


class Scripted:
    """A stand-in for Dex-Net MM: fixed candidates, best first."""

    name = "dexnet_mm"

    def __init__(self, candidates: list[GraspCandidate]) -> None:
        self.candidates = candidates

    def plan(self, detection, obs, exclude=()):
        return list(self.candidates)


def frame_and_candidates() -> tuple[Observation, list[GraspCandidate]]:
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])  # looking straight down
    T[2, 3] = 1.0
    rgb = np.full((480, 640, 3), 90, np.uint8)
    rgb[:, 320:] = 200  # a bright half
    obs = Observation(rgb, np.full((480, 640), 1.0, np.float32), XTION, T, 0.0)
    candidates = [GraspCandidate(GraspPose(x, 0.0, 0.02, 0.0), 0.08, q, "dexnet_mm")
                  for x, q in ((-0.1, 0.9), (0.0, 0.8), (0.1, 0.7))]
    return obs, candidates


def test_policy_keeps_dexnet_order_without_labels(tmp_path, monkeypatch):
    monkeypatch.setattr(human_guided, "PREFERENCE_PATH", tmp_path / "none.pt")
    model, why = load_preference(None)
    assert model is None and "Dex-Net MM's order" in why
    empty = tmp_path / "labels.jsonl"
    empty.write_text("")
    TrainedVAE(CropVAE(8)).save(tmp_path / "v.pt")
    model, why = load_preference(empty, tmp_path / "v.pt")
    assert model is None and "no label" in why
    obs, candidates = frame_and_candidates()
    planner = HumanGuidedPlanner(Scripted(candidates), model, why)
    assert planner.plan(None, obs) == candidates
    built = POLICIES["human_guided"].planner(0)
    assert built.name == "human_guided" and built.preference is None


def test_policy_ranks_by_preference():
    obs, candidates = frame_and_candidates()

    class Brightest:
        def preference(self, crops):
            return crops[:, :3].mean(axis=(1, 2, 3))

    ranked = HumanGuidedPlanner(Scripted(candidates), Brightest()).plan(None, obs)
    # Image u grows with world x under this camera: the brightest crop is the last candidate.
    assert [c.pose.x for c in ranked] == [0.1, 0.0, -0.1]
    assert all(c.planner == "human_guided" for c in ranked)


def test_model_from_labels_round_trip(tmp_path):
    rgb = np.full((120, 160, 3), 100, np.uint8)
    rgb[:, 80:] = 220
    depth = np.full((120, 160), 1.0, np.float32)
    write_frame(tmp_path / "f.npz", rgb, depth, (100.0, 100.0, 80.0, 60.0),
                np.array([[40.0, 60.0, 0.0, 40.0, 1.0], [120.0, 60.0, 0.0, 40.0, 1.0]]),
                np.array([0.9, 0.8]))
    lines = []
    for n, (u, verdict, score) in enumerate([(40, "bad", 0.1), (120, "good", 0.9),
                                             (45, "bad", 0.2), (115, "good", 0.8)]):
        lines.append({"schema": "executive.grasp_labels/1", "frame": "f.npz", "object": 0,
                      "grasp": {"u": u, "v": 60.0, "angle": 0.0, "width_px": 40.0,
                                "depth": 1.0}, "label": verdict, "score": score,
                      "correction": {"du": 1.0 * n, "dv": 0.0, "dtheta": 0.0},
                      "operator": "test", "time": "2025-05-01T10:02:11+00:00"})
    path = tmp_path / "labels.jsonl"
    path.write_text("".join(json.dumps(line) + "\n" for line in lines))
    torch.manual_seed(0)
    vae = TrainedVAE(CropVAE(8))
    model = PreferenceModel.from_labels(path, vae)
    assert model.fitted and len(model.labelled) == 4
    model.save(tmp_path / "m.pt")
    back = PreferenceModel.load(tmp_path / "m.pt")
    assert np.allclose(back.labelled.latents, model.labelled.latents)
    assert isinstance(back.labelled, LabelledLatents)


def test_malformed_labels_are_refused_with_the_line(tmp_path, capsys):
    good = {"schema": "executive.grasp_labels/1", "frame": "f.npz", "object": 0,
            "grasp": {"u": 1.0, "v": 2.0, "angle": 0.0, "width_px": 40.0, "depth": 1.0},
            "label": "good", "operator": "test", "time": "2025-05-01T10:02:11+00:00"}
    path = tmp_path / "labels.jsonl"
    path.write_text(json.dumps(good) + "\n" + json.dumps({**good, "score": 3.0}) + "\n")
    TrainedVAE(CropVAE(8)).save(tmp_path / "v.pt")
    with pytest.raises(LabelFileError, match=r"labels\.jsonl:2: score"):
        load_preference(path, tmp_path / "v.pt")
    assert main(["train", "preference", "--labels", str(path), "--vae",
                 str(tmp_path / "v.pt"), "--out", str(tmp_path / "m.pt")]) == 2
    assert "labels.jsonl:2: score" in capsys.readouterr().err
    assert not (tmp_path / "m.pt").exists()
