"""A part that fell from the jaws off the workspace, where no survey looks, is looked for where
its track says it fell - faced first, the bins left out - and found there with its track."""

import numpy as np
import py_trees
import pytest

from executive.behaviours import keys
from executive.behaviours.context import MissionContext
from executive.behaviours.perceive import Perceive
from executive.fault_seam import FaultSeam
from executive.faults import FaultInjector
from executive.recovery import RecoveryMachine
from executive.robot.site import bin_centres, on_workspace
from executive.skills.classify import AppearanceClassifier
from executive.skills.perception import Detection
from executive.skills.tracking import TrackBook
from executive.world.catalogue.objects import by_id
from executive.world.faults import WorldFaults
from executive.world.reality import load_reality, reality_path
from executive.world.simulated_robot import SimulatedRobot
from executive.world.world import World

FELL_AT = np.array([0.25, -0.8])
"""Beside the workspace's right edge, between it and the bins' row."""
LANDED = np.array([0.30, -0.86])
"""Where the part really lies: 8 cm from where the hand was."""


@pytest.fixture(autouse=True)
def clean_blackboard():
    py_trees.blackboard.Blackboard.clear()
    yield
    py_trees.blackboard.Blackboard.clear()


def _track_of_a_part_picked_at(tracks: TrackBook, xy) -> int:
    points = np.array([[xy[0] + dx, xy[1] + dy, 0.017] for dx in (-0.04, 0.04)
                       for dy in (-0.025, 0.025)])
    (seen,) = tracks.observe([Detection(np.zeros((2, 2), bool), points, points.mean(axis=0),
                                        0.035, (0, 0, 1, 1))])
    return seen.track


def test_a_part_dropped_off_the_workspace_is_found_where_its_track_says_it_fell():
    assert not on_workspace(FELL_AT) and not on_workspace(LANDED)
    world = World(seed=0, reality=load_reality(reality_path("hsr")))
    body = world.add_object(by_id("screw_box_1"), *LANDED, 0.3)
    world.settle(0.5)
    robot = SimulatedRobot(world)
    tracks = TrackBook()
    track = _track_of_a_part_picked_at(tracks, (1.0, -0.3))
    tracks.dropped(track, FELL_AT)
    context = MissionContext(
        robot=robot, classifier=AppearanceClassifier.load(), planner=None, controller=None,
        recovery=RecoveryMachine(), faults=FaultSeam(FaultInjector((), seed=0), WorldFaults()),
        bins=bin_centres(), timeouts_s={}, rng=np.random.default_rng(0), tracks=tracks)
    stage = Perceive()
    tree = py_trees.trees.BehaviourTree(stage)
    tree.setup(context=context)
    with world:
        tree.tick()
        tree.tick()
        assert stage.status == py_trees.common.Status.SUCCESS
        (found,) = stage.bb.get(keys.SCENE).detections
        assert found.track == track
        landed = world.truth.object_position(body)[:2]
        assert np.hypot(*(found.centroid[:2] - landed)) < 0.03
        # The robot turned to face the place from home before driving to it (the way to a
        # place off the workspace may pass the bins).
        T = world.truth.base_transform()
        yaw = np.arctan2(T[1, 0], T[0, 0])
        assert abs(yaw - np.arctan2(FELL_AT[1], FELL_AT[0])) < 0.1
