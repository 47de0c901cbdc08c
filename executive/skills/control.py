"""Reaching a planar grasp pose: the three controllers of Dex-Net MM Table I.

A target is a 4-DOF grasp pose (x, y, z, theta) in the world frame with the gripper pointing
down. Each controller turns it into base and joint commands through a RobotInterface:

- ``ik``: whole-body inverse kinematics, base and arm weighted alike;
- ``ik_tuned``: the same solve with base motion penalised, base rotation more than translation;
- ``cylinder``: drive the base so the graspable cylinder (the calibrated arm posture's vertical
  line) stands over the target, look again, correct, then move only the arm lift (height) and
  the wrist roll (angle).

The imprecision each shows is not added here: it comes from how much each one moves the base
and joints through the reality in force.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from ..geometry import apply, between_planar, planar, wrap_angle
from ..robot.contract import RobotInterface
from ..robot.hsr import ARM_JOINTS, BASE_JOINTS
from .failures import SkillFailure

# The calibrated grasp posture: upper arm pitched forward, wrist keeping the hand vertical.
CYLINDER_ARM_FLEX = -2.0
CYLINDER_POSTURE = {"arm_flex": CYLINDER_ARM_FLEX, "arm_roll": 0.0,
                    "wrist_flex": -np.pi - CYLINDER_ARM_FLEX}
LOOK_DOWN = {"head_pan": 0.0, "head_tilt": -np.deg2rad(76.0)}
"""Head posture that puts the optical axis 14 deg from vertical."""

_ARM_WEIGHTS = {"arm_lift": 1.0, "arm_flex": 1.0, "arm_roll": 1.0, "wrist_flex": 1.0,
                "wrist_roll": 1.0}
IK_WEIGHTS = {**_ARM_WEIGHTS, "base_x": 1.0, "base_y": 1.0, "base_yaw": 1.0}
IK_TUNED_WEIGHTS = {**_ARM_WEIGHTS, "base_x": 4.0, "base_y": 4.0, "base_yaw": 40.0}
"""Base motion penalised, base rotation more than translation (Dex-Net MM Sect. IV-B)."""
IK_SEED = dict(CYLINDER_POSTURE)
"""Where a whole-body solve starts the arm: the calibrated grasp posture, away from the look
posture's singularity."""
IK_TOLERANCE_M = 0.005
"""A whole-body solution whose grasp point misses the target by more than this is no solution."""
READY = {**CYLINDER_POSTURE, "arm_lift": 0.2, "wrist_roll": 0.0}
LOOK = {"arm_lift": 0.0, "arm_flex": 0.0, "arm_roll": 0.0, "wrist_flex": 0.0, "wrist_roll": 0.0,
        **LOOK_DOWN}
"""Arm raised out of the camera's view, head looking down at the graspable zone."""


@dataclass(frozen=True)
class GraspPose:
    """A top-down grasp: grasp point (x, y, z) in the world frame and jaw axis angle theta."""

    x: float
    y: float
    z: float
    theta: float

    @property
    def position(self) -> np.ndarray:
        return np.array([self.x, self.y, self.z])

    def quaternion(self) -> np.ndarray:
        """Return the gripper orientation: hand axis down, jaw closing axis at ``theta``."""
        # The hand's z axis points from the palm to the finger tips; the jaws close along y.
        c, s = np.cos(self.theta), np.sin(self.theta)
        R = np.array([[-s, c, 0.0], [c, s, 0.0], [0.0, 0.0, -1.0]])
        return Rotation.from_matrix(R).as_quat()


@dataclass(frozen=True)
class ReachReport:
    """What a controller commanded: base travel and rotation, and the final joint commands."""

    controller: str
    base_travel_m: float
    base_turn_rad: float
    joints: dict[str, float]


def jaw_roll(theta: float, base_yaw: float) -> float:
    """Return the wrist roll that sets the jaw axis to world angle ``theta`` (mod pi)."""
    # Seen from above, a positive wrist roll turns the jaws clockwise (the hand points down),
    # and at zero roll the jaws close along the base's y axis.
    roll = float(wrap_angle(np.pi / 2 - (theta - base_yaw)))
    # The jaws are symmetric: pick the equivalent roll nearest the middle of its range.
    candidates = [roll + k * np.pi for k in (-2, -1, 0, 1, 2)]
    return min(candidates, key=lambda r: abs(r - 0.875))


