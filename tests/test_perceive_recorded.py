"""Perception on recorded frames (``executive perceive``, and ``grasp plan`` without a mask):
the recorded-frame rules (``perception.RECORDED``) on a synthetic table top and on real PhoXi
heaps, and the command's output and errors."""

import json
from dataclasses import replace

import cv2
import numpy as np
import pytest

from executive.cli import main
from executive.robot.camera import XTION
from executive.robot.observation import Observation
from executive.skills import regions
from executive.skills.grasping.recorded import read_frame
from executive.skills.perception import MISSION, Plane, fit_floor, segment_frame, support_grid

K = f"{XTION.fx},{XTION.fy},{XTION.cx},{XTION.cy}"
BOXES = [(150, 150, 260, 230), (380, 260, 470, 340)]
"""The synthetic table's boxes (u0, v0, u1, v1)."""


def _lit_table(rng):
    """Return depth and RGB of a table top 0.7 m below a camera looking straight down: lit warm
    on the left and cool on the right, two boxes on it, the floor 1.45 m away beyond its edges
    and the robot's gripper reaching in at the image's bottom edge."""
    h, w = 480, 640
    depth = np.full((h, w), 1.45)
    depth[40:440, 60:580] = 0.70
    for (u0, v0, u1, v1), top in zip(BOXES, (0.66, 0.64), strict=True):
        depth[v0:v1, u0:u1] = top
    depth[420:480, 300:360] = 0.45
    depth += rng.normal(0, 0.001, depth.shape)
    t = np.linspace(0, 1, w)[None, :, None]
    light = np.linspace(0.8, 1.1, h)[:, None, None]
    rgb = np.broadcast_to((np.array([205, 150, 105]) * (1 - t)
                           + np.array([115, 150, 205]) * t) * light, (h, w, 3)).copy()
    rgb[depth > 1.0] = (90, 90, 90)
    rgb[150:230, 150:260] = (200, 40, 40)
    rgb[260:340, 380:470] = (30, 160, 150)
    rgb[420:480, 300:360] = (50, 50, 55)
    return depth, np.clip(rgb + rng.normal(0, 2, rgb.shape), 0, 255).astype(np.uint8)


