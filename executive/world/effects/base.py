"""The reality-effect interface.

An effect is a small class whose hooks the world calls at fixed points: when it renders a frame,
executes a joint command, drives the base along its path, commands the jaws, spawns an object
or times a command. Every hook defaults to "no change", so an effect overrides only the hooks it
acts through. Effects compose: the world passes each hook's output to the next effect in the
reality file's order.

Every effect draws from random streams of its own, one per kind of hook, derived from the
world's seed and the effect's name and rank among effects of that name (``Reality.reset``):
adding, removing or reordering other effects leaves its draws as they were, so a simulation
and a "real" reality that differ by one effect share the rest of their noise.

Writing one outside the package::

    class Glare(Effect):
        name = "glare"
        prior = {"gain": (1.0, 2.0)}
        source = "what it models and where its prior range comes from"

        def on_rgb(self, rgb, rng):
            return np.clip(rgb * self.params["gain"], 0, 255).astype(np.uint8)

and name it in a reality file as ``type: mypackage.effects:Glare``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import ClassVar

import numpy as np
from scipy.spatial.transform import Rotation

from ...robot.camera import Intrinsics

FINGER_PAD_FRICTION = 1.5
"""The rubber finger pads' friction coefficient, as the nominal world grips."""


@dataclass(frozen=True)
class ObjectPhysics:
    """The physical properties the world gives a spawned object."""

    mass_kg: float
    friction: float
    com_offset_m: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def with_(self, **changes: object) -> ObjectPhysics:
        """Return a copy with ``changes`` applied."""
        return replace(self, **changes)


@dataclass(frozen=True)
class JointCommand:
    """A command to the arm, head and torso joints, as ``on_joint_command`` sees it.

    ``settle`` is where every arm, head and torso joint would settle without this effect: the
    joints named by the command (``commanded``, in the command's order: effects draw a number
    per joint in turn) at their command, after earlier effects, the
    others where they settled last time. ``posture`` is every joint's latest command (the ones
    not in this command keep their last), within the joints' software limits; ``measured`` is
    where the joints really are as the command is given; ``payload_kg`` the mass held in the
    jaws.
    """

    settle: Mapping[str, float]
    commanded: tuple[str, ...]
    posture: Mapping[str, float]
    measured: Mapping[str, float]
    payload_kg: float
    time_s: float


@dataclass(frozen=True)
class BaseStep:
    """One control period of a base motion, as ``on_base_step`` sees it.

    ``increment`` is the displacement (dx, dy, dyaw) the trajectory commands over this period,
    in the base frame; ``velocity`` the same divided by ``dt_s``; ``travelled_m`` the path
    length commanded before this period; ``move`` the whole motion (dx, dy, dyaw) commanded.
    """

    increment: np.ndarray
    velocity: np.ndarray
    travelled_m: float
    move: np.ndarray
    dt_s: float


@dataclass(frozen=True)
class HeadState:
    """The head as ``on_camera`` sees it: the true ``joints`` (``head_pan``, ``head_tilt``,
    ``torso_lift``) and ``T_world_tilt``, the frame of the tilt joint, which turns about its
    ``tilt_axis`` (a unit vector in that frame)."""

    joints: Mapping[str, float]
    T_world_tilt: np.ndarray
    tilt_axis: np.ndarray

    def tilted(self, T_world_camera: np.ndarray, angle_rad: float) -> np.ndarray:
        """Return the camera pose ``T_world_camera`` turned by a further ``angle_rad`` of head
        tilt, about the real tilt axis (a positive angle tilts the head the way the joint's
        positive direction does)."""
        R = np.eye(4)
        R[:3, :3] = Rotation.from_rotvec(angle_rad * self.tilt_axis).as_matrix()
        return self.T_world_tilt @ R @ np.linalg.inv(self.T_world_tilt) @ T_world_camera


@dataclass(frozen=True)
class GripperCommand:
    """A command to the jaws, as ``on_gripper`` sees it and returns it.

    ``width_m`` is the opening the jaws are driven to and ``closing`` whether they are closing
    on a grasp; ``payload_kg`` is the mass held as the command is given. The rest is what an
    effect may change: ``delay_s`` before the jaws start to move, ``speed_scale`` on their
    speed, ``force_scale`` on their force, and ``pad_friction``, the finger pads' friction
    coefficient while they grip.
    """

    width_m: float
    closing: bool
    payload_kg: float
    delay_s: float = 0.0
    speed_scale: float = 1.0
    force_scale: float = 1.0
    pad_friction: float = FINGER_PAD_FRICTION

    def with_(self, **changes: object) -> GripperCommand:
        """Return a copy with ``changes`` applied."""
        return replace(self, **changes)


