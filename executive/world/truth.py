"""Ground truth behind one read-only door: where things really are, for scoring, recording and
experiments (``world.truth``). Nothing here changes the world, and no skill may see it."""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
import pybullet as p

from ..geometry import planar
from .catalogue.shapes import ObjectSpec
from .effects import ObjectPhysics
from .layout import Bin

if TYPE_CHECKING:
    from .world import World

FINGER_LINKS = ("finger_l_link", "finger_r_link")


class Truth:
    """A read-only view of one World's true state."""

    def __init__(self, world: World) -> None:
        self._world = world

    # -- objects ------------------------------------------------------------------------------

    def bodies(self) -> tuple[int, ...]:
        """Return the body ids of the objects in the scene, in the order they were added."""
        return tuple(self._world.objects)

    def spec(self, body: int) -> ObjectSpec:
        """Return what the object ``body`` is. Raises KeyError for a body not in the scene."""
        return self._world.objects[body].spec

    def physics(self, body: int) -> ObjectPhysics:
        """Return the mass, friction and centre-of-mass offset the reality gave ``body``.
        Raises KeyError for a body not in the scene."""
        return self._world.objects[body].physics

    def object_position(self, body: int) -> np.ndarray:
        """Return the true position of an object's frame (ground truth, for scoring)."""
        world = self._world
        com, orientation = p.getBasePositionAndOrientation(body, physicsClientId=world.client)
        placed = world.objects[body]
        offset = np.add(placed.spec.com_offset, placed.physics.com_offset_m)
        R = np.array(p.getMatrixFromQuaternion(orientation)).reshape(3, 3)
        return np.asarray(com) - R @ offset

    def object_aabb(self, body: int) -> tuple[np.ndarray, np.ndarray]:
        """Return the true axis-aligned bounds (min, max) of an object."""
        lo, hi = p.getAABB(body, physicsClientId=self._world.client)
        return np.array(lo), np.array(hi)

    def bin_of(self, body: int) -> Bin | None:
        """Return the bin an object lies in, or None."""
        lo, hi = self.object_aabb(body)
        centre = (lo + hi) / 2
        return next((b for b in self._world.bins if b.contains(centre)), None)

    def held_objects(self) -> list[int]:
        """Return the objects touching both fingers."""
        touching: dict[int, set[str]] = {}
        for link in FINGER_LINKS:
            for body in self._world.robot.contact_bodies(link):
                touching.setdefault(body, set()).add(link)
        return [b for b, links in touching.items()
                if len(links) == 2 and b in self._world.objects]

    def payload_kg(self) -> float:
        """Return the mass of the objects held in the jaws."""
        return float(sum(self._world.objects[b].physics.mass_kg for b in self.held_objects()))

    def object_rotation(self, body: int) -> np.ndarray:
        """Return the true rotation (3 x 3, world frame) of ``body``."""
        _, orientation = p.getBasePositionAndOrientation(body, physicsClientId=self._world.client)
        return np.array(p.getMatrixFromQuaternion(orientation)).reshape(3, 3)

    # -- the robot ----------------------------------------------------------------------------

    def arm_lift(self) -> float:
        """Return the true arm lift position in metres."""
        return self._world.robot.position("arm_lift")

    # -- time ---------------------------------------------------------------------------------

    def every_step(self, observer: Callable[[int], None]) -> Callable[[], None]:
        """Call ``observer(step)`` after every physics step, for experiments that watch the
        world as it moves; return the function that stops it. The observer must not change
        the world."""
        return self._world.add_step_hook(lambda world: observer(world.steps))

    def tcp_transform(self) -> np.ndarray:
        """Return the true T_world_tcp of the grasp point between the finger pads."""
        return self._world.robot.link_transform("hand_tcp_link")

    def base_transform(self) -> np.ndarray:
        """Return the true T_world_base."""
        x, y, yaw = self._world.robot.base_pose()
        return planar(x, y, yaw)

    def camera_pose(self) -> np.ndarray:
        """Return where the head camera's optical frame really is (T_world_camera, after the
        reality's extrinsic error), not where the kinematics put it."""
        return self._world.camera_transform_true()

    def link_positions(self) -> list[tuple[float, float, float]]:
        """Return the world position of every link frame of the robot, for drawing it."""
        return self._world.robot.link_positions()

    def link_aabb(self, link: str) -> tuple[np.ndarray, np.ndarray]:
        """Return the axis-aligned bounds (min, max) of the robot's ``link``, padded by
        pybullet's 1 mm collision margin. Raises KeyError for an unknown link."""
        lo, hi = self._world.robot.link_aabb(link)
        return np.array(lo), np.array(hi)
