"""A scripted stand-in for a human operator who prefers tools grasped by the handle.

It reads ground truth (a preference tool's handle and its true pose), so it lives in the world
and only tests, data generation and benchmarks use it: a skill never sees it. Its rules:

* **good / bad.** A grasp is good when its centre, on the floor plane, lies on the handle (within
  the handle's radius plus ``LATERAL_TOLERANCE_M`` of its axis) and inside the middle of its
  length (not in the last ``END_MARGIN`` = 15 % of the length at either end), and its jaw axis
  is within ``MAX_ANGLE_DEG`` = 30 degrees of perpendicular to the handle's axis.
* **score** in [0, 1]: ``exp(-d / (SCORE_LENGTH_FRACTION * L)) * cos(a)**2``, where ``d`` is the
  floor distance from the grasp centre to the handle's middle, ``L`` the handle's length and
  ``a`` the jaw axis's angle off perpendicular to the handle; zero when the centre is off the
  handle (beyond its radius plus tolerance, or past either end). With a fraction of 0.25, every
  good grasp scores at least ``exp(-1.4) * 0.75``, about 0.18; across the middle it scores 1.
* **correction** (dx, dy, dtheta), world frame, metres and radians: zero for a good grasp (the
  operator accepts it); otherwise the move to the nearest ideal grasp: centre on the handle's
  axis at the nearest point of its middle 70 %, jaws exactly across the handle. ``dtheta`` is
  wrapped to (-pi/2, pi/2], a parallel jaw turned by pi being the same grasp.
* **first object**: the tool whose family comes first in ``FIRST_CHOICE_ORDER``; among tools of
  one family, the one nearest the reference point (where the robot stands).

Grasp heights are ignored: the rules are about where on the floor plane the jaws close and how
they are turned. ``ToolScene`` sets tools on a bare floor (a ``Heap`` set down at given poses),
renders them, and reads their true poses for the operator.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pybullet as p

from ...robot.camera import XTION, Intrinsics
from ..camera import render
from ..catalogue.preference import family_of, handle_of
from ..catalogue.shapes import ObjectSpec
from ..reality import Reality
from .heap import Heap

END_MARGIN = 0.15
"""The share of the handle's length at either end where a grasp is not good."""
MAX_ANGLE_DEG = 30.0
"""The largest angle off perpendicular to the handle for a good grasp."""
LATERAL_TOLERANCE_M = 0.003
"""How far beyond the handle's radius, across its axis, a grasp centre still counts as on it."""
SCORE_LENGTH_FRACTION = 0.25
"""The score's length scale as a share of the handle's length."""
FIRST_CHOICE_ORDER = ("scoop", "ladle", "spatula", "brush", "hammer")
"""The order in which the operator picks tool families first."""
MIN_GOOD_SCORE = math.exp(-(0.5 - END_MARGIN) / SCORE_LENGTH_FRACTION) \
    * math.cos(math.radians(MAX_ANGLE_DEG)) ** 2
"""The lowest score of a grasp on the handle's axis judged good (about 0.18)."""


def wrap_half_turn(angle: np.ndarray | float) -> np.ndarray:
    """Return ``angle`` (radians) wrapped to (-pi/2, pi/2]."""
    return math.pi / 2 - np.mod(math.pi / 2 - np.asarray(angle, dtype=float), math.pi)


