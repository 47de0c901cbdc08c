"""Perception, classification and the PCA planner on real rendered frames."""

import numpy as np
import pytest

from executive.robot.hsr import TCP_FROM_PALM_M
from executive.robot.observation import Observation
from executive.robot.site import bin_centres, workspace_bounds
from executive.skills import control
from executive.skills.classify import AppearanceClassifier, ModelFileError
from executive.skills.grasping import PcaPlanner, filter_excluded
from executive.skills.grasping.planner import NoGrasp
from executive.skills.perception import Detection, fit_floor, segment, top_centre
from executive.skills.stages.perceive import (
    CLOSE_TILT_DEG,
    pickable_off_workspace,
    search_area,
    survey_posture,
)
from executive.world.catalogue.objects import by_id
from executive.world.catalogue.scene import choose_machine_shop, scatter
from executive.world.reality import load_reality, reality_path
from executive.world.simulated_robot import SimulatedRobot
from executive.world.world import World


@pytest.fixture(scope="module")
def scene():
    world = World(seed=4, reality=load_reality(reality_path("hsr")))
    rng = np.random.default_rng(4)
    specs = choose_machine_shop(2, rng)
    bodies = scatter(world, specs, rng)
    robot = SimulatedRobot(world)
    robot.move_joints(survey_posture())
    obs = robot.capture()
    yield world, specs, bodies, robot, obs
    world.close()


def test_objects_on_the_floor_are_found_near_where_they_stand(scene):
    world, specs, bodies, robot, obs = scene
    found = segment(obs, workspace_bounds(), robot.base_pose()[:2], np.random.default_rng(0))
    assert len(bodies) - 1 <= len(found) <= len(bodies)
    for detection in found:
        distance = min(np.hypot(*(detection.centroid[:2] - world.truth.object_position(b)[:2]))
                       for b in bodies)
        assert distance < 0.05


def test_an_empty_floor_has_no_objects():
    with World(seed=0, reality=load_reality(reality_path("hsr"))) as world:
        robot = SimulatedRobot(world)
        robot.move_joints(survey_posture())
        found = segment(robot.capture(), workspace_bounds(), robot.base_pose()[:2],
                        np.random.default_rng(0))
    assert found == []


def test_a_sheet_too_thin_for_depth_is_found_by_its_colour():
    with World(seed=3, reality=load_reality(reality_path("hsr"))) as world:
        world.add_object(by_id("l3_thin_sheet"), 0.7, 0.05, 0.4)
        world.settle(0.5)
        robot = SimulatedRobot(world)
        robot.move_joints(survey_posture())
        obs = robot.capture()
        (sheet,) = segment(obs, workspace_bounds(), robot.base_pose()[:2],
                           np.random.default_rng(0))
    assert np.hypot(*(sheet.centroid[:2] - (0.7, 0.05))) < 0.01
    assert sheet.height_m < 0.006
    grey = np.full_like(obs.rgb, 150)
    assert segment(Observation(grey, obs.depth_m, obs.intrinsics, obs.T_world_camera,
                               obs.time_s), workspace_bounds(), robot.base_pose()[:2],
                   np.random.default_rng(0)) == []


def test_the_floor_fit_recovers_a_tilted_plane_among_outliers():
    rng = np.random.default_rng(0)
    xy = rng.uniform(-1, 1, size=(2000, 2))
    z = 0.02 * xy[:, 0] + 0.01 + rng.normal(0, 0.002, 2000)
    points = np.column_stack([xy, z])
    points[:300, 2] += rng.uniform(0.02, 0.2, 300)  # objects standing on it
    plane = fit_floor(points, rng)
    assert plane.normal == pytest.approx(np.array([-0.02, 0, 1]) / np.hypot(0.02, 1), abs=3e-3)
    assert plane.height(np.array([[0.0, 0.0, 0.01]]))[0] == pytest.approx(0.0, abs=2e-3)


def test_the_packaged_classifier_names_most_objects_right_in_a_new_scene(scene):
    world, specs, bodies, robot, obs = scene
    classifier = AppearanceClassifier.load()
    found = segment(obs, workspace_bounds(), robot.base_pose()[:2], np.random.default_rng(0))
    right = 0
    for detection in found:
        labelled = classifier.label(detection, obs.rgb)
        body = min(bodies, key=lambda b: np.hypot(*(world.truth.object_position(b)[:2]
                                                     - detection.centroid[:2])))
        right += labelled.label == world.truth.spec(body).cls
    assert right >= 0.8 * len(found)


def test_a_missing_or_corrupt_model_file_is_named_in_the_error(tmp_path):
    with pytest.raises(ModelFileError, match=str(tmp_path / "none.pt")):
        AppearanceClassifier.load(tmp_path / "none.pt")
    corrupt = tmp_path / "corrupt.pt"
    corrupt.write_bytes(b"not a model")
    with pytest.raises(ModelFileError, match="corrupt.pt: not a classifier model file"):
        AppearanceClassifier.load(corrupt)


def _detection_of(world, robot, spec_id, x, y, yaw):
    body = world.add_object(by_id(spec_id), x, y, yaw)
    world.settle(0.5)
    robot.move_joints(survey_posture())
    obs = robot.capture()
    found = segment(obs, workspace_bounds(), robot.base_pose()[:2], np.random.default_rng(0))
    return body, obs, found[0]


def test_pca_closes_the_jaws_across_a_long_objects_axis():
    with World(seed=0) as world:
        robot = SimulatedRobot(world)
        _, obs, detection = _detection_of(world, robot, "file_1", 0.8, 0.1, 0.6)
        best = PcaPlanner().plan(detection, obs)[0]
    # The file lies along yaw 0.6: the jaws close across it, on its axis.
    assert abs(np.cos(best.pose.theta - 0.6)) < 0.1
    axis = np.array([np.cos(0.6), np.sin(0.6)])
    offset = np.array([best.pose.x - 0.8, best.pose.y - 0.1])
    assert abs(axis[0] * offset[1] - axis[1] * offset[0]) < 0.015
    assert best.width_m < 0.07


