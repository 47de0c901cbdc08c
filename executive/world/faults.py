"""Faults injected into the world on purpose, to test that failures are detected and recovered.

Each fault, once armed, acts the next time the world does the thing it spoils, then disarms:

- ``empty_view``: the next frame is rendered with every object out of sight;
- ``depth_hole``: the next frame loses its depth over the central half of the image;
- ``miss``: the next closing of the jaws happens 6 cm above where the hand was sent;
- ``slip``: the next lift of a held object makes it slippery, and it slides out;
- ``drop``: the next base motion with an object held makes it slippery on the way;
- ``base_error``: the next base motion lands 8 cm to the side of where odometry says;
- ``stall``: the next motion command is held up for ``STALL_S`` seconds.

A fault is a small class acting at one hook point, as a reality effect does (``effects/``):
the world calls the ``WorldFaults`` hook of each point where the reality's effects act on the
same thing (``on_capture``, ``on_depth``, ``on_joint_command``, ``on_base_motion``,
``on_grasp_close``, ``on_latency``); each hook passes its value through the faults armed there,
in the order of ``FAULTS``, and returns it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, ClassVar, TypeVar

import numpy as np

if TYPE_CHECKING:
    from .camera import Frame
    from .world import World

    Renderer = Callable[[np.ndarray, tuple[float, float, float]], Frame]

STALL_S = 600.0
SLIPPERY_FRICTION = 0.02
MISS_RAISE_M = 0.06
BASE_ERROR_M = 0.08
LIFT_START_M = 0.05
"""A joint command raising the arm lift by more than this is a lift (the slip fault's cue)."""

V = TypeVar("V")


class Fault:
    """Base class of world faults: ``name`` (as behaviours arm it), ``point`` (the hook it acts
    at), ``applies`` (whether it can act on this call) and ``act`` (what it does)."""

    name: ClassVar[str] = ""
    point: ClassVar[str] = ""

    def applies(self, world: World, value: object) -> bool:
        """Return True when the fault can act on this call of its hook (by default, always)."""
        return True

    def act(self, world: World, value: V) -> V:
        """Do the fault's harm; return the hook's value, changed or not."""
        return value


class EmptyView(Fault):
    """The frame is rendered with every object out of sight."""

    name, point = "empty_view", "capture"

    def act(self, world: World, value: Renderer) -> Renderer:
        return world.render_without_objects


class DepthHole(Fault):
    """The depth image loses the central half of each axis (a quarter of its pixels)."""

    name, point = "depth_hole", "depth"

    def act(self, world: World, value: np.ndarray) -> np.ndarray:
        h, w = value.shape
        value[h // 4 : 3 * h // 4, w // 4 : 3 * w // 4] = 0.0
        return value


class Slip(Fault):
    """Lifting, the held objects turn slippery and slide out of the jaws."""

    name, point = "slip", "joint_command"

    def applies(self, world: World, value: dict[str, float]) -> bool:
        return value.get("arm_lift", -1.0) > world.robot.position("arm_lift") + LIFT_START_M

    def act(self, world: World, value: dict[str, float]) -> dict[str, float]:
        world.make_slippery()
        return value


class Drop(Fault):
    """Driving with an object held, it turns slippery and falls on the way."""

    name, point = "drop", "base_motion"

    def applies(self, world: World, value: np.ndarray) -> bool:
        return bool(world.truth.held_objects())

    def act(self, world: World, value: np.ndarray) -> np.ndarray:
        world.make_slippery()
        return value


class BaseError(Fault):
    """The base lands BASE_ERROR_M to its left of where it was sent; odometry does not see it."""

    name, point = "base_error", "base_motion"

    def act(self, world: World, value: np.ndarray) -> np.ndarray:
        return value + np.array([0.0, BASE_ERROR_M, 0.0])


class Miss(Fault):
    """The hand rises MISS_RAISE_M unseen before the jaws close on a grasp, and closes there."""

    name, point = "miss", "grasp_close"

    def act(self, world: World, value: bool) -> bool:
        world.raise_lift_unseen(MISS_RAISE_M)
        return False  # no surface following: the fault is a hand that closes high


class Stall(Fault):
    """The command is held up STALL_S seconds before it acts."""

    name, point = "stall", "latency"

    def act(self, world: World, value: float) -> float:
        return value + STALL_S


FAULTS: tuple[Fault, ...] = (EmptyView(), DepthHole(), Miss(), Slip(), Drop(), BaseError(),
                             Stall())
WORLD_FAULTS = tuple(f.name for f in FAULTS)


@dataclass
class WorldFaults:
    """The faults armed in one world and those that fired; the world's hooks consume each
    armed fault when it acts."""

    armed: set[str] = field(default_factory=set)
    fired: list[str] = field(default_factory=list)

    def arm(self, fault: str) -> None:
        """Arm ``fault`` (one of WORLD_FAULTS). Raises ValueError for an unknown fault."""
        if fault not in WORLD_FAULTS:
            raise ValueError(f"unknown world fault '{fault}'; expected one of {WORLD_FAULTS}")
        self.armed.add(fault)

    def clear(self) -> None:
        """Disarm everything."""
        self.armed.clear()

    def on_capture(self, world: World, render: Renderer) -> Renderer:
        """Return the function that renders the next frame (T_world_camera, light) -> Frame."""
        return self._at("capture", world, render)

    def on_depth(self, world: World, depth_m: np.ndarray) -> np.ndarray:
        """Return the depth image the sensor reports, after the reality's depth effects."""
        return self._at("depth", world, depth_m)

    def on_joint_command(self, world: World, commanded: dict[str, float]) -> dict[str, float]:
        """Return the joint targets as commanded, before the reality decides where they go."""
        return self._at("joint_command", world, commanded)

    def on_base_motion(self, world: World, executed: np.ndarray) -> np.ndarray:
        """Return the base displacement executed, after the reality's base-motion effects."""
        return self._at("base_motion", world, executed)

    def on_grasp_close(self, world: World, follow_surface: bool) -> bool:
        """Called as the jaws start closing on a grasp; return whether the close follows the
        surface."""
        return self._at("grasp_close", world, follow_surface)

    def on_latency(self, world: World, delay_s: float) -> float:
        """Return how long the next command waits, after the reality's latency."""
        return self._at("latency", world, delay_s)

    def _at(self, point: str, world: World, value: V) -> V:
        for fault in FAULTS:
            if fault.point == point and fault.name in self.armed and fault.applies(world, value):
                self.armed.discard(fault.name)
                self.fired.append(fault.name)
                value = fault.act(world, value)
        return value
