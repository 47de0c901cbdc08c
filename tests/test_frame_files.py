"""Recorded frames' files in the formats published Dex-Net data come in (gqcnn's): depth shaped
(H, W, 1), colour at twice the depth's size, ``.intr`` intrinsics and ``.tf`` camera poses; a
bad file is refused naming the file and the field, every problem at once."""

import json

import cv2
import numpy as np
import pytest

from executive.skills.frame_files import read_intr, read_pose
from executive.skills.grasping.recorded import FrameError, read_frame

PHOXI_INTR = {"_cy": 191.75, "_cx": 255.5, "_fy": 552.5, "_height": 386, "_fx": 552.5,
              "_width": 516, "_skew": 0.0, "_K": 0, "_frame": "phoxi"}
PHOXI_TF = """phoxi
world
0.385146 -0.121589 0.808145
0.005659 -0.999983 0.001249
-0.989208 -0.005415 0.146420
-0.146410 -0.002064 -0.989222
"""


def _table(shape=(386, 516), depth_m=0.8):
    depth = np.full(shape, depth_m, np.float32)
    depth[150:220, 200:300] = depth_m - 0.05
    return depth


def _write(tmp_path, depth, colour=None, intr=PHOXI_INTR):
    np.save(tmp_path / "depth.npy", depth)
    (tmp_path / "cam.intr").write_text(json.dumps(intr))
    if colour is not None:
        cv2.imwrite(str(tmp_path / "colour.png"), colour)
    return tmp_path / "depth.npy", str(tmp_path / "cam.intr")


def test_depth_shaped_h_w_1_reads_as_an_h_w_image(tmp_path):
    depth, intr = _write(tmp_path, _table()[..., None])
    recorded = read_frame(depth, intr)
    assert recorded.frame.depth_m.shape == (386, 516)
    assert recorded.depth_m.shape == (386, 516)


def test_colour_at_twice_the_depths_size_is_registered_by_scaling_it_down(tmp_path):
    colour = np.zeros((772, 1032, 3), np.uint8)
    colour[300:440, 400:600] = (0, 0, 255)  # red over the box, at twice its pixel coordinates
    depth, intr = _write(tmp_path, _table(), colour)
    recorded = read_frame(depth, intr, tmp_path / "colour.png")
    assert recorded.picture.shape == (386, 516, 3)
    assert recorded.rgb.shape == (386, 516, 3)
    assert tuple(recorded.rgb[185, 250]) == (255, 0, 0)  # RGB order, on the box
    assert tuple(recorded.rgb[100, 100]) == (0, 0, 0)


def test_colour_of_another_aspect_ratio_is_refused_naming_the_file(tmp_path):
    depth, intr = _write(tmp_path, _table(), np.zeros((700, 1032, 3), np.uint8))
    with pytest.raises(FrameError) as err:
        read_frame(depth, intr, tmp_path / "colour.png")
    (problem,) = err.value.problems
    assert problem.startswith(f"{tmp_path / 'colour.png'}: image is 1032 x 700")
    assert "not the same aspect ratio" in problem


def test_a_gqcnn_intr_file_gives_the_intrinsics(tmp_path):
    depth, intr = _write(tmp_path, _table())
    k = read_frame(depth, intr).frame.intrinsics
    assert (k.width, k.height, k.fx, k.fy, k.cx, k.cy) == (516, 386, 552.5, 552.5, 255.5, 191.75)


def test_an_intr_file_for_twice_the_depths_size_is_scaled_to_it(tmp_path):
    double = {**PHOXI_INTR, "_fx": 1105.0, "_fy": 1105.0, "_cx": 511.0, "_cy": 383.5,
              "_width": 1032, "_height": 772}
    (tmp_path / "x.intr").write_text(json.dumps(double))
    problems: list[str] = []
    k = read_intr(tmp_path / "x.intr", 516, 386, problems)
    assert problems == []
    assert (k.width, k.height, k.fx, k.cx, k.cy) == (516, 386, 552.5, 255.5, 191.75)


def test_a_bad_intr_file_is_refused_naming_the_file_and_every_field(tmp_path):
    bad = {**PHOXI_INTR, "_fy": -552.5, "_cx": "middle"}
    del bad["_fx"]
    depth, intr = _write(tmp_path, _table(), intr=bad)
    with pytest.raises(FrameError) as err:
        read_frame(depth, intr)
    problems = err.value.problems
    assert f"{intr}: _fx: missing" in problems
    assert f"{intr}: _cx: expected a finite number, got '\"middle\"'" in problems
    assert f"{intr}: _fy: must be positive, got -552.5" in problems


