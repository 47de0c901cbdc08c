"""The effect hooks reach what real-robot effects act through: the whole posture and the payload
of a joint command, the head's joints, the base's path step by step, the jaws, each command's
own latency, and a random stream of each effect's own."""

import numpy as np
import pybullet as p
import pytest
from finger_spy import finger_force_scales

from executive.robot.camera import XTION
from executive.robot.hsr import GRIP_FORCE_N, JOINT_LIMITS
from executive.world.catalogue.objects import by_id
from executive.world.effects import (
    ArmSag,
    DepthNoise,
    Effect,
    GripForce,
    HeadTiltBias,
    JawDelay,
    JointCommand,
    JointError,
    Latency,
    ObjectMass,
    PadWear,
    WheelSlip,
)
from executive.world.effects.base import FINGER_PAD_FRICTION
from executive.world.gripper import FINGER_RATED_N
from executive.world.reality import Reality
from executive.world.world import World


class RecordingCommands(Effect):
    """A test double: keeps every joint command it is shown, changes nothing."""

    name = "recording_commands"

    def reset(self, rng):
        self.seen = []

    def on_joint_command(self, command, rng):
        self.seen.append(command)
        return dict(command.settle)


class FlexDroopOnLift(Effect):
    """A test effect: whenever the lift moves, the flex joint droops 0.02 rad below its command,
    commanded or not."""

    name = "flex_droop_on_lift"

    def on_joint_command(self, command, rng):
        if "arm_lift" not in command.commanded:
            return dict(command.settle)
        return {**command.settle, "arm_flex": command.posture["arm_flex"] - 0.02}


class LiftSag(Effect):
    """A test effect: the lift settles 5 mm below every command."""

    name = "lift_sag"

    def on_joint_command(self, command, rng):
        return {**command.settle, "arm_lift": command.settle["arm_lift"] - 0.005}


class SlowGripperOnly(Effect):
    """A test effect: half a second of latency on jaw commands, none on the others."""

    name = "slow_gripper_only"

    def command_latency_s(self, command, rng):
        return 0.5 if command == "gripper" else 0.0


def _command(settle, commanded, posture, payload_kg):
    return JointCommand(settle=settle, commanded=tuple(commanded), posture=posture,
                        measured=posture, payload_kg=payload_kg, time_s=0.0)


def test_depth_noise_nearer_than_the_reference_distance_is_the_radial_term_alone():
    effect, k = DepthNoise(), XTION.scaled(8 / 640)
    near, at = np.full((8, 8), 0.5), np.full((8, 8), 0.95)
    assert np.array_equal(effect.sigma_m(near, k), effect.sigma_m(at, k))


def test_an_effects_draws_do_not_move_when_another_effect_is_added_before_it():
    flat = np.full((6, 8), 0.9)
    k = XTION.scaled(8 / 640)
    frames = []
    for effects in ([DepthNoise()], [JointError(), DepthNoise()], [DepthNoise(), Latency()]):
        reality = Reality(effects)
        reality.reset(4)
        reality.joint_command(_command({"arm_flex": -1.0}, {"arm_flex"}, {"arm_flex": -1.0}, 0))
        reality.latency_s("joints")
        frames.append(reality.depth(flat, k))
    assert np.array_equal(frames[0], frames[1])
    assert np.array_equal(frames[0], frames[2])


def test_two_effects_of_one_kind_draw_from_different_streams():
    reality = Reality([DepthNoise(), DepthNoise()])
    reality.reset(0)
    flat, k = np.full((4, 4), 0.9), XTION.scaled(4 / 640)
    first, second = (e.on_depth(flat, k, s["depth"])
                     for e, s in zip(reality.effects, reality._streams, strict=True))
    assert not np.array_equal(first, second)


