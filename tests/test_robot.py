"""The HSR model: joint limits, the gripper's throw, kinematics the controllers rely on."""

import numpy as np
import pytest
from finger_spy import finger_force_scales

from executive.robot.errors import MotionTimeout
from executive.robot.hsr import ARM_JOINTS, GRIP_FORCE_N, JOINT_LIMITS, MAX_THROW_M
from executive.skills.control import CONTROLLERS, CYLINDER_POSTURE, LOOK, GraspPose
from executive.skills.failures import SkillFailure
from executive.skills.stages.grasp import LIGHT_GRIP_FORCE_N, SMALL_PART_M, grip_force_for
from executive.world.gripper import FINGER_RATED_N
from executive.world.hsr_model import hard_limits
from executive.world.simulated_robot import SimulatedRobot


def test_gripper_opens_to_its_135_mm_throw_and_closes(world):
    assert world.command_gripper(0.2) == pytest.approx(MAX_THROW_M, abs=1.5e-3)
    assert world.command_gripper(0.0) < 2e-3


def test_commands_beyond_a_limit_stop_at_the_software_limit(world):
    world.move_joints({"arm_lift": 5.0, "arm_flex": -5.0})
    q = world.robot.positions()
    assert q["arm_lift"] == pytest.approx(JOINT_LIMITS["arm_lift"][1], abs=2e-3)
    assert q["arm_flex"] == pytest.approx(JOINT_LIMITS["arm_flex"][0], abs=2e-3)


def test_a_joint_pushed_past_its_software_limit_stops_at_its_hard_stop(world):
    world.robot.hold({"arm_lift": 5.0})
    world.wait(6.0)
    assert world.robot.position("arm_lift") == pytest.approx(hard_limits("arm_lift")[1], abs=1e-3)
    assert hard_limits("arm_lift")[1] > JOINT_LIMITS["arm_lift"][1]


def test_torso_follows_the_arm_lift_at_half(world):
    world.move_joints({"arm_lift": 0.4})
    assert world.robot.position("torso_lift") == pytest.approx(0.2, abs=2e-3)


def test_the_camera_stands_0_97_m_up_with_the_lift_down(world):
    assert world.camera_transform_model()[2, 3] == pytest.approx(0.97, abs=0.01)


def test_look_posture_puts_the_optical_axis_14_degrees_from_vertical(world):
    world.move_joints(LOOK)
    T = world.camera_transform_model()
    angle = np.degrees(np.arccos(-T[2, 2]))
    assert angle == pytest.approx(14.0, abs=0.1)
    floor_distance = T[2, 3] / np.cos(np.radians(angle))
    assert floor_distance == pytest.approx(0.95, abs=0.06)  # objects ~0.95 m away


def test_cylinder_posture_points_the_hand_straight_down(world):
    world.move_joints({**CYLINDER_POSTURE, "arm_lift": 0.2})
    assert world.truth.tcp_transform()[:3, 2] == pytest.approx([0, 0, -1], abs=1e-2)


@pytest.mark.parametrize("controller", ["ik", "ik_tuned", "cylinder"])
def test_each_controller_reaches_a_target_within_a_millimetre_in_the_nominal_world(
        world, controller):
    target = GraspPose(0.9, -0.2, 0.03, 0.7)
    CONTROLLERS[controller].reach(SimulatedRobot(world), target)
    T = world.truth.tcp_transform()
    assert np.linalg.norm(T[:2, 3] - target.position[:2]) < 1.5e-3
    assert T[2, 3] == pytest.approx(target.z, abs=3e-3)
    jaw_axis = T[:2, 1]
    # The jaws are symmetric: the closing axis must be parallel to theta, either way round.
    assert abs(abs(jaw_axis @ [np.cos(0.7), np.sin(0.7)]) - 1.0) < 2e-4
    q = world.robot.positions()
    for joint in ARM_JOINTS:
        lo, hi = JOINT_LIMITS[joint]
        assert lo - 1e-3 <= q[joint] <= hi + 1e-3


def test_a_blocked_motion_times_out(world):
    world.robot.hold({"arm_lift": 0.6})
    with pytest.raises(MotionTimeout):
        world.move_joints({"arm_lift": 0.6, "arm_flex": -1.0}, timeout_s=0.2)


def test_a_grasp_closes_with_the_grip_force_it_asks_for(world):
    scales = finger_force_scales(world)
    SimulatedRobot(world).command_gripper(0.0, grip_force_n=LIGHT_GRIP_FORCE_N)
    assert scales and all(s == pytest.approx(LIGHT_GRIP_FORCE_N / FINGER_RATED_N)
                          for s in scales)


def test_small_parts_get_the_light_grip_and_the_rest_the_full_one():
    assert grip_force_for(0.0) == grip_force_for(SMALL_PART_M) == LIGHT_GRIP_FORCE_N
    assert grip_force_for(SMALL_PART_M + 0.001) == grip_force_for(0.3) == GRIP_FORCE_N
    assert LIGHT_GRIP_FORCE_N < GRIP_FORCE_N <= FINGER_RATED_N


def test_a_whole_body_solution_that_misses_the_pose_is_an_ik_failure(world):
    with pytest.raises(SkillFailure) as failure:
        CONTROLLERS["ik_tuned"].reach(SimulatedRobot(world), GraspPose(0.8, 0.0, 2.5, 0.0))
    assert failure.value.kind == "control.ik_fail"


def test_the_cylinder_controller_refuses_a_raised_reach(world):
    with pytest.raises(ValueError, match="whole-body"):
        CONTROLLERS["cylinder"].reach(SimulatedRobot(world), GraspPose(0.8, 0.0, 0.1, 0.0),
                                      raised_m=0.1)
