"""Grasp data generation as a map over seeded heaps, in process, on a pool and on Ray."""

import json

import numpy as np
import pytest

from executive.cli import main
from executive.skills.grasping.gqcnn import CROP_PX
from executive.skills.grasping.policies import POLICIES
from executive.training.grasp_dataset import generate, load


def test_dataset_rows_are_crops_depths_and_robust_labels(tmp_path):
    summary = generate(POLICIES["dexnet_mm"], 1, tmp_path, seed=3, views=2, grasps_per_view=40)
    data = load(tmp_path)
    n = len(data["label"])
    assert n == summary["grasps"] > 0
    assert data["crops"].shape == (n, CROP_PX, CROP_PX)
    assert data["depth"].shape == (n,) and np.all((data["depth"] > 0.5) & (data["depth"] < 1.5))
    # Robust labels: success rates over 10 perturbations, so tenths in [0, 1].
    assert np.allclose(data["label"] * 10, np.round(data["label"] * 10), atol=1e-4)
    assert 0 < summary["positive"] < n
    assert summary["grasps_per_s_per_core"] > 0
    assert json.loads((tmp_path / "dataset.json").read_text())["policy"] == "dexnet_mm"


def test_same_seed_gives_the_same_data_on_one_process_or_a_pool(tmp_path):
    generate(POLICIES["dexnet4"], 2, tmp_path / "one", seed=5, views=1, grasps_per_view=30)
    generate(POLICIES["dexnet4"], 2, tmp_path / "pool", seed=5, views=1, grasps_per_view=30,
             workers=2)
    one, pool = load(tmp_path / "one"), load(tmp_path / "pool")
    assert np.array_equal(one["label"], pool["label"])
    assert np.array_equal(one["crops"], pool["crops"])


def test_dataset_runs_on_a_local_ray_instance(tmp_path):
    pytest.importorskip("ray")
    generate(POLICIES["dexnet4"], 2, tmp_path / "one", seed=5, views=1, grasps_per_view=30)
    generate(POLICIES["dexnet4"], 2, tmp_path / "ray", seed=5, views=1, grasps_per_view=30,
             ray_address="local")
    assert np.array_equal(load(tmp_path / "one")["label"], load(tmp_path / "ray")["label"])


def test_train_command_on_missing_data_says_what_is_missing(tmp_path, capsys):
    status = main(["grasp", "train", "--data", str(tmp_path / "nothing"),
                   "--out", str(tmp_path / "m.pt")])
    assert status == 2
    assert "nothing" in capsys.readouterr().err
