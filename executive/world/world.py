"""The simulated world: physics, the robot, the workspace, objects and the reality in force.

The World holds the truth (where things really are, which effects act). Skills never see it:
they get a RobotInterface (``interface.py``) that offers only what a real HSR observes.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pybullet as p

from ..geometry import compose_planar, planar
from ..robot.camera import XTION, Intrinsics
from ..robot.errors import DeadlineExceeded, MotionTimeout
from ..robot.hsr import ARC_JOINTS, BASE_JOINTS, FINGER_JOINTS, JOINT_LIMITS
from ..robot.tracker import BaseTracker
from . import objects as catalogue
from .camera import Frame, render
from .effects import ObjectPhysics
from .faults import BASE_ERROR_M, MISS_RAISE_M, SLIPPERY_FRICTION, STALL_S, WorldFaults
from .layout import Bin, build_bins, build_floor
from .reality import NOMINAL, Reality
from .robot import MAX_ACCELERATION, MAX_VELOCITY, Robot

TIME_STEP_S = 1.0 / 240.0
SOLVER_ITERATIONS = 100
"""Fewer let a held object creep out of the jaws (30 cost 0.6 objects a trial over 5 seeds)."""
ARC_UPDATE_STEPS = 4
"""The jaw arc's targets follow the fingers at 60 Hz."""
OPEN_FORCE_SCALE = 5.0
SQUEEZE_M = 0.015
SURFACE_STIFFNESS_N_PER_M = 500.0
SURFACE_PRESS_M = 0.02
"""A surface-following close presses the tips down through a soft spring, 10 N at the start:
it loses under 3 N as the tips' arc lowers the hand by up to 5 mm, and the floor's friction on
the tips stays well under the fingers' 30 N."""
SURFACE_DAMPING = 100.0
"""N s/m: about critical for the ~6 kg the lift carries."""
SURFACE_CLOSING_SCALE = 0.3
"""A surface-following close runs the fingers at 30 mm/s, not 100, and squeezes as slowly: a
light object that the first pad meets then slides along the floor to the other instead of
tipping over (a 2 cm cube, jaws square to it: held 9 of 10 slow closes, 2 of 10 fast)."""
T_LINK_OPTICAL = np.array([[0, 0, 1, 0], [-1, 0, 0, 0], [0, -1, 0, 0], [0, 0, 0, 1.0]])
"""The camera link has x forward and z up; the optical frame has z forward and y down."""


def minimum_jerk(tau: np.ndarray | float) -> np.ndarray | float:
    """Return the minimum-jerk progress s(tau) in [0, 1] for tau in [0, 1]."""
    tau = np.clip(tau, 0.0, 1.0)
    return tau**3 * (10 - 15 * tau + 6 * tau**2)


def trajectory_duration(delta: np.ndarray, v_max: np.ndarray, a_max: np.ndarray) -> float:
    """Return how long a minimum-jerk move of ``delta`` takes within the limits (peak speed
    1.875 delta / T, peak acceleration 5.77 delta / T^2)."""
    d = np.abs(delta)
    return float(max(0.05, np.max(1.875 * d / v_max), np.max(np.sqrt(5.774 * d / a_max))))


@dataclass(frozen=True)
class PlacedObject:
    """An object in the scene: what it is and its pybullet body."""

    spec: catalogue.ObjectSpec
    body: int
    physics: ObjectPhysics


