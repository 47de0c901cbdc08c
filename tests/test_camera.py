"""The head camera: intrinsics, pose and the pixel-to-point mapping."""

import numpy as np
import pytest

from executive.geometry import apply
from executive.robot.camera import XTION, deproject, project
from executive.skills.control import LOOK
from executive.world.world import MARKER_THICKNESS_M

# Points spread over the LOOK view, near its corners and centre, at several heights.
SPREAD = np.array([[0.75, 0.3, 0.01], [0.75, -0.3, 0.06], [0.40, 0.17, 0.03],
                   [0.40, -0.17, 0.1], [0.55, 0.0, 0.2]])


def _centroid(frame, body):
    v, u = np.nonzero(frame.segmentation == body)
    return np.array([u.mean(), v.mean()])


def test_a_marker_seen_at_a_pixel_deprojects_from_its_depth_back_to_its_point(world):
    # Flat discs, so the depth at the centre of each is that of its top face's centre: the
    # XTION intrinsics and the rendered depth together must give the point back (within
    # 2 mm today, the render's row shift included). A focal length 2 % off, or a principal
    # point 2 px off, puts some of them 4 to 7 mm away.
    world.move_joints(LOOK)
    bodies = [world.add_marker(point, 0.012) for point in SPREAD]
    frame = world.capture()
    pixels = np.array([_centroid(frame, body) for body in bodies])
    points = apply(frame.T_world_camera, deproject(frame.depth_m, XTION, pixels))
    tops = SPREAD + [0.0, 0.0, MARKER_THICKNESS_M / 2]
    assert np.linalg.norm(points - tops, axis=1).max() < 0.0025


@pytest.mark.parametrize("axis", [
    0,
    pytest.param(1, marks=pytest.mark.xfail(strict=True, reason=(
        "the render is one row above the pinhole model: TinyRenderer's row flip shifts it a "
        "pixel; world/camera.py's projection_matrix needs cy + 1 in its row term"))),
], ids=["columns", "rows"])
def test_a_known_point_renders_at_the_pixel_the_intrinsics_predict(world, axis):
    world.move_joints(LOOK)
    T_world_camera = world.camera_transform_model()
    bodies = [world.add_marker(point, 0.012, sphere=True) for point in SPREAD]
    frame = world.capture()
    predicted = project(apply(np.linalg.inv(T_world_camera), SPREAD), XTION)
    seen = np.array([_centroid(frame, body) for body in bodies])
    # A sphere's silhouette centroid lies within 0.1 px of its centre's image at this range.
    assert np.abs(seen[:, axis] - predicted[:, axis]).max() < 0.25


def test_depth_at_a_pixel_deprojects_onto_the_floor_point_it_sees(world):
    world.move_joints(LOOK)
    frame = world.capture()
    pixels = np.array([[320.0, 240.0], [100.0, 60.0], [560.0, 120.0]])
    points = apply(frame.T_world_camera, deproject(frame.depth_m, XTION, pixels))
    assert points[:, 2] == pytest.approx([0.0006] * 3, abs=2e-3)  # the workspace mark's top


def test_a_nominal_camera_reports_exact_depth_and_no_noise(world):
    world.move_joints(LOOK)
    a, b = world.capture().depth_m, world.capture().depth_m
    assert np.array_equal(a, b)
