"""Reality effects: each acts through its hook, with the statistics its docstring promises."""

import numpy as np
import pytest

from executive.robot.camera import XTION
from executive.skills.control import LOOK
from executive.world.catalogue.objects import by_id
from executive.world.effects import (
    ArmHeightError,
    BaseMotionError,
    DepthNoise,
    FrictionScale,
    JawArc,
    JointError,
    ObjectPhysics,
)
from executive.world.reality import Reality
from executive.world.world import World


def test_depth_noise_grows_from_2_mm_at_the_centre_to_10_mm_at_the_corners():
    effect = DepthNoise()
    flat = np.full((XTION.height, XTION.width), 0.95)
    rng = np.random.default_rng(0)
    frames = np.stack([effect.on_depth(flat, XTION, rng) for _ in range(200)])
    sigma = frames.std(axis=0) * 1e3
    assert sigma[238:252, 313:327].mean() == pytest.approx(2.0, abs=0.2)
    assert sigma[:6, :6].mean() == pytest.approx(10.0, rel=0.1)


def test_depth_noise_grows_by_4_mm_per_metre():
    effect = DepthNoise()
    near, far = np.full((8, 8), 0.95), np.full((8, 8), 1.95)
    k = XTION.scaled(8 / 640)
    assert (effect.sigma_m(far, k) - effect.sigma_m(near, k)).mean() == pytest.approx(4e-3)


def test_depth_noise_leaves_missing_depth_missing():
    depth = np.zeros((4, 4))
    assert not DepthNoise().on_depth(depth, XTION.scaled(4 / 640),
                                     np.random.default_rng(0)).any()


def test_base_motion_error_grows_with_the_distance_driven():
    effect, rng = BaseMotionError(), np.random.default_rng(1)

    def spread(delta):
        return np.std([effect.on_base_motion(np.array(delta), rng)[:2] - delta[:2]
                       for _ in range(2000)])

    assert spread([1.0, 0.0, 0.0]) > 3 * spread([0.05, 0.0, 0.0])
    assert np.array_equal(effect.on_base_motion(np.zeros(3), rng), np.zeros(3))


def test_odometry_reports_the_command_while_the_base_goes_elsewhere():
    with World(seed=3, reality=Reality([BaseMotionError(per_metre=0.05)])) as world:
        world.move_base((1.0, 0.0, 0.0))
        believed, true = world.tracker.pose, world.robot.base_pose()
    assert believed[:2] == pytest.approx([1.0, 0.0], abs=1e-5)
    assert np.linalg.norm(true[:2] - believed[:2]) > 1e-3


def test_encoders_report_the_commanded_joint_while_the_joint_settles_off_it():
    with World(seed=2, reality=Reality([JointError(sigma_deg=0.5), ArmHeightError()])) as world:
        world.move_joints({"arm_lift": 0.3, "arm_flex": -1.0})
        measured, true = world.measured_joints(), world.robot.positions()
    assert measured["arm_flex"] == pytest.approx(-1.0, abs=2e-3)
    assert measured["arm_lift"] == pytest.approx(0.3, abs=2e-3)
    assert abs(true["arm_flex"] - measured["arm_flex"]) > 1e-4
    assert abs(true["arm_lift"] - measured["arm_lift"]) > 1e-3


def test_jaw_arc_raises_the_finger_tips_away_from_the_neutral_width():
    heights = {}
    for name, reality in (("straight", Reality()), ("arc", Reality([JawArc()]))):
        with World(seed=0, reality=reality) as world:
            world.move_joints({"arm_lift": 0.3, "arm_flex": -np.pi / 2, "arm_roll": 0.0,
                               "wrist_flex": -np.pi / 2})
            for width in (0.07, 0.135):
                world.command_gripper(width)
                world.wait(0.5)
                heights[name, width] = world.robot.link_transform("finger_l_link")[2, 3]
    assert heights["arc", 0.07] == pytest.approx(heights["straight", 0.07], abs=5e-4)
    rise = heights["arc", 0.135] - heights["straight", 0.135]
    radius, offset = 0.1, 0.0675 - 0.035
    assert rise == pytest.approx(radius - np.sqrt(radius**2 - offset**2), abs=1e-3)


def test_friction_scale_changes_the_spawned_objects_friction():
    physics = FrictionScale(scale=0.5).on_object(ObjectPhysics(0.1, 0.8), np.random.default_rng())
    assert physics.friction == pytest.approx(0.4)
    with World(seed=0, reality=Reality([FrictionScale(scale=0.5)])) as world:
        body = world.add_object(by_id("battery_box_1"), 0.8, 0.0)
        assert world.truth.physics(body).friction == pytest.approx(
            0.5 * by_id("battery_box_1").friction)


def test_an_unknown_effect_parameter_is_refused():
    with pytest.raises(ValueError, match="unknown parameters"):
        DepthNoise(sigma_centre_mm=2.0)


def test_the_same_seed_gives_the_same_noisy_frame():
    frames = []
    for _ in range(2):
        with World(seed=5, reality=Reality([DepthNoise()])) as world:
            world.move_joints(LOOK)
            frames.append(world.capture().depth_m)
    assert np.array_equal(frames[0], frames[1])