@pytest.fixture(scope="module")
def lit_table(tmp_path_factory):
    folder = tmp_path_factory.mktemp("table")
    depth, rgb = _lit_table(np.random.default_rng(0))
    np.save(folder / "d.npy", depth)
    cv2.imwrite(str(folder / "c.png"), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
    return folder


def _perceive(capsys, *argv):
    status = main(["perceive", *argv, "--json"])
    captured = capsys.readouterr()
    return status, json.loads(captured.out) if status == 0 else None, captured.err


def test_a_lit_table_with_two_boxes_segments_into_exactly_the_boxes(lit_table, capsys):
    status, result, err = _perceive(capsys, "--depth", str(lit_table / "d.npy"), "--rgb",
                                    str(lit_table / "c.png"), "--intrinsics", K)
    assert status == 0 and err == ""
    assert [tuple(i["box_px"]) for i in result["instances"]] == BOXES
    assert [i["area_px"] for i in result["instances"]] == [110 * 80, 90 * 80]
    assert [i["height_m"] for i in result["instances"]] == pytest.approx([0.04, 0.06], abs=3e-3)
    assert result["support"]["height_m"] == pytest.approx(0.0, abs=1e-3)
    assert result["target"] == 1  # the box nearer the camera's place on the table
    assert result["instances"][1]["distance_m"] == pytest.approx(0.647, abs=0.01)


def test_a_median_colour_test_takes_the_lit_side_of_the_table_for_an_object(lit_table):
    recorded = read_frame(lit_table / "d.npy", K, lit_table / "c.png")
    obs = Observation(recorded.rgb, recorded.depth_m, recorded.frame.intrinsics,
                      recorded.frame.T_world_camera, 0.0)
    median = replace(MISSION, adaptive_colour=False)
    found = segment_frame(obs, np.random.default_rng(0), settings=median).detections
    # a wide strip of the table's lit side becomes one "object", four boxes large
    assert max(d.mask.sum() for d in found) > 4 * 110 * 80
    # the floor's own colour model takes the gradient for the table's: no region beyond the
    # two boxes and the two flat patches
    found = segment_frame(obs, np.random.default_rng(0), settings=MISSION).detections
    assert max(d.mask.sum() for d in found) <= 110 * 80 + 100


def test_a_camera_pose_that_puts_the_table_at_z_0_16_is_reported(lit_table, capsys, tmp_path):
    pose = np.diag([1.0, -1.0, -1.0, 1.0])
    pose[2, 3] = 0.86  # the camera 0.86 m above the world's origin, the table 0.7 m below it
    (tmp_path / "pose.json").write_text(json.dumps(pose.tolist()))
    status, result, err = _perceive(capsys, "--depth", str(lit_table / "d.npy"), "--rgb",
                                    str(lit_table / "c.png"), "--intrinsics", K,
                                    "--camera-pose", str(tmp_path / "pose.json"))
    assert status == 0
    assert result["support"]["height_m"] == pytest.approx(0.16, abs=2e-3)
    assert f"warning: {tmp_path / 'pose.json'}: the support plane fitted to the depth lies at " \
           "z = 0.160 m" in err
    assert len(result["instances"]) == 2 and result["world_frame"] == "camera pose"


def test_perceive_reports_every_bad_file_naming_it_and_the_field_with_status_2(tmp_path,
                                                                              capsys):
    np.save(tmp_path / "mm.npy", np.full((48, 64, 1), 800.0))
    (tmp_path / "cam.intr").write_text(json.dumps({"_fx": 500, "_fy": 500, "_cx": 32}))
    (tmp_path / "pose.tf").write_text("phoxi\nworld\n1 2\n1 0 0\n0 1 0\n0 0 1\n")
    status, _, err = _perceive(capsys, "--depth", str(tmp_path / "mm.npy"), "--rgb",
                               str(tmp_path / "absent.png"), "--intrinsics",
                               str(tmp_path / "cam.intr"), "--camera-pose",
                               str(tmp_path / "pose.tf"))
    assert status == 2 and "Traceback" not in err
    assert f"{tmp_path / 'mm.npy'}: depths up to 800: give metres" in err
    assert f"{tmp_path / 'cam.intr'}: _cy: missing" in err
    assert f"{tmp_path / 'cam.intr'}: _width: missing" in err
    assert f"{tmp_path / 'absent.png'}: not a readable image" in err
    assert f"{tmp_path / 'pose.tf'}: line 3: expected the translation as 3 numbers" in err


def test_perceive_draws_the_instances_into_a_picture(lit_table, tmp_path):
    out = tmp_path / "new" / "seen.png"
    assert main(["perceive", "--depth", str(lit_table / "d.npy"), "--rgb",
                 str(lit_table / "c.png"), "--intrinsics", K, "--out", str(out)]) == 0
    picture = cv2.imread(str(out))
    assert picture.shape == (480, 640, 3)
    assert not np.array_equal(picture, cv2.imread(str(lit_table / "c.png")))


def test_the_support_is_the_floor_a_heap_stands_on_not_the_top_of_a_larger_box():
    # seen from above: a bin floor at z = 0 around a box whose top (z = 0.05) shows more points
    v, u = np.mgrid[0:120, 0:160]
    z = np.where((u >= 25) & (u < 135) & (v >= 20) & (v < 100), 0.05, 0.0)
    z[:8] = z[-8:] = z[:, :8] = z[:, -8:] = 0.3  # the bin's walls, out to the image's edge
    points = np.stack([u * 0.004, v * 0.004, z], axis=-1)
    assert np.mean(z == 0.05) > np.mean(z == 0.0)
    flat = points.reshape(-1, 3)
    grid = support_grid(points, np.ones(z.shape, bool))
    rng = np.random.default_rng(0)
    assert fit_floor(flat, rng, 200).offset == pytest.approx(0.05, abs=1e-3)  # most inliers
    floor = fit_floor(flat, rng, 200, support_share=0.5, grid=grid)
    assert isinstance(floor, Plane) and floor.offset == pytest.approx(0.0, abs=1e-3)


def test_touching_boxes_of_different_heights_are_split_and_a_single_box_is_not():
    depth = np.full((100, 140), 0.80)
    depth[20:80, 20:70] = 0.75  # two boxes side by side, 3 cm apart in height
    depth[20:80, 70:120] = 0.72
    mask = depth < 0.79
    count, labels = regions.split_at_steps(mask, depth, 0.008, 80)
    assert count == 3
    assert {int(np.sum(labels == n)) for n in (1, 2)} == {60 * 50}
    single = np.where(mask, 0.75 + np.linspace(0, 0.02, 140)[None, :], 0.8)  # a sloping top
    assert regions.split_at_steps(mask, single, 0.008, 80)[0] == 2


@pytest.mark.parametrize("n", range(5))
def test_perceive_on_a_phoxi_heap_finds_the_objects_and_nothing_outside_the_bin(phoxi, n,
                                                                                capsys):
    status, result, err = _perceive(capsys, "--depth", str(phoxi / f"depth_{n}.npy"), "--rgb",
                                    str(phoxi / f"color_{n}.png"), "--intrinsics",
                                    str(phoxi / "phoxi.intr"), "--camera-pose",
                                    str(phoxi / "phoxi_to_world.tf"))
    assert status == 0 and err == ""  # the pose puts the bin's floor level at z = 0
    assert abs(result["support"]["height_m"]) < 0.02 and result["support"]["tilt_deg"] < 2
    segmask = cv2.imread(str(phoxi / f"segmask_{n}.png"), cv2.IMREAD_GRAYSCALE) > 0
    near = cv2.dilate(segmask.astype(np.uint8), np.ones((7, 7), np.uint8)) > 0
    instances = result["instances"]
    assert 6 <= len(instances) <= 25
    outside = 0
    covered = np.zeros_like(segmask)
    for instance in instances:
        u0, v0, u1, v1 = instance["box_px"]
        assert u0 >= 4 and v0 >= 4 and u1 <= 516 - 4 and v1 <= 386 - 4  # none at the edge
        box = np.zeros_like(segmask)
        box[v0:v1, u0:u1] = True
        outside += (box & near).sum() < 0.5 * box.sum()
        covered |= box
    assert outside <= 2
    count, labels, stats, _ = cv2.connectedComponentsWithStats(segmask.astype(np.uint8))
    objects = [k for k in range(1, count) if stats[k, cv2.CC_STAT_AREA] >= 1000]
    assert all((covered & (labels == k)).sum() > 0.5 * stats[k, cv2.CC_STAT_AREA]
               for k in objects)


@pytest.mark.parametrize("n", range(5))
def test_grasp_plan_without_a_mask_grasps_an_object_of_the_phoxi_heap(phoxi, n, capsys):
    status = main(["grasp", "plan", "--depth", str(phoxi / f"depth_{n}.npy"), "--intrinsics",
                   str(phoxi / "phoxi.intr"), "--rgb", str(phoxi / f"color_{n}.png"),
                   "--top", "1", "--json"])
    assert status == 0
    result = json.loads(capsys.readouterr().out)
    assert result["planned_on"].endswith("detected objects")
    u, v = result["chosen"]["pixel"]
    assert 20 <= u < 516 - 20 and 20 <= v < 386 - 20  # not at the image's edge
    segmask = cv2.imread(str(phoxi / f"segmask_{n}.png"), cv2.IMREAD_GRAYSCALE) > 0
    off_objects = cv2.distanceTransform((~segmask).astype(np.uint8), cv2.DIST_L2, 3)
    assert off_objects[int(round(v)), int(round(u))] <= 6  # on an object (its mask's rim)
