"""The HSR body in pybullet: joints by name, position-controlled motors, link poses, IK.

Raw pybullet indices stay in this module; everything else speaks joint and link names.
"""

from __future__ import annotations

import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import pybullet as p
from scipy.spatial.transform import Rotation

from ..geometry import transform
from ..robot.hsr import (
    BASE_JOINTS,
    FINGER_JOINTS,
    JOINT_LIMITS,
)
from .effects.base import FINGER_PAD_FRICTION
from .hsr_model import hard_limits, write_hsr_urdf

MAX_VELOCITY = {
    "base_x": 0.3, "base_y": 0.3, "base_yaw": 0.6, "torso_lift": 0.075,
    "head_pan": 1.0, "head_tilt": 1.0, "arm_lift": 0.15, "arm_flex": 0.8, "arm_roll": 1.2,
    "wrist_flex": 1.2, "wrist_roll": 1.5, "finger_l": 0.1, "finger_r": 0.1,
    "finger_l_arc": 0.2, "finger_r_arc": 0.2,
}
MAX_ACCELERATION = {
    "base_x": 0.4, "base_y": 0.4, "base_yaw": 0.8, "torso_lift": 0.3, "head_pan": 3.0,
    "head_tilt": 3.0, "arm_lift": 0.4, "arm_flex": 2.0, "arm_roll": 3.0, "wrist_flex": 3.0,
    "wrist_roll": 3.0,
}
"""Limits of the smooth trajectories the world drives joints along (units per s^2)."""
MAX_FORCE = {"base_x": 5000.0, "base_y": 5000.0, "base_yaw": 5000.0, "torso_lift": 2000.0,
             "arm_lift": 2000.0, "finger_l": 30.0, "finger_r": 30.0}
DEFAULT_FORCE = 300.0
JAW_COUPLING_FORCE = 100.0
"""N: what the linkage that couples the two fingers can carry, well above either finger's
motor, so the jaws move as one."""
FINGER_FRICTION = FINGER_PAD_FRICTION
"""Rubber finger pads."""
POSITION_GAIN = {"finger_l_arc": 1.0, "finger_r_arc": 1.0}
"""The jaw arc follows the fingers within a step or two; other joints use DEFAULT_GAIN."""
DEFAULT_GAIN = 0.3

WRIST_SENSOR_LINK = "hand_palm_link"
"""The HSR's six-axis force-torque sensor sits between the wrist and the hand."""

STOW = {
    "arm_lift": 0.0, "arm_flex": 0.0, "arm_roll": -1.57, "wrist_flex": -1.57, "wrist_roll": 0.0,
    "head_pan": 0.0, "head_tilt": 0.0, "torso_lift": 0.0, "finger_l": 0.01, "finger_r": 0.01,
}