def test_spawned_objects_are_drawn_alike_whatever_other_effects_draw():
    masses = []
    for effects in ([ObjectMass()], [JointError(), ObjectMass()]):
        with World(seed=9, reality=Reality(effects)) as world:
            world.move_joints({"arm_flex": -0.5})
            world.add_object(by_id("battery_box_1"), 0.8, 0.0)
            masses.append([o.physics.mass_kg for o in world.objects.values()])
    assert masses[0] == masses[1]


def test_a_joint_command_shows_the_whole_posture_and_which_joints_were_named():
    recorder = RecordingCommands()
    with World(seed=0, reality=Reality([recorder])) as world:
        world.move_joints({"arm_flex": -1.2})
        world.move_joints({"arm_lift": 0.2})
    last = recorder.seen[-1]
    assert last.commanded == ("arm_lift", "torso_lift")
    assert last.posture["arm_flex"] == pytest.approx(-1.2)
    assert last.settle["arm_flex"] == pytest.approx(-1.2)
    assert last.payload_kg == 0.0


def test_a_joint_moved_without_a_command_keeps_its_encoder_on_the_command():
    with World(seed=0, reality=Reality([FlexDroopOnLift()])) as world:
        world.move_joints({"arm_flex": -1.0})
        world.move_joints({"arm_lift": 0.2})
        world.move_joints({"arm_lift": 0.3})
        true, measured = world.robot.position("arm_flex"), world.measured_joints()["arm_flex"]
    assert measured == pytest.approx(-1.0, abs=2e-3)
    assert true == pytest.approx(-1.02, abs=2e-3)


def test_a_sag_at_the_lifts_lower_end_is_not_clipped_away():
    assert JOINT_LIMITS["arm_lift"][0] == 0.0
    with World(seed=0, reality=Reality([LiftSag()])) as world:
        world.move_joints({"arm_lift": 0.0})
        true, measured = world.robot.position("arm_lift"), world.measured_joints()["arm_lift"]
    assert true == pytest.approx(-0.005, abs=1e-3)
    assert measured == pytest.approx(0.0, abs=1e-3)


def test_arm_sag_grows_with_payload_and_reach_and_does_not_pile_up():
    sag = ArmSag(per_kg_mm=10.0)
    sag.reset(np.random.default_rng(0))
    posture = {"arm_lift": 0.3, "arm_flex": -np.pi / 2}
    lifted = sag.on_joint_command(_command(dict(posture), {"arm_lift"}, posture, 0.5), None)
    assert lifted["arm_lift"] == pytest.approx(0.3 - 0.005)
    again = sag.on_joint_command(_command(lifted, {"arm_flex"}, posture, 0.5), None)
    assert again["arm_lift"] == pytest.approx(0.3 - 0.005)
    upright = {"arm_lift": 0.3, "arm_flex": 0.0}
    assert sag.on_joint_command(_command(dict(upright), {"arm_lift"}, upright, 0.5),
                                None)["arm_lift"] == pytest.approx(0.3)


def test_head_tilt_bias_turns_the_camera_about_the_real_tilt_axis():
    with World(seed=0, reality=Reality([HeadTiltBias(bias_deg=1.0)])) as world:
        world.move_joints({"head_tilt": -0.5})
        biased = world.truth.camera_pose()
    candidates = []
    for tilt in (-0.5 - np.deg2rad(1.0), -0.5 + np.deg2rad(1.0)):
        with World(seed=0) as world:
            world.move_joints({"head_tilt": tilt})
            candidates.append(world.truth.camera_pose())
    assert min(np.abs(T - biased).max() for T in candidates) < 2e-4
    assert np.abs(candidates[0] - candidates[1]).max() > 1e-3


def test_wheel_slip_loses_more_of_a_fast_long_move_than_of_a_slow_short_one():
    lost = {}
    for distance in (0.1, 1.5):
        with World(seed=0, reality=Reality([WheelSlip(loss_per_mps=0.3)])) as world:
            world.move_base((distance, 0.0, 0.0))
            lost[distance] = 1 - world.robot.base_pose()[0] / distance
            assert world.tracker.pose[0] == pytest.approx(distance, abs=1e-4)
    assert lost[0.1] > 0
    assert lost[1.5] > 1.5 * lost[0.1]


