"""The verify, transport, drop and return skills on their own, in the simulator, from an object
already held: each skill's result checked against the world's truth (``world.truth``)."""

import numpy as np
import pytest

from executive.robot.hsr import MAX_THROW_M
from executive.robot.site import bin_centres
from executive.skills import control
from executive.skills.control import GraspPose
from executive.skills.failures import SkillFailure
from executive.skills.grasping import GraspCandidate
from executive.skills.stages.drop import check_release, drop
from executive.skills.stages.grasp import grasp
from executive.skills.stages.home import HOME, return_home
from executive.skills.stages.transport import BIN_LANE_M, Dropped, bin_for, transport
from executive.skills.stages.verify import LIFT_CHECK_M, LOST_GRIP_M, verify_lift
from executive.world.catalogue.objects import by_id
from executive.world.layout import BIN_HEIGHT_M, BIN_INNER_M
from executive.world.simulated_robot import SimulatedRobot
from executive.world.world import World

OBJECT = "screw_box_1"  # a lidded box 80 x 50 x 35 mm, class box
AT = np.array([0.7, 0.0])


def _held_box(seed=0):
    """A nominal world with the screw box gripped across its 50 mm side at 20 mm up."""
    world = World(seed=seed)
    body = world.add_object(by_id(OBJECT), *AT, 0.0)
    world.settle(0.5)
    robot = SimulatedRobot(world)
    robot.move_joints(control.LOOK)
    control.align_cylinder(robot, AT)
    width = grasp(robot, GraspCandidate(GraspPose(*AT, 0.02, np.pi / 2), 0.08, 1.0, "test"))
    assert world.truth.held_objects() == [body]
    return world, robot, body, width


def _true_base_pose(world):
    T = world.truth.base_transform()
    return np.array([T[0, 3], T[1, 3], np.arctan2(T[1, 0], T[0, 0])])


def _release_check(robot, bin_xy):
    """Return the release check's failure kind, or None when it passed."""
    try:
        check_release(robot, bin_xy, np.random.default_rng(0))
    except SkillFailure as failure:
        return failure.kind
    return None


@pytest.fixture(scope="module")
def chain():
    """Verify, transport, drop and return in turn on one held box; what the robot reported
    and what was true after each."""
    world, robot, body, width = _held_box()
    seen = {"grasp_width": width, "rest_z": world.truth.object_position(body)[2]}
    with world:
        seen["verify_width"] = verify_lift(robot, width)
        seen["verify_reading"] = robot.gripper_width()
        seen["verify_held"] = world.truth.held_objects()
        seen["verify_z"] = world.truth.object_position(body)[2]
        seen["bin_xy"] = bin_for(world.truth.spec(body).cls, bin_centres())
        seen["transport_width"] = transport(robot, seen["bin_xy"], width)
        seen["transport_held"] = world.truth.held_objects()
        seen["transport_at"] = world.truth.object_position(body)
        seen["drop_width"] = drop(robot)
        world.settle(1.0)
        seen["drop_held"] = world.truth.held_objects()
        seen["drop_bin"] = world.truth.bin_of(body)
        seen["release_check"] = _release_check(robot, seen["bin_xy"])
        beside = world.add_object(by_id("hinge_1"), seen["bin_xy"][0] + 0.05,
                                  seen["bin_xy"][1] + 0.24, 0.3)
        world.settle(0.5)
        seen["release_check_beside"] = _release_check(robot, seen["bin_xy"])
        world.remove_object(beside)
        return_home(robot)
        seen["home_truth"] = _true_base_pose(world)
        seen["home_estimate"] = np.array(robot.base_pose())
        seen["final_bin"] = world.truth.bin_of(body)
        yield body, seen


def test_verify_lift_returns_the_jaw_width_and_the_object_is_still_held_30_cm_up(chain):
    body, seen = chain
    assert seen["verify_width"] == seen["verify_reading"]
    assert abs(seen["verify_width"] - seen["grasp_width"]) < LOST_GRIP_M
    assert seen["verify_width"] == pytest.approx(0.050, abs=0.003)  # the box's 50 mm side
    assert seen["verify_held"] == [body]
    assert seen["verify_z"] - seen["rest_z"] == pytest.approx(LIFT_CHECK_M, abs=0.02)