class Robot:
    """The HSR in one pybullet client."""

    def __init__(self, client: int, urdf: Path | None = None) -> None:
        self.client = client
        if urdf is None:
            # pybullet reads the file only while loading it: nothing is left behind.
            with tempfile.TemporaryDirectory(prefix="hsr_") as folder:
                self.body = self._load(write_hsr_urdf(Path(folder)))
        else:
            self.body = self._load(urdf)
        self.joints: dict[str, int] = {}
        self.links: dict[str, int] = {}
        for index in range(p.getNumJoints(self.body, physicsClientId=client)):
            info = p.getJointInfo(self.body, index, physicsClientId=client)
            self.links[info[12].decode()] = index
            if info[2] != p.JOINT_FIXED:
                self.joints[info[1].decode()] = index
        self.movable = tuple(self.joints)
        p.enableJointForceTorqueSensor(self.body, self.links[WRIST_SENSOR_LINK], True,
                                       physicsClientId=client)
        for link in ("finger_l_link", "finger_r_link"):
            p.changeDynamics(self.body, self.links[link], lateralFriction=FINGER_FRICTION,
                             spinningFriction=0.02, physicsClientId=client)
        self._couple_jaws()
        self.reset(STOW)

    def _couple_jaws(self) -> None:
        """Tie the fingers together as the HSR hand's one motor and linkage do: they open and
        close symmetrically about the hand's axis.

        Two independent force-limited fingers squeezing an object both sit at their force limit,
        so nothing keeps the pair centred: under the base's turn the pads and a light part
        slid 20 mm to one side together and the part pivoted out (pybullet's gear constraint is
        the library's way to mirror one joint on another).
        """
        left, right = self.joints["finger_l"], self.joints["finger_r"]
        gear = p.createConstraint(self.body, left, self.body, right, jointType=p.JOINT_GEAR,
                                  jointAxis=[0, 1, 0], parentFramePosition=[0, 0, 0],
                                  childFramePosition=[0, 0, 0], physicsClientId=self.client)
        # Both fingers' positive travel opens the jaws: a ratio of -1 gives equal velocities.
        p.changeConstraint(gear, gearRatio=-1, erp=0.1, maxForce=JAW_COUPLING_FORCE,
                           physicsClientId=self.client)

    def _load(self, urdf: Path) -> int:
        return p.loadURDF(str(urdf), useFixedBase=True, flags=p.URDF_USE_INERTIA_FROM_FILE,
                          physicsClientId=self.client)

    def reset(self, positions: Mapping[str, float]) -> None:
        """Teleport the named joints to ``positions`` and hold them there."""
        for name, q in positions.items():
            p.resetJointState(self.body, self.joints[name], q, physicsClientId=self.client)
        self.hold({name: self.position(name) for name in self.movable})

    def position(self, joint: str) -> float:
        """Return the true position of ``joint``."""
        return p.getJointState(self.body, self.joints[joint], physicsClientId=self.client)[0]

    def positions(self, joints: Sequence[str] | None = None) -> dict[str, float]:
        """Return the true positions of ``joints`` (all movable joints by default)."""
        names = tuple(joints) if joints is not None else self.movable
        states = p.getJointStates(self.body, [self.joints[n] for n in names],
                                  physicsClientId=self.client)
        return {n: s[0] for n, s in zip(names, states, strict=True)}

    def hold(self, targets: Mapping[str, float], force_scale: float = 1.0,
             velocity_scale: float = 1.0) -> None:
        """Drive the named joints towards ``targets`` with their velocity and force limits
        (scaled by ``velocity_scale`` and ``force_scale``)."""
        for name, q in targets.items():
            lo, hi = hard_limits(name)
            p.setJointMotorControl2(
                self.body, self.joints[name], p.POSITION_CONTROL,
                targetPosition=float(np.clip(q, lo, hi)),
                maxVelocity=velocity_scale * MAX_VELOCITY[name],
                force=force_scale * MAX_FORCE.get(name, DEFAULT_FORCE),
                positionGain=POSITION_GAIN.get(name, DEFAULT_GAIN), physicsClientId=self.client,
            )

    def track(self, targets: Mapping[str, float]) -> None:
        """Set the named joints' position targets in one call, for following a trajectory
        whose own shape limits velocity and acceleration."""
        names = list(targets)
        p.setJointMotorControlArray(
            self.body, [self.joints[n] for n in names], p.POSITION_CONTROL,
            targetPositions=[float(targets[n]) for n in names],
            forces=[MAX_FORCE.get(n, DEFAULT_FORCE) for n in names],
            positionGains=[POSITION_GAIN.get(n, DEFAULT_GAIN) for n in names],
            physicsClientId=self.client,
        )

    def anchor_grip(self, on: bool, pad_friction: float = FINGER_FRICTION) -> None:
        """Grip (friction anchors on, pads at ``pad_friction``) or let go (both off).

        Anchors keep a held object from creeping out of the jaws, a known drift of pybullet
        grasps under gravity; but an anchored contact outlives the switch and holds the object
        to a pad as the jaws open, so letting go also takes the pads' friction away until the
        next grip.
        """
        for link in ("finger_l_link", "finger_r_link"):
            p.changeDynamics(self.body, self.links[link], frictionAnchor=int(on),
                             lateralFriction=pad_friction if on else 0.0,
                             physicsClientId=self.client)

    def forget_contacts(self, body: int) -> None:
        """Drop every contact point between the robot and ``body``; the next step makes them
        anew.

        Bullet keeps a contact point's friction from when the point was made, and a steady
        grip keeps its points for as long as it holds: a change of friction reaches a held
        object only once its contacts are made again.
        """
        for on in (0, 1):
            for link in (-1, *self.links.values()):
                p.setCollisionFilterPair(self.body, body, link, -1, on,
                                         physicsClientId=self.client)
            if not on:
                p.performCollisionDetection(physicsClientId=self.client)

    def link_transform(self, link: str) -> np.ndarray:
        """Return T_world_link of the named link's frame."""
        state = p.getLinkState(self.body, self.links[link], computeForwardKinematics=True,
                               physicsClientId=self.client)
        return transform(state[4], state[5])

    def link_positions(self) -> list[tuple[float, float, float]]:
        """Return the world position of every link frame, as pybullet last computed them."""
        return [p.getLinkState(self.body, i, physicsClientId=self.client)[4]
                for i in self.links.values()]

    def link_aabb(self, link: str) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """Return the axis-aligned bounds (min, max) of the named link's collision shapes."""
        return p.getAABB(self.body, self.links[link], physicsClientId=self.client)

    def contact_bodies(self, link: str) -> list[int]:
        """Return the body of each contact point on the named link (a body once per point)."""
        return [contact[2] for contact in p.getContactPoints(
            bodyA=self.body, linkIndexA=self.links[link], physicsClientId=self.client)]

    def base_pose(self) -> np.ndarray:
        """Return the true base pose (x, y, yaw) in the world frame."""
        q = self.positions(BASE_JOINTS)
        return np.array([q["base_x"], q["base_y"], q["base_yaw"]])

    def gripper_width(self) -> float:
        """Return the true distance between the jaws in metres."""
        q = self.positions(FINGER_JOINTS)
        return q["finger_l"] + q["finger_r"]

    def velocity(self, joint: str) -> float:
        """Return the true velocity of ``joint``."""
        return p.getJointState(self.body, self.joints[joint], physicsClientId=self.client)[1]

    def gravity_force(self, joint: str) -> float:
        """Return the force (or torque) ``joint`` needs to hold the robot still against gravity
        in its present configuration (inverse dynamics at rest)."""
        q = list(self.positions().values())
        zero = [0.0] * len(q)
        forces = p.calculateInverseDynamics(self.body, q, zero, zero,
                                            physicsClientId=self.client)
        return float(forces[self.movable.index(joint)])

    def push(self, joint: str, force: float) -> None:
        """Drive ``joint`` with a force (or torque) for the next step, its motor off: call it
        every step to hold the joint under force control; ``hold`` gives it back to position
        control."""
        index = self.joints[joint]
        p.setJointMotorControl2(self.body, index, p.VELOCITY_CONTROL, force=0.0,
                                physicsClientId=self.client)
        p.setJointMotorControl2(self.body, index, p.TORQUE_CONTROL, force=force,
                                physicsClientId=self.client)

    def wrist_force(self) -> float:
        """Return the wrist sensor's force along the hand axis in newtons: the hand's weight
        alone reads about -6 N, and a push up on the finger tips adds to it."""
        wrench = p.getJointState(self.body, self.links[WRIST_SENSOR_LINK],
                                 physicsClientId=self.client)[2]
        return float(wrench[2])

    def solve_ik(self, link: str, position: Sequence[float], quaternion: Sequence[float],
                 rest: Mapping[str, float], weights: Mapping[str, float],
                 iterations: int = 300, damping: float = 0.02) -> dict[str, float]:
        """Return joint positions that put ``link`` at the pose: weighted damped least squares.

        Each step solves min dq' W dq + damping^2 |dq|^2 subject to J dq = error, with W the
        diagonal of ``weights`` (a larger weight moves that joint less; joints missing from
        ``weights`` are held still) and J from pybullet's Jacobian, starting from ``rest``.
        Joint limits are enforced by clipping. The solution may miss an unreachable target:
        check it with forward kinematics.
        """
        names = [n for n in self.movable if n in weights]
        w_inv = np.array([1.0 / weights[n] for n in names])
        lower = np.array([JOINT_LIMITS[n][0] for n in names])
        upper = np.array([JOINT_LIMITS[n][1] for n in names])
        column = {n: i for i, n in enumerate(self.movable)}
        saved = self.positions()
        q = {n: float(rest.get(n, saved[n])) for n in self.movable}
        goal_R = Rotation.from_quat(quaternion)
        for _ in range(iterations):
            _restore(self, q)
            state = p.getLinkState(self.body, self.links[link], computeForwardKinematics=True,
                                   physicsClientId=self.client)
            error = np.concatenate([
                np.asarray(position) - state[4],
                (goal_R * Rotation.from_quat(state[5]).inv()).as_rotvec(),
            ])
            if np.linalg.norm(error[:3]) < 1e-5 and np.linalg.norm(error[3:]) < 1e-4:
                break
            all_q = [q[n] for n in self.movable]
            lin, ang = p.calculateJacobian(self.body, self.links[link], [0, 0, 0], all_q,
                                           [0.0] * len(all_q), [0.0] * len(all_q),
                                           physicsClientId=self.client)
            J = np.vstack([lin, ang])[:, [column[n] for n in names]]
            JW = J * w_inv
            dq = JW.T @ np.linalg.solve(JW @ J.T + damping**2 * np.eye(6), error)
            step = np.clip(dq, -0.2, 0.2)
            values = np.clip(np.array([q[n] for n in names]) + step, lower, upper)
            q.update(zip(names, values, strict=True))
        _restore(self, saved)
        return q


def _restore(robot: Robot, saved: Mapping[str, float]) -> None:
    for name, q in saved.items():
        p.resetJointState(robot.body, robot.joints[name], q, physicsClientId=robot.client)


def forward_kinematics(robot: Robot, link: str, q: Mapping[str, float]) -> np.ndarray:
    """Return T_world_link of ``link`` with the joints at ``q`` (others as they are).

    The robot's true state is restored afterwards; call it between motions, not during one.
    """
    saved = robot.positions()
    for name, value in q.items():
        p.resetJointState(robot.body, robot.joints[name], value, physicsClientId=robot.client)
    T = robot.link_transform(link)
    _restore(robot, saved)
    return T