class World:
    """One pybullet client holding the HSR, the workspace, the bins and the objects.

    ``seed`` fixes every random draw (effects, noise); the same seed and the same calls give
    the same outcome bit for bit in DIRECT mode.
    """

    def __init__(self, seed: int = 0, reality: Reality = NOMINAL, *, gui: bool = False,
                 intrinsics: Intrinsics = XTION) -> None:
        self.client = p.connect(p.GUI if gui else p.DIRECT)
        p.setGravity(0, 0, -9.81, physicsClientId=self.client)
        p.setPhysicsEngineParameter(
            fixedTimeStep=TIME_STEP_S, numSolverIterations=SOLVER_ITERATIONS,
            deterministicOverlappingPairs=1, physicsClientId=self.client)
        self.seed = seed
        self.reality = reality
        self.intrinsics = intrinsics
        root = np.random.default_rng(seed)
        effects_rng, self._noise_rng, self._motion_rng, self._object_rng = root.spawn(4)
        reality.reset(effects_rng)
        self.floor = build_floor(self.client)
        self.bins: tuple[Bin, ...] = build_bins(self.client)
        self.robot = Robot(self.client)
        self.objects: dict[int, PlacedObject] = {}
        self.time_s = 0.0
        self.steps = 0
        self.tracker = BaseTracker(self.robot.base_pose(), sigma_xy_m=0.002, sigma_yaw_rad=0.002)
        self._joint_offsets: dict[str, float] = {}
        self._arc_radius = reality.jaw_arc_radius_m()
        self._arc_neutral = reality.jaw_arc_neutral_m()
        self._step_hooks: list[Callable[[World], None]] = []
        self.deadline_s: float | None = None
        self.faults = WorldFaults()
        self._slippery: dict[int, float] = {}
        self._wrist_tare = 0.0

    def close(self) -> None:
        """Disconnect the pybullet client."""
        if p.isConnected(self.client):
            p.disconnect(self.client)

    def __enter__(self) -> World:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- time ---------------------------------------------------------------------------------

    def step(self, n: int = 1) -> None:
        """Advance physics by ``n`` fixed steps.

        Raises DeadlineExceeded when the clock passes ``deadline_s`` (if set).
        """
        for _ in range(n):
            if self.deadline_s is not None and self.time_s > self.deadline_s:
                raise DeadlineExceeded(f"the robot's clock passed {self.deadline_s:.1f} s")
            if self._arc_radius is not None and self.steps % ARC_UPDATE_STEPS == 0:
                self._drive_jaw_arc()
            p.stepSimulation(physicsClientId=self.client)
            self.steps += 1
            self.time_s = self.steps * TIME_STEP_S
            for hook in self._step_hooks:
                hook(self)

    def wait(self, seconds: float) -> None:
        """Advance physics by ``seconds`` of simulated time."""
        self.step(max(0, round(seconds / TIME_STEP_S)))

    def add_step_hook(self, hook: Callable[[World], None]) -> Callable[[], None]:
        """Call ``hook(world)`` after every physics step; return a function that removes it."""
        self._step_hooks.append(hook)
        return lambda: self._step_hooks.remove(hook)

    # -- objects ------------------------------------------------------------------------------

    def add_object(self, spec: catalogue.ObjectSpec, x: float, y: float, yaw: float = 0.0,
                   z: float = 0.0) -> int:
        """Place ``spec`` with its lowest point at height ``z``; return its body id."""
        nominal = ObjectPhysics(spec.mass_kg, spec.friction)
        physics = self.reality.object_physics(nominal, self._object_rng)
        body = catalogue.spawn(self.client, spec, (x, y, z), yaw, mass_kg=physics.mass_kg,
                               friction=physics.friction, com_offset=physics.com_offset_m)
        # Resting objects sleep until touched: a floor of sleeping objects costs nothing a step.
        p.changeDynamics(body, -1, activationState=p.ACTIVATION_STATE_ENABLE_SLEEPING,
                         physicsClientId=self.client)
        self.objects[body] = PlacedObject(spec, body, physics)
        return body

    def set_object_pose(self, body: int, com_position: Sequence[float],
                        orientation: Sequence[float]) -> None:
        """Put an object at rest with its centre of mass at ``com_position`` and the
        quaternion ``orientation`` (x, y, z, w): set-up only, to rebuild a recorded scene."""
        p.resetBasePositionAndOrientation(body, com_position, orientation,
                                          physicsClientId=self.client)
        p.resetBaseVelocity(body, (0, 0, 0), (0, 0, 0), physicsClientId=self.client)

    def remove_object(self, body: int) -> None:
        """Take an object out of the scene."""
        p.removeBody(body, physicsClientId=self.client)
        del self.objects[body]

    def object_position(self, body: int) -> np.ndarray:
        """Return the true position of an object's frame (ground truth, for scoring)."""
        com, orientation = p.getBasePositionAndOrientation(body, physicsClientId=self.client)
        offset = np.asarray(self.objects[body].physics.com_offset_m)
        R = np.array(p.getMatrixFromQuaternion(orientation)).reshape(3, 3)
        return np.asarray(com) - R @ offset

    def object_aabb(self, body: int) -> tuple[np.ndarray, np.ndarray]:
        """Return the true axis-aligned bounds (min, max) of an object."""
        lo, hi = p.getAABB(body, physicsClientId=self.client)
        return np.array(lo), np.array(hi)

    def bin_of(self, body: int) -> Bin | None:
        """Return the bin an object lies in, or None."""
        lo, hi = self.object_aabb(body)
        centre = (lo + hi) / 2
        return next((b for b in self.bins if b.contains(centre)), None)

    def settle(self, seconds: float = 1.0) -> None:
        """Let dropped objects come to rest."""
        self.wait(seconds)

    # -- sensing ------------------------------------------------------------------------------

    def camera_transform_model(self) -> np.ndarray:
        """Return T_world_camera (optical frame) as the robot's kinematics put it."""
        return self.robot.link_transform("head_rgbd_sensor_link") @ T_LINK_OPTICAL

    def capture(self) -> Frame:
        """Render the head camera as the real sensor would report it.

        The frame's ``T_world_camera`` is where the kinematics put the camera; the picture is
        rendered from where the camera really is (after extrinsic error), with the reality's
        image effects applied.
        """
        T_model = self.camera_transform_model()
        T_true = self.reality.camera_pose(T_model)
        light = self.reality.light_direction(np.array([0.4, -0.3, 1.0]))
        if self.faults.take("empty_view"):
            frame = self._render_without_objects(T_true, tuple(light))
        else:
            frame = render(self.client, self.intrinsics, T_true, self.time_s, tuple(light))
        depth = self.reality.depth(frame.depth_m, self.intrinsics, self._noise_rng)
        if self.faults.take("depth_hole"):
            h, w = depth.shape
            depth[h // 4 : 3 * h // 4, w // 4 : 3 * w // 4] = 0.0
        rgb = self.reality.rgb(frame.rgb, self._noise_rng)
        return Frame(rgb, depth, frame.segmentation, self.intrinsics, T_model, self.time_s)

    def _render_without_objects(self, T_world_camera: np.ndarray, light) -> Frame:
        poses = {b: p.getBasePositionAndOrientation(b, physicsClientId=self.client)
                 for b in self.objects}
        for body, (position, orientation) in poses.items():
            p.resetBasePositionAndOrientation(body, (position[0], position[1], -50.0),
                                              orientation, physicsClientId=self.client)
        frame = render(self.client, self.intrinsics, T_world_camera, self.time_s, light)
        for body, (position, orientation) in poses.items():
            p.resetBasePositionAndOrientation(body, position, orientation,
                                              physicsClientId=self.client)
        return frame

    def held_objects(self) -> list[int]:
        """Return the objects touching both fingers (ground truth)."""
        left, right = (self.robot.links[f"finger_{s}_link"] for s in "lr")
        touching = {}
        for link in (left, right):
            for contact in p.getContactPoints(bodyA=self.robot.body, linkIndexA=link,
                                              physicsClientId=self.client):
                touching.setdefault(contact[2], set()).add(link)
        return [b for b, links in touching.items() if len(links) == 2 and b in self.objects]

    def _make_slippery(self) -> None:
        self.robot.anchor_grip(False)
        for body in self.held_objects():
            self._slippery[body] = self.objects[body].physics.friction
            p.changeDynamics(body, -1, lateralFriction=SLIPPERY_FRICTION,
                             physicsClientId=self.client)

    def restore_friction(self) -> None:
        """Give objects made slippery by a fault their friction back."""
        for body, friction in self._slippery.items():
            if body in self.objects:
                p.changeDynamics(body, -1, lateralFriction=friction, physicsClientId=self.client)
        self._slippery.clear()

    def localisation_fix(self, sigma_xy_m: float, sigma_yaw_rad: float) -> np.ndarray:
        """Return a laser localiser's fix of the base pose: the truth plus its noise."""
        noise = self._noise_rng.standard_normal(3) * (sigma_xy_m, sigma_xy_m, sigma_yaw_rad)
        return self.robot.base_pose() + noise

    def measured_joints(self) -> dict[str, float]:
        """Return the joint encoders' readings: true positions less the unseen settling error."""
        q = self.robot.positions()
        return {j: v - self._joint_offsets.get(j, 0.0) for j, v in q.items()}

    def measured_gripper_width(self) -> float:
        """Return the jaw opening the finger encoders report."""
        q = self.measured_joints()
        return q["finger_l"] + q["finger_r"]

    # -- motion -------------------------------------------------------------------------------

    def teleport_base(self, pose: Sequence[float]) -> None:
        """Put the base at ``pose`` (x, y, yaw) at once, and tell the tracker (set-up only)."""
        self.robot.reset(dict(zip(BASE_JOINTS, pose, strict=True)))
        self.tracker.reset(pose)

    def move_joints(self, targets: Mapping[str, float], timeout_s: float = 20.0,
                    tolerance: float = 2e-3, stop_force_n: float | None = None) -> bool:
        """Drive arm, head and torso joints to commanded ``targets`` and wait until they arrive.

        The reality decides where the joints really settle; the encoders report the command.
        With ``stop_force_n`` the motion is guarded: it stops where it is as soon as the wrist
        sensor feels a push on the hand of more than that many newtons (tared at the start).
        Returns True when a contact stopped the motion. Raises MotionTimeout when the joints
        have not arrived after ``timeout_s``.
        """
        self._latency()
        commanded = dict(targets)
        lifting = commanded.get("arm_lift", -1.0) > self.robot.position("arm_lift") + 0.05
        if lifting and self.faults.take("slip"):
            self._make_slippery()
        if "arm_lift" in commanded:
            commanded.setdefault("torso_lift", commanded["arm_lift"] / 2)
        reached = {j: float(np.clip(q, *JOINT_LIMITS[j]))
                   for j, q in self.reality.joint_targets(commanded, self._motion_rng).items()}
        for joint, q in commanded.items():
            self._joint_offsets[joint] = reached[joint] - q
        if stop_force_n is None:
            return self._follow(reached, timeout_s, tolerance)
        self._wrist_tare = self.robot.wrist_force()
        return self._follow(reached, timeout_s, tolerance,
                            lambda: self.contact_force() > stop_force_n)

    def contact_force(self) -> float:
        """Return the push on the hand the wrist sensor feels, relative to its last tare
        (taken at the start of a guarded motion)."""
        return self.robot.wrist_force() - self._wrist_tare

    def move_base(self, delta: Sequence[float], timeout_s: float = 60.0) -> None:
        """Move the base by ``delta`` = (dx, dy, dyaw) in its own frame, as odometry measures it.

        The reality decides how far the base really goes; odometry (and so the tracker)
        records the commanded motion. Raises MotionTimeout when the base does not arrive.
        """
        self._latency()
        delta = np.asarray(delta, dtype=float)
        executed = self.reality.base_motion(delta, self._motion_rng)
        if self.held_objects() and self.faults.take("drop"):
            self._make_slippery()
        if self.faults.take("base_error"):
            executed = executed + np.array([0.0, BASE_ERROR_M, 0.0])
        goal = compose_planar(self.robot.base_pose(), executed)
        current_yaw = self.robot.position("base_yaw")
        goal[2] = current_yaw + (goal[2] - current_yaw + np.pi) % (2 * np.pi) - np.pi
        targets = dict(zip(BASE_JOINTS, goal, strict=True))
        self.tracker.predict(delta)
        self._follow(targets, timeout_s, 1e-4)

    def command_gripper(self, width_m: float, timeout_s: float = 3.0,
                        follow_surface: bool = False) -> float:
        """Drive the jaws towards ``width_m`` (force-limited) until they stop; return the
        measured width. Closing on an object stops the jaws early: that is not an error.

        ``follow_surface`` closes slowly with the finger tips kept on the surface they rest on:
        the arm lift is compliant meanwhile (``_comply_lift``), however the tips rise or fall
        as the jaws close.
        """
        self._latency()
        half = float(np.clip(width_m / 2, 0.0, 0.0675))
        closing_to_grasp = width_m < 0.005
        if closing_to_grasp and self.faults.take("miss"):
            # The hand rises unseen: the lift encoder keeps reading the old command.
            self.move_joints({"arm_lift": self.measured_joints()["arm_lift"] + MISS_RAISE_M})
            self._joint_offsets["arm_lift"] += MISS_RAISE_M
            follow_surface = False  # the fault is a hand that closes high, so keep it there
        self.restore_friction()  # a slip fault spoils one grasp, not the object for good
        self.robot.anchor_grip(closing_to_grasp)
        opening = 2 * half > self.robot.gripper_width()
        # The jaws grip force-limited but open with all the motor has (OPEN_FORCE_SCALE).
        self.robot.hold({"finger_l": half, "finger_r": half},
                        force_scale=OPEN_FORCE_SCALE if opening else 1.0,
                        velocity_scale=SURFACE_CLOSING_SCALE if follow_surface else 1.0)
        last, still = self.robot.gripper_width(), 0
        release = self._comply_lift() if follow_surface else None
        try:
            for _ in range(round(timeout_s / TIME_STEP_S)):
                self.step()
                width = self.robot.gripper_width()
                still = still + 1 if abs(width - last) < 2e-6 else 0
                last = width
                if abs(width - 2 * half) < 1e-3 or still > 24:
                    break
        finally:
            if release is not None:
                release()
        if closing_to_grasp:
            self._squeeze(SURFACE_CLOSING_SCALE if follow_surface else 1.0)
        return self.measured_gripper_width()

    def _comply_lift(self) -> Callable[[], None]:
        """Put the arm lift under impedance control (HSR's compliant mode): a soft spring
        pressing the hand down by about SURFACE_STIFFNESS_N_PER_M x SURFACE_PRESS_M on top of
        gravity compensation, so the tips stay on what they rest on however they move along
        the jaws' arc. Returns the function that puts the lift back under position control,
        holding where it then is."""
        target = self.robot.position("arm_lift") - SURFACE_PRESS_M

        def push(_: World) -> None:
            spring = SURFACE_STIFFNESS_N_PER_M * (target - self.robot.position("arm_lift"))
            damper = SURFACE_DAMPING * self.robot.velocity("arm_lift")
            self.robot.push("arm_lift", self.robot.gravity_force("arm_lift") + spring - damper)

        push(self)
        remove = self.add_step_hook(push)

        def release() -> None:
            remove()
            self.robot.hold({"arm_lift": self.robot.position("arm_lift")})

        return release

    def _squeeze(self, velocity_scale: float = 1.0) -> None:
        """Hold the jaws at their symmetric contact width, a little inside it.

        Two equal force-limited fingers both driven to zero let a squeezed object drift to one
        side until a finger reaches its stop, and the object then jams as the jaws open; fixed
        targets just inside contact keep it centred and bounded.
        """
        q = self.robot.positions(FINGER_JOINTS)
        half = max(0.5 * (q["finger_l"] + q["finger_r"]) - SQUEEZE_M, 0.0)
        self.robot.hold({"finger_l": half, "finger_r": half}, velocity_scale=velocity_scale)

    def _follow(self, targets: Mapping[str, float], timeout_s: float, tolerance: float,
                stop: Callable[[], bool] | None = None) -> bool:
        """Drive joints along a minimum-jerk trajectory to ``targets``, then wait until they
        are within ``tolerance``. With ``stop``, halt where they are once it returns True.
        Returns True when ``stop`` halted them. Raises MotionTimeout after ``timeout_s``."""
        names = [n for n in targets if n not in FINGER_JOINTS]
        start = self.robot.positions(names)
        q0 = np.array([start[n] for n in names])
        goal = np.array([targets[n] for n in names])
        limits = [(MAX_VELOCITY[n], MAX_ACCELERATION.get(n, 2.0)) for n in names]
        duration = trajectory_duration(goal - q0, *np.array(limits).T)
        steps = round(duration / TIME_STEP_S)
        if steps * TIME_STEP_S > timeout_s:
            raise MotionTimeout(f"joints {names} need {duration:.1f} s, more than "
                                f"{timeout_s:.0f} s allowed")
        for k in range(1, steps + 1, 2):
            via = q0 + (goal - q0) * minimum_jerk(k / steps)
            self.robot.track(dict(zip(names, via, strict=True)))
            self.step(2)
            if stop is not None and stop():
                self.robot.hold(self.robot.positions(names))
                return True
        self.robot.hold(dict(zip(names, goal, strict=True)))
        return self._wait_for(names, goal, timeout_s - steps * TIME_STEP_S, tolerance, stop)

    def _wait_for(self, names: list[str], goal: np.ndarray, timeout_s: float,
                  tolerance: float, stop: Callable[[], bool] | None = None) -> bool:
        for _ in range(max(1, round(timeout_s / TIME_STEP_S))):
            self.step()
            if stop is not None and stop():
                self.robot.hold(self.robot.positions(names))
                return True
            q = self.robot.positions(names)
            if np.max(np.abs(np.array([q[n] for n in names]) - goal)) < tolerance:
                return False
        raise MotionTimeout(f"joints {names} did not reach their targets in {timeout_s:.0f} s")

    def _latency(self) -> None:
        delay = self.reality.latency_s(self._motion_rng)
        if self.faults.take("stall"):
            delay += STALL_S
        if delay > 0:
            self.wait(delay)

    def _drive_jaw_arc(self) -> None:
        radius, neutral = self._arc_radius, self._arc_neutral
        q = self.robot.positions(FINGER_JOINTS)
        rise = {}
        for finger, arc in zip(FINGER_JOINTS, ARC_JOINTS, strict=True):
            d = min(abs(q[finger] - neutral), radius)
            rise[arc] = -(radius - float(np.sqrt(radius**2 - d**2)))
        self.robot.track(rise)

    # -- truth for scoring ------------------------------------------------------------------

    def tcp_transform(self) -> np.ndarray:
        """Return the true T_world_tcp of the grasp point between the finger pads."""
        return self.robot.link_transform("hand_tcp_link")

    def base_transform(self) -> np.ndarray:
        """Return the true T_world_base."""
        x, y, yaw = self.robot.base_pose()
        return planar(x, y, yaw)