def test_transport_carries_the_object_over_the_bin_of_its_class_still_held(chain):
    body, seen = chain
    assert tuple(seen["bin_xy"]) == bin_centres()["box"]
    assert seen["transport_held"] == [body]
    assert abs(seen["transport_width"] - seen["grasp_width"]) < LOST_GRIP_M
    x, y, z = seen["transport_at"]
    offset = np.abs(np.array([x, y]) - seen["bin_xy"])
    assert np.all(offset < BIN_INNER_M / 2 - 0.04)  # over the bin, the box clear of its walls
    assert z > BIN_HEIGHT_M + 0.1  # carried high over the rim


def test_drop_opens_the_jaws_and_leaves_the_object_in_the_bin(chain):
    body, seen = chain
    assert seen["drop_width"] > MAX_THROW_M - 0.01
    assert seen["drop_held"] == []
    assert seen["drop_bin"] is not None and seen["drop_bin"].cls == "box"


def test_the_release_check_passes_an_object_in_its_bin_and_fails_one_beside_it(chain):
    _, seen = chain
    assert seen["release_check"] is None
    assert seen["release_check_beside"] == "drop.outside_bin"


def test_return_brings_the_base_home_with_the_tracker_estimate_close_to_the_truth(chain):
    body, seen = chain
    truth, estimate = seen["home_truth"], seen["home_estimate"]
    assert np.hypot(*(truth[:2] - HOME[:2])) < 0.03
    assert abs(truth[2] - HOME[2]) < 0.03
    assert np.hypot(*(estimate[:2] - truth[:2])) < 0.02
    assert abs(estimate[2] - truth[2]) < 0.02
    assert seen["final_bin"] is not None and seen["final_bin"].cls == "box"  # left in the bin


def test_verify_lift_raises_grasp_slip_when_the_object_slides_out_on_the_lift():
    world, robot, body, width = _held_box()
    with world:
        world.faults.arm("slip")
        with pytest.raises(SkillFailure) as failure:
            verify_lift(robot, width)
        assert failure.value.kind == "grasp.slip"
        assert world.faults.fired == ["slip"]
        assert world.truth.held_objects() == []
        assert robot.gripper_width() < width - LOST_GRIP_M
        assert world.truth.object_position(body)[2] < 0.05  # back on the floor


def test_transport_raises_transport_drop_when_the_object_falls_on_the_way():
    world, robot, body, width = _held_box()
    with world:
        world.faults.arm("drop")
        with pytest.raises(SkillFailure) as failure:
            transport(robot, bin_for("box", bin_centres()), width)
        assert failure.value.kind == "transport.drop"
        assert world.faults.fired == ["drop"]
        world.settle(1.0)
        assert world.truth.held_objects() == []
        assert world.truth.bin_of(body) is None  # it fell short of the bin


def test_transport_halts_the_base_where_the_object_falls_and_says_where_it_lies():
    world, robot, body, width = _held_box()
    bin_xy = bin_for("box", bin_centres())
    with world:
        world.faults.arm("drop")
        with pytest.raises(Dropped) as failure:
            transport(robot, bin_xy, width)
        world.settle(1.0)
        landed = world.truth.object_position(body)[:2]
        assert np.hypot(*(failure.value.fell_at_xy - landed)) < 0.12
        # The base stopped on the fall, early in its turn towards the lane (2.7 rad).
        lane = bin_xy + np.array([BIN_LANE_M, 0.0])
        x, y, yaw = _true_base_pose(world)
        assert abs(np.arctan2(lane[1] - y, lane[0] - x) - yaw) > 1.5
        # ... and the robot knows where it stopped: the believed pose is the true one.
        assert np.allclose(robot.base_pose()[:2], _true_base_pose(world)[:2], atol=0.02)
