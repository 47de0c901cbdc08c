"""The GQ-CNN, its model files, the cross-entropy policy and planning on recorded frames."""

import json

import numpy as np
import pytest

from executive.cli import main
from executive.robot.camera import XTION
from executive.skills.classify import ModelFileError
from executive.skills.grasping.cem import CrossEntropyPolicy
from executive.skills.grasping.depth_frame import DepthFrame
from executive.skills.grasping.gqcnn import CROP_PX, GQCNN, TrainedGQCNN
from executive.skills.grasping.policies import POLICIES, policy_named
from executive.skills.grasping.sampler import HeightOffsetSampler
from executive.world.oracle.heap import Heap, heap_objects, look_at
from executive.world.reality import load_reality, reality_path


@pytest.fixture(scope="module")
def heap_frame():
    """A noisy tilted view of a dropped heap, with the objects' mask."""
    rng = np.random.default_rng(7)
    reality = load_reality(reality_path("hsr"))
    reality.reset(7)
    with Heap(heap_objects(5, rng), rng) as heap:
        T = look_at(np.array([-0.22, 0.0, 0.9]), np.zeros(3))
        depth, on_object = heap.view(T, reality)
    return DepthFrame(depth, XTION, T), on_object


def test_missing_model_file_is_named_in_the_error(tmp_path):
    path = tmp_path / "gqcnn_none.pt"
    with pytest.raises(ModelFileError, match="gqcnn_none.pt"):
        TrainedGQCNN.load(path)


def test_corrupt_model_file_is_named_in_the_error(tmp_path):
    path = tmp_path / "broken.pt"
    path.write_bytes(b"not a model at all")
    with pytest.raises(ModelFileError, match="broken.pt"):
        TrainedGQCNN.load(path)


def test_model_file_of_another_network_is_refused(tmp_path):
    import torch

    path = tmp_path / "other.pt"
    torch.save({"format": "executive.gqcnn/1", "state": {"w": torch.zeros(3)}}, path)
    with pytest.raises(ModelFileError, match="other.pt.*do not fit"):
        TrainedGQCNN.load(path)


def test_saved_network_loads_back_with_the_same_scores(tmp_path):
    network = GQCNN().eval()
    path = tmp_path / "m.pt"
    TrainedGQCNN(network, {"policy": "test"}).save(path)
    loaded = TrainedGQCNN.load(path)
    crops = np.random.default_rng(0).normal(0, 0.01, (4, CROP_PX, CROP_PX)).astype(np.float32)
    depth = np.full(4, 0.9)
    assert np.allclose(network.quality(crops, depth), loaded.network.quality(crops, depth))
    assert loaded.info == {"policy": "test"}


@pytest.mark.parametrize("policy", ["dexnet_mm", "dexnet4"])
def test_committed_models_load(policy):
    trained = TrainedGQCNN.load(POLICIES[policy].model_path)
    assert trained.info["policy"] == policy
    # Well above what guessing the commoner label scores (about 0.53 on these data).
    assert trained.info["held_out"]["accuracy"] > 0.7


def test_cross_entropy_policy_raises_the_elite_score_over_iterations(heap_frame):
    frame, on_object = heap_frame
    network = TrainedGQCNN.load(POLICIES["dexnet_mm"].model_path).network
    policy = CrossEntropyPolicy(HeightOffsetSampler(), network)
    result = policy.plan(frame, np.random.default_rng(0), on_object)
    history = result.elite_history
    assert len(history) == policy.settings.iterations + 1
    assert history[-1] > history[0]
    assert result.quality[0] == pytest.approx(max(result.quality))


def test_an_unknown_policy_is_refused_naming_the_known_ones():
    with pytest.raises(ValueError, match="dexnet_mm"):
        policy_named("dexnet9")


def _write_frame(tmp_path, frame: DepthFrame, on_object: np.ndarray):
    import cv2

    depth = frame.depth_m.copy()
    depth[::7, ::11] = 0.0  # holes, as a real sensor leaves them
    depth[100:110, 200:260] = np.nan
    np.save(tmp_path / "depth.npy", depth)
    cv2.imwrite(str(tmp_path / "mask.png"), on_object.astype(np.uint8) * 255)
    (tmp_path / "pose.json").write_text(json.dumps(frame.T_world_camera.tolist()))


def test_plan_command_prints_the_chosen_grasp_and_draws_it(tmp_path, heap_frame, capsys):
    frame, on_object = heap_frame
    _write_frame(tmp_path, frame, on_object)
    k = XTION
    status = main(["grasp", "plan", "--depth", str(tmp_path / "depth.npy"),
                   "--mask", str(tmp_path / "mask.png"),
                   "--intrinsics", f"{k.fx},{k.fy},{k.cx},{k.cy}",
                   "--camera-pose", str(tmp_path / "pose.json"), "--json",
                   "--out", str(tmp_path / "grasps.png")])
    assert status == 0
    result = json.loads(capsys.readouterr().out)
    chosen = result["chosen"]
    u, v = (int(round(c)) for c in chosen["pixel"])
    assert on_object[max(v - 8, 0) : v + 8, max(u - 8, 0) : u + 8].any()
    assert 0.0 <= chosen["quality"] <= 1.0
    assert all(n["quality"] <= chosen["quality"] + 1e-9 for n in result["next"])
    assert (tmp_path / "grasps.png").stat().st_size > 1000


def test_plan_command_reports_every_problem_with_a_frame(tmp_path, capsys):
    np.save(tmp_path / "mm.npy", np.full((48, 64), 900.0))
    (tmp_path / "pose.json").write_text("[[1, 0], [0, 1]]")
    status = main(["grasp", "plan", "--depth", str(tmp_path / "mm.npy"),
                   "--intrinsics", "500,500,32", "--camera-pose", str(tmp_path / "pose.json"),
                   "--mask", str(tmp_path / "absent.png")])
    err = capsys.readouterr().err
    assert status == 2
    assert "mm.npy" in err and "millimetres" in err
    assert "--intrinsics" in err
    assert "pose.json" in err and "4 x 4" in err
    assert "absent.png" in err
    assert "Traceback" not in err


def test_plan_command_names_a_bad_model_file(tmp_path, heap_frame, capsys):
    frame, on_object = heap_frame
    _write_frame(tmp_path, frame, on_object)
    (tmp_path / "bad.pt").write_bytes(b"\x00\x01")
    status = main(["grasp", "plan", "--depth", str(tmp_path / "depth.npy"),
                   "--intrinsics", "537.49,536.6,319.97,244.55",
                   "--model", str(tmp_path / "bad.pt")])
    assert status == 2
    assert "bad.pt" in capsys.readouterr().err