def test_a_missing_intr_file_is_refused_naming_the_flag_and_the_file(tmp_path):
    depth, _ = _write(tmp_path, _table())
    with pytest.raises(FrameError) as err:
        read_frame(depth, str(tmp_path / "absent.intr"))
    (problem,) = err.value.problems
    assert problem.startswith(f"--intrinsics: {tmp_path / 'absent.intr'}: not a readable .intr")


def test_a_gqcnn_tf_file_is_read_as_camera_to_world(tmp_path):
    (tmp_path / "cam.tf").write_text(PHOXI_TF)
    T = read_pose(tmp_path / "cam.tf")
    assert T[:3, 3] == pytest.approx([0.385146, -0.121589, 0.808145])
    assert T[:3, :3][0] == pytest.approx([0.005659, -0.999983, 0.001249])  # rows as written
    assert T[2, 2] < -0.98  # the optical axis points down: the camera looks at the floor


def test_a_tf_file_from_the_world_to_the_camera_is_inverted(tmp_path):
    (tmp_path / "cam.tf").write_text(PHOXI_TF)
    T = read_pose(tmp_path / "cam.tf")
    inverse = np.linalg.inv(T)
    flipped = ["world", "phoxi", " ".join(f"{v:.9f}" for v in inverse[:3, 3])]
    flipped += [" ".join(f"{v:.9f}" for v in row) for row in inverse[:3, :3]]
    (tmp_path / "world.tf").write_text("\n".join(flipped))
    assert read_pose(tmp_path / "world.tf") == pytest.approx(T, abs=1e-6)


def test_a_tf_file_with_a_bad_line_is_refused_naming_the_line(tmp_path):
    (tmp_path / "cam.tf").write_text(PHOXI_TF.replace("0.385146 -0.121589 0.808145", "0.38 x"))
    depth, intr = _write(tmp_path, _table())
    with pytest.raises(FrameError) as err:
        read_frame(depth, intr, camera_pose=tmp_path / "cam.tf")
    (problem,) = err.value.problems
    assert problem == (f"{tmp_path / 'cam.tf'}: line 3: expected the translation as 3 numbers, "
                       "got '0.38 x'")


def test_without_a_pose_the_world_is_levelled_on_the_fitted_support_plane(tmp_path):
    # a camera 0.7 m above a table, tilted 20 deg about its x axis
    k = dict(fx=525.0, fy=525.0, cx=319.5, cy=239.5)
    v, u = np.mgrid[0:480, 0:640]
    tilt = np.deg2rad(20.0)
    ray = np.stack([(u - k["cx"]) / k["fx"], (v - k["cy"]) / k["fy"], np.ones(u.shape)], -1)
    down = np.array([0.0, np.sin(tilt), np.cos(tilt)])  # the table's normal, away from the camera
    depth = 0.7 / (ray @ down)
    depth[200:260, 300:380] -= 0.05  # a box
    np.save(tmp_path / "d.npy", depth)
    recorded = read_frame(tmp_path / "d.npy", f"{k['fx']},{k['fy']},{k['cx']},{k['cy']}")
    T = recorded.frame.T_world_camera
    assert not recorded.pose_given
    assert T[:3, 3] == pytest.approx([0.0, 0.0, 0.7], abs=2e-3)  # above the plane's origin
    assert T[:3, :3] @ down == pytest.approx([0.0, 0.0, -1.0], abs=1e-3)  # the normal is z
    corner = recorded.frame.world_points(np.array([[10.0, 470.0]]), depth[470:471, 10])
    assert corner[0, 2] == pytest.approx(0.0, abs=1e-3)


def test_the_phoxi_frames_read_in_their_published_formats(phoxi):
    for n in range(5):
        recorded = read_frame(phoxi / f"depth_{n}.npy", str(phoxi / "phoxi.intr"),
                              phoxi / f"color_{n}.png", camera_pose=phoxi / "phoxi_to_world.tf")
        assert recorded.depth_m.shape == (386, 516)  # stored (386, 516, 1)
        assert recorded.rgb.shape == (386, 516, 3)  # stored 1032 x 772
        assert recorded.frame.intrinsics.fx == 552.5
        assert recorded.pose_given
        assert recorded.frame.T_world_camera[2, 3] == pytest.approx(0.808145)
