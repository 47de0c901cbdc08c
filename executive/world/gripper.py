"""The jaws: force-limited closing and opening, the compliant lift of a surface-following close,
the squeeze that keeps a held object centred, the jaw arc, and the grip's friction."""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
import pybullet as p

from ..robot.hsr import ARC_JOINTS, FINGER_JOINTS, GRIP_FORCE_N
from .effects import GripperCommand
from .faults import SLIPPERY_FRICTION, WorldFaults
from .physics import GRIP_SOLVER_ITERATIONS, LIGHT_PART_KG, SOLVER_ITERATIONS, TIME_STEP_S
from .reality import Reality
from .robot import MAX_FORCE, Robot

if TYPE_CHECKING:
    from .world import World

OPEN_FORCE_SCALE = 5.0
FINGER_RATED_N = MAX_FORCE["finger_l"]
"""The most a finger motor pushes with; a grasp asks for part of it (``GRIP_FORCE_N``, 20 N
unless told less). The pads and parts are rigid here: at 30 N a part of a few grams is pressed
2-5 mm into the pads, and the solver's pushing out spins it between them (a U clip of 3 g
squeezed out of the jaws on every grasp; at 20 N it still turned 1.1 rad, median, in the jaws
and fell on 7 of 8 single-part runs). At 10 N the 0.9 kg hard-case block fell once in each of
two runs; at 15 N a 200 g battery box turned in the jaws on the way and was released beside its
bin (the ik_tuned controller's carry); 20 N kept both (docs/world.md)."""
SQUEEZE_M = 0.015
SURFACE_STIFFNESS_N_PER_M = 500.0
SURFACE_PRESS_M = 0.02
"""A surface-following close presses the tips down through a soft spring, 10 N at the start:
it loses under 3 N as the tips' arc lowers the hand by up to 5 mm, and the floor's friction on
the tips stays well under the fingers' 20 N grip."""
SURFACE_DAMPING = 100.0
"""N s/m: about critical for the ~6 kg the lift carries."""
SURFACE_CLOSING_SCALE = 0.3
"""A surface-following close runs the fingers at 30 mm/s, not 100, and squeezes as slowly: a
light object that the first pad meets then slides along the floor to the other instead of
tipping over (a 2 cm cube, jaws square to it: held 9 of 10 slow closes, 2 of 10 fast)."""


