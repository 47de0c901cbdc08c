"""The simulated world: physics, the robot, the workspace, objects and the reality in force.

The World holds the truth (where things really are, which effects act). Skills never see it:
they get a RobotInterface (``robot/contract.py``, implemented by ``simulated_robot.py``) that
offers only what a real HSR observes; scoring, recording and experiments read the truth through
``world.truth`` (``truth.py``).

The World is put together from its concerns: this module builds it and holds the objects;
``physics.py`` has time and stepping, ``motion.py`` the joint and base motions, ``gripper.py``
the jaws and ``sensing.py`` the camera, encoders, localiser and wrist sensor.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import pybullet as p

from ..robot.camera import XTION, Intrinsics
from ..robot.tracker import BaseTracker
from .catalogue.shapes import ObjectSpec, spawn
from .effects import ObjectPhysics
from .faults import WorldFaults
from .gripper import Gripper
from .layout import Bin, build_bins, build_floor
from .motion import ARM_HEAD_TORSO, Motion
from .physics import Physics, connect
from .reality import NOMINAL, Reality
from .robot import Robot
from .sensing import Sensing
from .truth import Truth

MARKER_RED = (0.9, 0.05, 0.05, 1.0)
MARKER_THICKNESS_M = 0.002


@dataclass(frozen=True)
class PlacedObject:
    """An object in the scene: what it is and its pybullet body."""

    spec: ObjectSpec
    body: int
    physics: ObjectPhysics


class World(Physics, Motion, Gripper, Sensing):
    """One pybullet client holding the HSR, the workspace, the bins and the objects.

    ``seed`` fixes every random draw (effects, noise); the same seed and the same calls give
    the same outcome bit for bit in DIRECT mode.
    """

    def __init__(self, seed: int = 0, reality: Reality = NOMINAL, *, gui: bool = False,
                 intrinsics: Intrinsics = XTION) -> None:
        self.client = connect(gui)
        self.seed = seed
        self.reality = reality
        self.intrinsics = intrinsics
        # The world's own sensor noise; every effect draws from streams of its own.
        self._noise_rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(0,)))
        reality.reset(seed)
        self.floor = build_floor(self.client)
        self.bins: tuple[Bin, ...] = build_bins(self.client)
        self.robot = Robot(self.client)
        self.objects: dict[int, PlacedObject] = {}
        self.truth = Truth(self)
        self.time_s = 0.0
        self.steps = 0
        self.tracker = BaseTracker(self.robot.base_pose(), sigma_xy_m=0.002, sigma_yaw_rad=0.002)
        self._commanded = self.robot.positions(ARM_HEAD_TORSO)
        self._settled = dict(self._commanded)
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

    # -- objects ------------------------------------------------------------------------------

    def add_object(self, spec: ObjectSpec, x: float, y: float, yaw: float = 0.0,
                   z: float = 0.0) -> int:
        """Place ``spec`` with its lowest point at height ``z``; return its body id."""
        nominal = ObjectPhysics(spec.mass_kg, spec.friction)
        physics = self.reality.object_physics(nominal)
        body = spawn(self.client, spec, (x, y, z), yaw, mass_kg=physics.mass_kg,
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

    # -- props for checks and studies (not objects: the truth and scoring ignore them) --------

    def add_marker(self, position: Sequence[float], radius_m: float, *, sphere: bool = False,
                   rgba: Sequence[float] = MARKER_RED) -> int:
        """Add a marker that is seen but not felt (it has no collision shape) centred at
        ``position`` (x, y, z): a disc MARKER_THICKNESS_M thick lying flat, or with ``sphere``
        a ball. Returns its body id, as the frames' segmentation shows it."""
        if sphere:
            visual = p.createVisualShape(p.GEOM_SPHERE, radius=radius_m, rgbaColor=rgba,
                                         physicsClientId=self.client)
        else:
            visual = p.createVisualShape(p.GEOM_CYLINDER, radius=radius_m,
                                         length=MARKER_THICKNESS_M, rgbaColor=rgba,
                                         physicsClientId=self.client)
        return p.createMultiBody(0, -1, visual, position, physicsClientId=self.client)

    def add_fixed_boxes(self, half_extent_m: float, centres: Sequence[Sequence[float]],
                        rgba: Sequence[float]) -> list[int]:
        """Add immovable cubes of half-extent ``half_extent_m`` centred at ``centres``, all of
        one shape; return their body ids, in the order of ``centres``."""
        half = [half_extent_m] * 3
        shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=self.client)
        visual = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=rgba,
                                     physicsClientId=self.client)
        return [p.createMultiBody(0, shape, visual, centre, physicsClientId=self.client)
                for centre in centres]