def test_replanning_skips_a_grasp_that_failed():
    with World(seed=0) as world:
        robot = SimulatedRobot(world)
        _, obs, detection = _detection_of(world, robot, "file_1", 0.8, 0.1, 0.6)
        first = PcaPlanner().plan(detection, obs)[0]
        second = PcaPlanner().plan(detection, obs, exclude=[first.pose])[0]
    assert np.hypot(second.pose.x - first.pose.x, second.pose.y - first.pose.y) > 0.01
    with pytest.raises(NoGrasp):
        filter_excluded([first], [first.pose])


def test_a_part_across_the_workspaces_edge_is_seen_clipped_and_one_inside_it_is_not():
    (x0, _), _ = workspace_bounds()
    with World(seed=0, reality=load_reality(reality_path("hsr"))) as world:
        world.add_object(by_id("drill_bit_case_1"), x0 - 0.02, -0.2, 0.0)  # its long side along x
        world.add_object(by_id("drill_bit_case_1"), 1.0, 0.2, 0.0)
        world.settle(0.5)
        robot = SimulatedRobot(world)
        robot.move_joints(survey_posture())
        found = segment(robot.capture(), workspace_bounds(), robot.base_pose()[:2],
                        np.random.default_rng(0))
    by_y = sorted(found, key=lambda d: d.centroid[1])
    assert [d.clipped for d in by_y] == [True, False]
    assert np.ptp(by_y[0].footprint[:, 0]) < 0.06 < np.ptp(by_y[1].footprint[:, 0])


def test_a_look_off_the_workspace_finds_a_fallen_part_but_not_the_bins_nor_one_at_a_wall():
    world = World(seed=0, reality=load_reality(reality_path("hsr")))
    bx, by = bin_centres()["box"]
    wall_x = bx + 0.16  # the bin's front wall, outside
    free_xy = np.array([wall_x + 0.2, by + 0.12])
    at_wall_xy = np.array([wall_x + 0.04, by - 0.12])  # its near side 1.5 cm from the wall
    for x, y in (free_xy, at_wall_xy):
        world.add_object(by_id("screw_box_1"), x, y, np.pi / 2)
    world.settle(0.5)
    robot = SimulatedRobot(world)
    look_at = np.array([wall_x + 0.12, by])
    with world:
        robot.move_joints(control.LOOK)
        control.face(robot, look_at)
        control.align_cylinder(robot, look_at)
        robot.move_joints(survey_posture(CLOSE_TILT_DEG))
        obs = robot.capture()
    region, keep_out = search_area(look_at)
    assert keep_out is not None and search_area(np.array([1.0, 0.0]))[1] is None
    found = segment(obs, region, robot.base_pose()[:2], np.random.default_rng(0),
                    keep_out=keep_out)
    world.close()
    # The bin's walls, and the part at the wall, are out of reach; the fallen part is found.
    near_wall = [d for d in found if np.hypot(*(d.centroid[:2] - at_wall_xy)) < 0.03]
    assert near_wall and not pickable_off_workspace(near_wall)
    (pickable,) = pickable_off_workspace(found)
    assert np.hypot(*(pickable.centroid[:2] - free_xy)) < 0.03


def _points_detection(points: np.ndarray) -> Detection:
    return Detection(np.zeros((2, 2), bool), points, points.mean(axis=0), float(points[:, 2].max()),
                     (0, 0, 1, 1))


def test_a_tall_objects_top_is_where_it_stands_however_its_depth_edge_trails():
    rng = np.random.default_rng(0)
    angle = rng.uniform(0, 2 * np.pi, 400)
    radius = 0.03 * np.sqrt(rng.uniform(0, 1, 400))
    top = np.stack([1.0 + radius * np.cos(angle), radius * np.sin(angle), np.full(400, 0.18)], 1)
    near_side = np.stack([np.full(300, 0.97), rng.uniform(-0.03, 0.03, 300),
                          rng.uniform(0.0, 0.18, 300)], 1)
    z = rng.uniform(0.0, 0.12, 300)  # mixed pixels trailing away from the camera, falling
    trail = np.stack([1.03 + (0.18 - z) * 0.5, rng.uniform(-0.02, 0.02, 300), z], 1)
    can = _points_detection(np.concatenate([top, near_side, trail]))
    assert abs(can.centroid[0] - 1.0) > 0.01
    assert np.hypot(*(top_centre(can) - [1.0, 0.0])) < 0.01
    flat = _points_detection(np.stack([rng.uniform(0.9, 1.1, 300), rng.uniform(-0.02, 0.02, 300),
                                   rng.uniform(0.004, 0.009, 300)], 1))
    assert np.allclose(top_centre(flat), flat.centroid[:2])


def test_pca_grasps_a_tall_object_high_enough_for_the_palm_to_clear_its_top():
    rng = np.random.default_rng(1)
    points = np.stack([1.0 + rng.uniform(-0.03, 0.03, 500), rng.uniform(-0.03, 0.03, 500),
                       rng.uniform(0.0, 0.177, 500)], 1)
    can = _points_detection(points)
    best = PcaPlanner().plan(can, None)[0]
    palm_z = best.pose.z + TCP_FROM_PALM_M
    assert palm_z > can.height_m + 0.01
    low = _points_detection(points * [1.0, 1.0, 0.3])  # 53 mm tall: half height, as before
    assert PcaPlanner().plan(low, None)[0].pose.z == pytest.approx(0.5 * low.height_m)
