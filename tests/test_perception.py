"""Perception, classification and the PCA planner on real rendered frames."""

import numpy as np
import pytest

from executive.robot.observation import Observation
from executive.robot.site import workspace_bounds
from executive.skills.classify import AppearanceClassifier, ModelFileError
from executive.skills.grasping import PcaPlanner, filter_excluded
from executive.skills.grasping.planner import NoGrasp
from executive.skills.perception import fit_floor, segment
from executive.skills.stages.perceive import survey_posture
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
