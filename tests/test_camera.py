"""The head camera: intrinsics, pose and the pixel-to-point mapping."""

import numpy as np
import pytest

from executive.geometry import apply
from executive.robot.camera import XTION, deproject, project
from executive.skills.control import LOOK


def test_the_xtion_intrinsics_are_the_published_ones():
    assert (XTION.width, XTION.height) == (640, 480)
    assert (XTION.fx, XTION.fy, XTION.cx, XTION.cy) == (537.49, 536.60, 319.97, 244.55)


def test_a_known_point_renders_at_the_pixel_the_intrinsics_predict(world):
    world.move_joints(LOOK)
    T_world_camera = world.camera_transform_model()
    points = np.array([[0.55, -0.1, 0.01], [0.45, 0.0, 0.01], [0.6, 0.2, 0.01]])
    bodies = [world.add_marker(point, 0.01, sphere=True) for point in points]
    frame = world.capture()
    predicted = project(apply(np.linalg.inv(T_world_camera), points), XTION)
    for body, pixel in zip(bodies, predicted, strict=True):
        v, u = np.nonzero(frame.segmentation == body)
        # Within a pixel: a sphere's silhouette centroid is not exactly its centre's image.
        assert np.hypot(u.mean() - pixel[0], v.mean() - pixel[1]) < 1.2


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
