"""Grasps taken from the floor: a guarded descent on the wrist force-torque sensor, a close that
keeps the finger tips on the floor, and what the pick skill makes of them, in the HSR reality
(arm-lift bias and noise, jaws closing along an arc)."""

import numpy as np
import pytest

from executive.skills import control
from executive.skills.control import GraspPose
from executive.skills.failures import SkillFailure
from executive.skills.grasping import GraspCandidate
from executive.skills.stages.grasp import TIPS_BELOW_TCP_M, TOUCH_FORCE_N, grasp, grasp_whole_body
from executive.skills.stages.verify import verify_lift
from executive.world.catalogue.objects import by_id
from executive.world.reality import load_reality, reality_path
from executive.world.simulated_robot import SimulatedRobot
from executive.world.world import World


def tip_height(world: World) -> float:
    """The true height of the lower finger tip above the floor (pybullet pads AABBs by 1 mm)."""
    return min(world.truth.link_aabb(f"finger_{s}_link")[0][2] for s in "lr") + 0.001


def hand_over_floor(seed: int) -> tuple[World, SimulatedRobot, dict[str, float]]:
    world = World(seed=seed, reality=load_reality(reality_path("hsr")))
    robot = SimulatedRobot(world)
    robot.command_gripper(0.06)
    above = {**control.CYLINDER_POSTURE, "wrist_roll": 0.0,
             "arm_lift": control.cylinder_lift(robot, 0.05)}
    robot.move_joints(above)
    return world, robot, above


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_guarded_descent_stops_with_the_tips_on_the_floor_whatever_the_lift_error(seed):
    world, robot, above = hand_over_floor(seed)
    with world:
        floor_lift = control.cylinder_lift(robot, TIPS_BELOW_TCP_M)
        touched = robot.move_joints({**above, "arm_lift": floor_lift - 0.015},
                                    stop_force_n=TOUCH_FORCE_N)
        assert touched and robot.contact_force() > TOUCH_FORCE_N
        assert abs(tip_height(world)) < 0.0015
        # The encoders, which carry the lift's error, put the tips within it of the floor.
        assert abs(robot.joints()["arm_lift"] - floor_lift) < 0.008


def test_an_unguarded_descent_is_not_stopped_by_a_touch():
    world, robot, above = hand_over_floor(0)
    with world:
        assert robot.move_joints({**above, "arm_lift": control.cylinder_lift(robot, 0.02)}) \
            is False


def test_following_the_floor_keeps_the_tips_on_it_as_the_arc_lifts_them():
    heights = {}
    for follow in (False, True):
        world, robot, above = hand_over_floor(0)
        with world:
            floor_lift = control.cylinder_lift(robot, TIPS_BELOW_TCP_M)
            robot.move_joints({**above, "arm_lift": floor_lift - 0.015},
                              stop_force_n=TOUCH_FORCE_N)
            robot.command_gripper(0.008, follow_surface=follow)
            heights[follow] = tip_height(world)
            assert robot.gripper_width() == pytest.approx(0.008, abs=0.002)
    # Closing from 60 to 8 mm raises the HSR's tips about 4 mm along their arc.
    assert heights[False] > 0.003
    assert heights[True] < 0.0015


def rod_trial(seed: int, z: float, spec_id: str = "l3_thin_rod"):
    world = World(seed=seed, reality=load_reality(reality_path("hsr")))
    body = world.add_object(by_id(spec_id), 0.7, 0.0, 0.0)
    world.settle(0.5)
    robot = SimulatedRobot(world)
    robot.move_joints(control.LOOK)
    control.align_cylinder(robot, np.array([0.7, 0.0]))
    candidate = GraspCandidate(GraspPose(0.7, 0.0, z, np.pi / 2), 0.06, 1.0, "test")
    return world, body, robot, candidate


@pytest.mark.parametrize("seed", [0, 1])
def test_an_8_mm_rod_is_picked_from_the_floor(seed):
    world, body, robot, candidate = rod_trial(seed, 0.011)
    with world:
        width = grasp(robot, candidate)
        verify_lift(robot, width)
        assert body in world.truth.held_objects()


def test_tips_that_touch_down_on_the_object_are_a_collision():
    # A 48 mm steel block with a grasp planned low along its 60 mm side, opening 60 mm: the
    # fingers come down on its top.
    world, body, robot, candidate = rod_trial(0, 0.011, "l3_heavy_block")
    with world:
        with pytest.raises(SkillFailure) as failure:
            grasp(robot, GraspCandidate(GraspPose(0.7, 0.0, 0.011, 0.0), 0.05, 1.0, "t"))
        assert failure.value.kind == "grasp.collision"
        assert "on the object" in str(failure.value)


@pytest.mark.parametrize("seen_height, from_floor", [(0.024, False), (0.010, True)])
def test_a_low_grasp_goes_to_the_floor_only_on_an_object_seen_low(seen_height, from_floor):
    # The knob: a 28 mm grip over a 36 mm, 4 mm skirt. Taken from the floor the pads would
    # meet the skirt; seen as 24 mm tall it keeps its planned height.
    world, body, robot, candidate = rod_trial(0, 0.0116, "knob_1")
    with world:
        grasp(robot, candidate, object_height_m=seen_height)
        assert (tip_height(world) < 0.0015) == from_floor


# 1.1 m out, ik_tuned's solve keeps the base still and lowers the hand with the arm: solved
# 0.1 m above the rod, the lift would sit at its lower limit with no room to come down.
@pytest.mark.parametrize("controller, x, y", [("ik", 0.7, 0.0), ("ik_tuned", 0.7, 0.0),
                                              ("ik_tuned", 1.1, -0.3)])
def test_a_whole_body_controller_takes_a_low_grasp_from_the_floor_too(controller, x, y):
    world = World(seed=0, reality=load_reality(reality_path("hsr")))
    body = world.add_object(by_id("l3_thin_rod"), x, y, 0.0)
    world.settle(0.5)
    robot = SimulatedRobot(world)
    robot.move_joints(control.LOOK)
    candidate = GraspCandidate(GraspPose(x, y, 0.011, np.pi / 2), 0.06, 1.0, "test")
    with world:
        width = grasp_whole_body(robot, candidate, control.controller_named(controller), 0.008)
        assert tip_height(world) < 0.0015
        verify_lift(robot, width)
        assert body in world.truth.held_objects()