class Gripper:
    """The parallel-jaw hand. Mixed into World, which sets the attributes below and supplies
    ``step``, ``set_solver_iterations``, ``_latency``, ``measured_gripper_width``,
    ``add_step_hook`` and ``truth``."""

    client: int
    robot: Robot
    objects: dict
    faults: WorldFaults
    reality: Reality
    _joint_offsets: dict[str, float]
    _arc_radius: float | None
    _arc_neutral: float
    _slippery: dict[int, float]

    def command_gripper(self, width_m: float, timeout_s: float = 3.0,
                        follow_surface: bool = False,
                        grip_force_n: float = GRIP_FORCE_N) -> float:
        """Drive the jaws towards ``width_m`` (force-limited) until they stop; return the
        measured width. Closing on an object stops the jaws early: that is not an error; a
        close to grasp squeezes with ``grip_force_n`` (at most ``FINGER_RATED_N``).

        ``follow_surface`` closes slowly with the finger tips kept on the surface they rest on:
        the arm lift is compliant meanwhile (``_comply_lift``), however the tips rise or fall
        as the jaws close. The reality decides how the hand executes the command: late, slow,
        weak or with slippery pads (``Effect.on_gripper``).
        """
        self._latency("gripper")
        closing_to_grasp = width_m < 0.005
        self.set_solver_iterations(GRIP_SOLVER_ITERATIONS if closing_to_grasp
                                   else SOLVER_ITERATIONS)
        if closing_to_grasp:
            follow_surface = self.faults.on_grasp_close(self, follow_surface)
        command = self.reality.gripper(GripperCommand(width_m, closing_to_grasp,
                                                      self.truth.payload_kg()))
        if command.delay_s > 0:
            self.wait(command.delay_s)
        half = float(np.clip(command.width_m / 2, 0.0, 0.0675))
        self.restore_friction()  # a slip fault spoils one grasp, not the object for good
        if closing_to_grasp:
            self.robot.anchor_grip(True, command.pad_friction)
        else:
            self._let_go(self.truth.held_objects())
        opening = 2 * half > self.robot.gripper_width()
        speed = (SURFACE_CLOSING_SCALE if follow_surface else 1.0) * command.speed_scale
        grip_scale = min(grip_force_n, FINGER_RATED_N) / FINGER_RATED_N
        # The jaws grip force-limited but open with all the motor has (OPEN_FORCE_SCALE).
        self.robot.hold({"finger_l": half, "finger_r": half},
                        force_scale=(OPEN_FORCE_SCALE if opening else grip_scale)
                        * command.force_scale,
                        velocity_scale=speed)
        last, still = self.robot.gripper_width(), 0
        release = self._comply_lift() if follow_surface else None
        try:
            for _ in range(round(timeout_s / min(command.speed_scale, 1.0) / TIME_STEP_S)):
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
            self._squeeze(speed, grip_scale * command.force_scale)
            light = 0.0 < self.truth.payload_kg() < LIGHT_PART_KG
            self.set_solver_iterations(GRIP_SOLVER_ITERATIONS if light else SOLVER_ITERATIONS)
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

    def _squeeze(self, velocity_scale: float = 1.0, force_scale: float = 1.0) -> None:
        """Hold the jaws at their symmetric contact width, a little inside it.

        Two equal force-limited fingers both driven to zero let a squeezed object drift to one
        side until a finger reaches its stop, and the object then jams as the jaws open; fixed
        targets just inside contact keep it centred and bounded.
        """
        q = self.robot.positions(FINGER_JOINTS)
        half = max(0.5 * (q["finger_l"] + q["finger_r"]) - SQUEEZE_M, 0.0)
        self.robot.hold({"finger_l": half, "finger_r": half}, force_scale=force_scale,
                        velocity_scale=velocity_scale)

    def _drive_jaw_arc(self) -> None:
        """Lower each finger's arc joint so that its tip follows the reality's jaw arc."""
        radius, neutral = self._arc_radius, self._arc_neutral
        q = self.robot.positions(FINGER_JOINTS)
        rise = {}
        for finger, arc in zip(FINGER_JOINTS, ARC_JOINTS, strict=True):
            d = min(abs(q[finger] - neutral), radius)
            rise[arc] = -(radius - float(np.sqrt(radius**2 - d**2)))
        self.robot.track(rise)

    def make_slippery(self) -> None:
        """Let go of the grip's anchors and make every held object slippery (a fault), until
        ``restore_friction``."""
        held = self.truth.held_objects()
        for body in held:
            self._slippery[body] = self.objects[body].physics.friction
            p.changeDynamics(body, -1, lateralFriction=SLIPPERY_FRICTION,
                             physicsClientId=self.client)
        self._let_go(held)

    def _let_go(self, held: list[int]) -> None:
        """Take the grip's anchors and the pads' friction away, from the ``held`` objects too:
        their contact points are made anew (``Robot.forget_contacts``). Kept, they hold the
        grip's friction and anchors, and a part released over its bin stays on one open pad
        and rides up with the hand (a 200 g battery box did, after a re-grasp)."""
        self.robot.anchor_grip(False)
        for body in held:
            self.robot.forget_contacts(body)

    def restore_friction(self) -> None:
        """Give objects made slippery by a fault their friction back."""
        for body, friction in self._slippery.items():
            if body in self.objects:
                p.changeDynamics(body, -1, lateralFriction=friction, physicsClientId=self.client)
        self._slippery.clear()