def test_late_slow_jaws_take_longer_to_close():
    took = {}
    for name, effects in (("nominal", []), ("late", [JawDelay(delay_s=0.5, jitter_s=0.0,
                                                               speed_scale=0.5)])):
        with World(seed=0, reality=Reality(effects)) as world:
            world.command_gripper(0.12)
            start = world.time_s
            world.command_gripper(0.0)
            took[name] = world.time_s - start
    assert took["late"] > took["nominal"] + 0.5


def test_grip_force_and_pad_wear_reach_the_fingers():
    effects = [GripForce(scale=0.5), PadWear(scale=0.4)]
    with World(seed=0, reality=Reality(effects)) as world:
        scales = finger_force_scales(world)
        world.command_gripper(0.0)
        link = world.robot.links["finger_l_link"]
        friction = p.getDynamicsInfo(world.robot.body, link, physicsClientId=world.client)[1]
    assert friction == pytest.approx(0.4 * FINGER_PAD_FRICTION)
    assert scales and all(s == pytest.approx(0.5 * GRIP_FORCE_N / FINGER_RATED_N) for s in scales)


def test_a_latency_can_hold_up_one_kind_of_command_alone():
    with World(seed=0, reality=Reality([SlowGripperOnly()])) as world, World(seed=0) as plain:
        times = []
        for w in (world, plain):
            w.move_joints({"arm_lift": 0.1})
            after_joints = w.time_s
            w.command_gripper(0.1)
            times.append((after_joints, w.time_s - after_joints))
    assert times[0][0] == pytest.approx(times[1][0])
    assert times[0][1] == pytest.approx(times[1][1] + 0.5, abs=0.05)


def _documented_effects() -> list[type[Effect]]:
    """Return the effect classes of docs/effects.md's examples, run as its reader would."""
    from pathlib import Path
    text = (Path(__file__).resolve().parent.parent / "docs" / "effects.md").read_text()
    found: list[type[Effect]] = []
    for block in text.split("```python")[1:]:
        scope = {"np": np, "Effect": Effect}
        exec(block.split("```")[0], scope)  # noqa: S102 - the docs' own examples
        found += [v for v in scope.values()
                  if isinstance(v, type) and issubclass(v, Effect) and v is not Effect]
    return found


def test_every_example_in_the_effects_docs_runs_in_a_world():
    documented = _documented_effects()
    assert len(documented) >= 7
    effects = [cls(**{k: hi for k, (_, hi) in cls.prior.items()}) for cls in documented]
    with World(seed=1, reality=Reality(effects)) as world:
        world.move_joints({"arm_lift": 0.1, "head_tilt": -0.6})
        world.move_base((0.3, 0.0, 0.1))
        world.command_gripper(0.1)
        frame = world.capture()
    assert frame.depth_m.shape == (XTION.height, XTION.width)


DRAWS_SCRIPT = """
from executive.world.reality import load_reality, reality_path
from executive.world.world import World
with World(seed=4, reality=load_reality(reality_path("workshop"))) as world:
    world.move_joints({"wrist_roll": 0.3, "arm_flex": -1.0, "arm_roll": 0.2, "arm_lift": 0.2})
    world.move_base((0.2, 0.1, 0.1))
    print(repr(sorted(world.robot.positions().items())))
"""


def test_the_same_seed_gives_the_same_motion_in_processes_with_different_hash_seeds():
    import os
    import subprocess
    import sys
    outputs = []
    for hash_seed in ("1", "2"):
        done = subprocess.run([sys.executable, "-c", DRAWS_SCRIPT], capture_output=True,
                              text=True, check=True,
                              env={**os.environ, "PYTHONHASHSEED": hash_seed})
        outputs.append(done.stdout.splitlines()[-1])
    assert outputs[0] == outputs[1]