COMMANDS = ("joints", "base", "gripper")
"""The kinds of command ``command_latency_s`` is asked about."""


class Effect:
    """Base class of reality effects.

    Subclasses set ``name`` (how reality files refer to it), ``prior`` (each parameter's
    plausible range; the parameter's default is the first number unless ``defaults`` says
    otherwise) and ``source`` (what the effect models and where the range comes from).

    The hooks below the first three come in pairs where the interface grew: the wider hook
    (``on_joint_command``, ``on_camera``, ``command_latency_s``) calls the narrow one
    (``on_joint_targets``, ``on_camera_pose``, ``latency_s``) by default, so an effect written
    against the narrow hook works unchanged.
    """

    name: ClassVar[str] = ""
    prior: ClassVar[dict[str, tuple[float, float]]] = {}
    defaults: ClassVar[dict[str, float]] = {}
    source: ClassVar[str] = ""

    def __init__(self, **params: float) -> None:
        unknown = set(params) - set(self.prior)
        if unknown:
            raise ValueError(f"unknown parameters {sorted(unknown)}; expected {sorted(self.prior)}")
        self.params = {k: float(self.defaults.get(k, lo)) for k, (lo, _) in self.prior.items()}
        self.params.update({k: float(v) for k, v in params.items()})

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v:g}" for k, v in self.params.items())
        return f"{type(self).__name__}({args})"

    def reset(self, rng: np.random.Generator) -> None:
        """Draw whatever stays fixed for one episode (a calibration offset, say)."""

    # -- the camera ---------------------------------------------------------------------------

    def on_depth(self, depth_m: np.ndarray, k: Intrinsics, rng: np.random.Generator) -> np.ndarray:
        """Return the depth image the sensor reports for the rendered ``depth_m``."""
        return depth_m

    def on_rgb(self, rgb: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Return the colour image the sensor reports for the rendered ``rgb``."""
        return rgb

    def light_direction(self, direction: np.ndarray) -> np.ndarray:
        """Return the direction of the scene's light."""
        return direction

    def on_camera(self, T_world_camera: np.ndarray, head: HeadState) -> np.ndarray:
        """Return where the camera really is, given where the robot's kinematics put it and
        the head's true state. It takes no random stream: it is also asked for the truth, and
        asking must not change what happens; draw per-episode values in ``reset``."""
        return self.on_camera_pose(T_world_camera)

    def on_camera_pose(self, T_world_camera: np.ndarray) -> np.ndarray:
        """Return where the camera really is, given where the robot's kinematics put it."""
        return T_world_camera

    # -- motion -------------------------------------------------------------------------------

    def on_base_motion(self, delta: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Return the base displacement (dx, dy, dyaw, base frame) executed for ``delta``: once
        per commanded move, before the base sets off."""
        return delta

    def on_base_step(self, step: BaseStep, rng: np.random.Generator) -> np.ndarray:
        """Return the displacement (dx, dy, dyaw, base frame) the base really makes over one
        control period of its path, for the ``step.increment`` commanded."""
        return step.increment

    def on_joint_command(self, command: JointCommand,
                         rng: np.random.Generator) -> dict[str, float]:
        """Return where the joints settle: ``command.settle`` with any joint changed, the
        commanded ones or not. A joint may settle beyond its software limit (up to its hard
        stop): a sag at the lift's lower end stays. The encoders keep reporting the command."""
        named = {j: command.settle[j] for j in command.commanded}
        return {**command.settle, **self.on_joint_targets(named, rng)}

    def on_joint_targets(self, targets: dict[str, float],
                         rng: np.random.Generator) -> dict[str, float]:
        """Return the joint positions reached when ``targets`` (the commanded joints alone) are
        commanded."""
        return targets

    def command_latency_s(self, command: str, rng: np.random.Generator) -> float:
        """Return the extra seconds before a ``command`` (one of COMMANDS) starts to act."""
        return self.latency_s(rng)

    def latency_s(self, rng: np.random.Generator) -> float:
        """Return the extra seconds before any command starts to act."""
        return 0.0

    # -- the jaws and the objects -------------------------------------------------------------

    def on_gripper(self, command: GripperCommand, rng: np.random.Generator) -> GripperCommand:
        """Return the jaw command as the hand really executes it (late, slow, weak, slippery)."""
        return command

    def jaw_arc_radius_m(self) -> float | None:
        """Return the radius of the arc the finger tips follow, or None for straight jaws."""
        return None

    def on_object(self, physics: ObjectPhysics, rng: np.random.Generator) -> ObjectPhysics:
        """Return the physical properties a spawned object really has."""
        return physics