def reach_ik(robot: RobotInterface, target: GraspPose, weights: dict[str, float],
             name: str = "ik", raised_m: float = 0.0) -> ReachReport:
    """Reach ``target`` with one whole-body IK solve, the arm lift ``raised_m`` higher than
    the solution (the hand that far straight above the target, for a guarded descent that
    lowers the lift alone); return what was commanded.

    The solve starts from the calibrated grasp posture's arm (IK_SEED), not from whatever
    posture the last stage left: from the look posture's arm, straight up, the damped solve
    stalls at that singularity with the grasp point 0.8-0.9 m off the target, and the base
    drove there (seed 601). Raises SkillFailure control.ik_fail when the solution's grasp
    point, on the robot's model, lies more than IK_TOLERANCE_M from the target, and
    MotionTimeout when a motion cannot complete.
    """
    solution = robot.solve_ik(target.position, target.quaternion(), weights, rest=IK_SEED)
    reached = robot.model_transform("hand_tcp_link", solution)[:3, 3]
    miss = float(np.linalg.norm(reached - np.asarray(target.position, dtype=float)))
    if miss > IK_TOLERANCE_M:
        raise SkillFailure("control.ik_fail", f"the whole-body solve ends {miss * 1e3:.0f} mm "
                                              "from the grasp pose")
    start = robot.base_pose()
    goal = np.array([solution[j] for j in BASE_JOINTS])
    delta = between_planar(start, goal)
    robot.move_base(delta)
    arm = {j: solution[j] for j in ARM_JOINTS}
    arm["arm_lift"] += raised_m
    robot.move_joints(arm)
    return ReachReport(name, float(np.hypot(delta[0], delta[1])), abs(float(delta[2])), arm)


def cylinder_axis_in_base(robot: RobotInterface) -> np.ndarray:
    """Return (x, y) of the graspable cylinder's axis in the base frame, from the model."""
    q = dict(CYLINDER_POSTURE, arm_lift=0.2, wrist_roll=0.0, base_x=0.0, base_y=0.0, base_yaw=0.0)
    return robot.model_transform("hand_tcp_link", q)[:2, 3]


def cylinder_lift(robot: RobotInterface, z: float) -> float:
    """Return the arm lift that puts the grasp point at height ``z`` in the cylinder posture."""
    q = dict(CYLINDER_POSTURE, arm_lift=0.0, wrist_roll=0.0, base_x=0.0, base_y=0.0, base_yaw=0.0)
    return z - robot.model_transform("hand_tcp_link", q)[2, 3]


def align_cylinder(robot: RobotInterface, target_xy: np.ndarray,
                   hold_width_m: float | None = None) -> np.ndarray:
    """Translate the base (no turn) so the cylinder axis stands over ``target_xy``; return
    the commanded delta. ``hold_width_m`` watches the jaws on the way (``move_base``)."""
    x, y, yaw = robot.base_pose()
    axis_world = apply(planar(x, y, yaw), np.array([*cylinder_axis_in_base(robot), 0.0]))[:2]
    world_shift = np.asarray(target_xy) - axis_world
    c, s = np.cos(yaw), np.sin(yaw)
    delta = np.array([c * world_shift[0] + s * world_shift[1],
                      -s * world_shift[0] + c * world_shift[1], 0.0])
    robot.move_base(delta, hold_width_m=hold_width_m)
    return delta


def reach_cylinder(robot: RobotInterface, target: GraspPose,
                   relocate: Callable[[], np.ndarray | None] | None = None,
                   correction_threshold_m: float = 0.002) -> ReachReport:
    """Reach ``target`` with the graspable-cylinder controller; return what was commanded.

    ``relocate`` looks at the target again after the coarse base move and returns its
    position in the world frame (or None if it was not seen, which keeps the first estimate).
    Raises MotionTimeout when a motion cannot complete.
    """
    robot.move_joints(LOOK)
    travel = align_cylinder(robot, target.position[:2])
    position = relocate() if relocate is not None else None
    if position is not None:
        x, y, yaw = robot.base_pose()
        axis = apply(planar(x, y, yaw), np.array([*cylinder_axis_in_base(robot), 0.0]))[:2]
        if np.linalg.norm(position[:2] - axis) > correction_threshold_m:
            travel = travel + np.abs(align_cylinder(robot, position[:2]))
    roll = jaw_roll(target.theta, robot.base_pose()[2])
    above = {**CYLINDER_POSTURE, "arm_lift": cylinder_lift(robot, target.z + 0.1),
             "wrist_roll": roll}
    robot.move_joints(above)
    arm = {**above, "arm_lift": cylinder_lift(robot, target.z)}
    robot.move_joints(arm)
    return ReachReport("cylinder", float(np.hypot(travel[0], travel[1])), 0.0, arm)