@dataclass(frozen=True)
class ObjectPose:
    """An object's true pose on the floor: its frame's position (x, y, z) and yaw (radians)."""

    x: float
    y: float
    z: float
    yaw: float

    @classmethod
    def from_frame(cls, position: Sequence[float], quaternion: Sequence[float]) -> ObjectPose:
        """Return the pose of an object frame at ``position`` turned by ``quaternion``
        (x, y, z, w): the yaw is the heading of the frame's x axis on the floor."""
        R = np.array(p.getMatrixFromQuaternion(list(quaternion))).reshape(3, 3)
        return cls(float(position[0]), float(position[1]), float(position[2]),
                   float(math.atan2(R[1, 0], R[0, 0])))

    def to_world(self, points: np.ndarray) -> np.ndarray:
        """Return object-frame ``points`` (N, 2 or 3) as world floor points (N, 2)."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        pts = np.asarray(points, dtype=float)[:, :2]
        return np.column_stack([self.x + c * pts[:, 0] - s * pts[:, 1],
                                self.y + s * pts[:, 0] + c * pts[:, 1]])


@dataclass(frozen=True)
class Judgement:
    """The operator's view of N grasps on one tool: ``good`` (N,), ``score`` (N,) in [0, 1] and
    ``correction`` (N, 3) as (dx, dy, dtheta)."""

    good: np.ndarray
    score: np.ndarray
    correction: np.ndarray


class ScriptedOperator:
    """A scripted operator that prefers tools grasped across the middle of the handle; the
    rules are in this module's docstring. Grasps are world-frame (x, y, z, theta) rows, theta
    the jaw axis's heading on the floor."""

    def __init__(self, end_margin: float = END_MARGIN, max_angle_deg: float = MAX_ANGLE_DEG,
                 lateral_tolerance_m: float = LATERAL_TOLERANCE_M,
                 score_length_fraction: float = SCORE_LENGTH_FRACTION,
                 family_order: Sequence[str] = FIRST_CHOICE_ORDER) -> None:
        """Raises ValueError for an end margin outside [0, 0.5) or a non-positive angle or
        length scale."""
        if not 0 <= end_margin < 0.5 or max_angle_deg <= 0 or score_length_fraction <= 0:
            raise ValueError("end_margin must be in [0, 0.5), max_angle_deg and "
                             "score_length_fraction positive")
        self.end_margin = end_margin
        self.max_angle = math.radians(max_angle_deg)
        self.lateral_tolerance_m = lateral_tolerance_m
        self.score_length_fraction = score_length_fraction
        self.family_order = tuple(family_order)

    def judge(self, grasps: np.ndarray, spec: ObjectSpec, pose: ObjectPose) -> Judgement:
        """Return the operator's judgement of ``grasps`` (N, 4 or one row of 4) on the tool
        ``spec`` lying at ``pose``. Raises ValueError for an object that is not a preference
        tool or grasps that are not rows of four numbers."""
        g = np.atleast_2d(np.asarray(grasps, dtype=float))
        if g.ndim != 2 or g.shape[1] != 4:
            raise ValueError(f"grasps must be rows of (x, y, z, theta), got shape {g.shape}")
        handle = handle_of(spec)
        start, end = pose.to_world(np.array([handle.start, handle.end]))
        axis = end - start
        length = float(np.linalg.norm(axis))
        axis /= length
        offset = g[:, :2] - start
        t = offset @ axis / length
        lateral = np.abs(offset @ np.array([-axis[1], axis[0]]))
        heading = math.atan2(axis[1], axis[0])
        off_perpendicular = np.abs(wrap_half_turn(g[:, 3] - heading - math.pi / 2))
        on_handle = (t >= 0) & (t <= 1) & (lateral <= handle.radius + self.lateral_tolerance_m)
        margin = self.end_margin - 1e-9
        good = on_handle & (t >= margin) & (t <= 1 - margin) \
            & (off_perpendicular <= self.max_angle + 1e-9)
        middle = (start + end) / 2
        distance = np.linalg.norm(g[:, :2] - middle, axis=1)
        score = np.where(on_handle, np.exp(-distance / (self.score_length_fraction * length))
                         * np.cos(off_perpendicular) ** 2, 0.0)
        target = start + np.clip(t, self.end_margin, 1 - self.end_margin)[:, None] * length \
            * axis
        correction = np.column_stack([target - g[:, :2],
                                      wrap_half_turn(heading + math.pi / 2 - g[:, 3])])
        correction[good] = 0.0
        return Judgement(good, score.astype(float), correction)

    def order(self, tools: Sequence[tuple[ObjectSpec, ObjectPose]],
              reference_xy: Sequence[float] = (0.0, 0.0)) -> list[int]:
        """Return the indices of ``tools`` in the order the operator would pick them: by
        family in ``family_order`` (families not in it last), then nearest ``reference_xy``
        first. Raises ValueError for an object that is not a preference tool."""
        def key(n: int) -> tuple[int, float]:
            spec, pose = tools[n]
            family = family_of(spec)
            rank = self.family_order.index(family) if family in self.family_order \
                else len(self.family_order)
            return rank, math.hypot(pose.x - reference_xy[0], pose.y - reference_xy[1])
        return sorted(range(len(tools)), key=key)

    def first_choice(self, tools: Sequence[tuple[ObjectSpec, ObjectPose]],
                     reference_xy: Sequence[float] = (0.0, 0.0)) -> int:
        """Return the index in ``tools`` of the tool the operator picks first. Raises
        ValueError when ``tools`` is empty or holds an object that is not a preference tool."""
        if not tools:
            raise ValueError("no tool to choose from")
        return self.order(tools, reference_xy)[0]


@dataclass(frozen=True)
class ToolView:
    """One rendered view of a tool scene: RGB (H, W, 3) uint8 and depth (H, W) metres as the
    sensor reports them, and the true segmentation (body ids, -1 for background)."""

    rgb: np.ndarray
    depth_m: np.ndarray
    segmentation: np.ndarray


class ToolScene(Heap):
    """Tools set down on a bare floor at ``placements`` ((x, y, yaw) each) and left to settle,
    with their true poses for the scripted operator."""

    def __init__(self, specs: Sequence[ObjectSpec],
                 placements: Sequence[tuple[float, float, float]],
                 rng: np.random.Generator, settle_s: float = 0.5) -> None:
        super().__init__(specs, rng, settle_s, placements)

    def pose(self, body: int) -> ObjectPose:
        """Return the true pose of the tool ``body``'s object frame (its centre of mass
        corrected by the spec's offset). Raises KeyError for a body not in the scene."""
        spec = self.spec_of[body]
        com, quaternion = p.getBasePositionAndOrientation(body, physicsClientId=self._client)
        R = np.array(p.getMatrixFromQuaternion(quaternion)).reshape(3, 3)
        return ObjectPose.from_frame(np.asarray(com) - R @ np.asarray(spec.com_offset),
                                     quaternion)

    def tilt_deg(self, body: int) -> float:
        """Return how far the tool ``body``'s up axis leans from vertical (0 when flat)."""
        _, quaternion = p.getBasePositionAndOrientation(body, physicsClientId=self._client)
        R = np.array(p.getMatrixFromQuaternion(quaternion)).reshape(3, 3)
        return math.degrees(math.acos(min(1.0, abs(R[2, 2]))))

    def rgbd(self, T_world_camera: np.ndarray, reality: Reality,
             k: Intrinsics = XTION) -> ToolView:
        """Return one rendered view from ``T_world_camera`` with the reality's depth and colour
        effects applied (drawing from the effects' own streams)."""
        frame = render(self._client, k, T_world_camera, 0.0)
        return ToolView(reality.rgb(frame.rgb), reality.depth(frame.depth_m, k),
                        frame.segmentation)