@dataclass(frozen=True)
class Controller:
    """One of Table I's controllers. ``ik_weights`` set for a whole-body IK controller, which
    reaches with base and arm in one solve; None for the graspable-cylinder controller."""

    name: str
    paper_table_i_mm: tuple[float, float, float]
    """End-effector error (x, y, euclidean) in mm in the paper's Table I."""
    ik_weights: Mapping[str, float] | None = None

    @property
    def whole_body(self) -> bool:
        """Return True for a whole-body IK controller (no cylinder alignment)."""
        return self.ik_weights is not None

    def reach(self, robot: RobotInterface, target: GraspPose,
              relocate: Callable[[], np.ndarray | None] | None = None,
              raised_m: float = 0.0) -> ReachReport:
        """Reach ``target``; ``relocate`` is the cylinder controller's second look (see
        ``reach_cylinder``), ``raised_m`` a whole-body controller's lift above the solution
        (see ``reach_ik``). Raises MotionTimeout when a motion cannot complete, ValueError
        for ``raised_m`` on the cylinder controller."""
        if self.ik_weights is not None:
            return reach_ik(robot, target, dict(self.ik_weights), self.name, raised_m)
        if raised_m:
            raise ValueError("the cylinder controller lowers its own lift: raised_m is for "
                             "whole-body controllers")
        return reach_cylinder(robot, target, relocate)


CONTROLLERS: Mapping[str, Controller] = {
    "ik": Controller("ik", (6.9, 7.9, 10.5), IK_WEIGHTS),
    "ik_tuned": Controller("ik_tuned", (5.9, 4.3, 7.3), IK_TUNED_WEIGHTS),
    "cylinder": Controller("cylinder", (2.6, 3.0, 4.0)),
}


def controller_named(name: str) -> Controller:
    """Return the controller called ``name``. Raises ValueError naming the known ones."""
    if name not in CONTROLLERS:
        raise ValueError(f"unknown controller '{name}'; expected one of {list(CONTROLLERS)}")
    return CONTROLLERS[name]


CARRY_LIFT_M = 0.45
"""Arm lift while carrying: the object well above the bins' rims."""


def lift(robot: RobotInterface, height_m: float) -> None:
    """Raise the grasp point by ``height_m`` keeping the cylinder posture. Raises MotionTimeout."""
    q = robot.joints()
    robot.move_joints({"arm_lift": min(q["arm_lift"] + height_m, 0.69)})


def face(robot: RobotInterface, xy: np.ndarray, hold_width_m: float | None = None
         ) -> np.ndarray:
    """Turn the base on the spot to face ``xy``; return the commanded delta. ``hold_width_m``
    watches the jaws on the way (``move_base``)."""
    x, y, yaw = robot.base_pose()
    delta = np.array([0.0, 0.0, float(wrap_angle(np.arctan2(xy[1] - y, xy[0] - x) - yaw))])
    robot.move_base(delta, hold_width_m=hold_width_m)
    return delta


def carry_over(robot: RobotInterface, xy: np.ndarray) -> float:
    """Carry whatever is held so that the cylinder axis stands over ``xy``; return the base
    travel in metres. Raises MotionTimeout."""
    robot.move_joints({"arm_lift": CARRY_LIFT_M})
    face(robot, xy)
    return float(np.linalg.norm(align_cylinder(robot, xy)[:2]))


def go_to(robot: RobotInterface, pose: np.ndarray, hold_width_m: float | None = None) -> float:
    """Drive the base to ``pose`` (x, y, yaw) as the tracker believes it; return the travel.
    ``hold_width_m`` watches the jaws on the way (``move_base``)."""
    face(robot, pose[:2], hold_width_m)
    delta = between_planar(robot.base_pose(), pose)
    robot.move_base((delta[0], delta[1], 0.0), hold_width_m=hold_width_m)
    robot.move_base((0.0, 0.0, float(wrap_angle(pose[2] - robot.base_pose()[2]))),
                    hold_width_m=hold_width_m)
    return float(np.hypot(delta[0], delta[1]))
