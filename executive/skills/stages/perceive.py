"""Perceive: survey the workspace from home and label every object standing on its floor."""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from ...geometry import apply
from ...robot.camera import project
from ...robot.contract import RobotInterface
from ...robot.observation import Observation
from ...robot.site import in_a_bin_footprint, in_workspace, on_workspace, workspace_bounds
from .. import control
from ..classify import AppearanceClassifier
from ..failures import SkillFailure
from ..perception import ROBOT_CLEARANCE_M, Detection, KeepOut, missing_fraction, segment
from ..signals import DISCARD, Signals

SURVEY_TILT_DEG = 34.0
"""Optical axis from vertical for the survey view from home: the whole workspace in view."""
DEPTH_HOLE_FRACTION = 0.2
"""A frame missing depth over more of its centre than this is unusable."""
SKIPPED_RADIUS_M = 0.1
"""Without tracks, detections this close to an object given up on are that object."""
CLOSE_TILT_DEG = 14.0
"""Optical axis from vertical for a close view down past the graspable cylinder."""
SWEEP_POSES = ((0.0, -0.95, 1.0, -0.95, np.pi / 2), (0.0, 0.95, 1.0, 0.95, -np.pi / 2))
"""The final sweep's viewpoints, as (waypoint x, y, then pose x, y, yaw): beside the workspace,
0.35 m out from its edge, facing across it, reached around its near edge so the base drives
over no part of it."""
IN_VIEW_MARGIN_PX = 12
"""A point this near the image's edge may show only part of an object: not counted as seen."""
LOOK_AROUND_M = 0.4
"""A view of a place off the workspace (where a part fell on the way to a bin) looks for
objects this far around it."""
BIN_WALL_PIXELS_M = 0.015
"""Such a view keeps out the bins and this much around their outer walls, where the walls'
flying pixels stand."""
OUT_OF_REACH_M = 0.05
"""Such a view leaves out an object with any point this near a bin's outer walls: the hand
cannot come down nearer a wall than its palm's half width and a finger's thickness."""
OFF_WORKSPACE_MIN_PIXELS = 80
"""Such a view leaves out objects smaller than this: a close view shows specks of some 50
pixels along its bottom edge, where the floor meets the base's shadow; a 3 cm clump of chips
covers 200 or more."""


@dataclass(frozen=True)
class Scene:
    """What a survey found: labelled detections and the frame they came from."""

    detections: tuple[Detection, ...]
    observation: Observation


def survey_posture(tilt_deg: float = SURVEY_TILT_DEG) -> dict[str, float]:
    """Return the arm-up, head-down posture for a view ``tilt_deg`` from vertical."""
    return {**control.LOOK, "head_tilt": -np.deg2rad(90.0 - tilt_deg)}


def search_area(xy: np.ndarray | None = None
                ) -> tuple[tuple[tuple[float, float], tuple[float, float]], KeepOut | None]:
    """Return where a view looks for objects, as a floor box and the points kept out of it:
    the workspace, or, for a point ``xy`` off it, the floor within LOOK_AROUND_M of it less
    the workspace (the survey's) and the bins with BIN_WALL_PIXELS_M about their walls."""
    if xy is None or on_workspace(xy):
        return workspace_bounds(), None
    x, y = float(xy[0]), float(xy[1])

    def keep_out(points: np.ndarray) -> np.ndarray:
        return in_workspace(points) | in_a_bin_footprint(points, BIN_WALL_PIXELS_M)

    return ((x - LOOK_AROUND_M, x + LOOK_AROUND_M), (y - LOOK_AROUND_M, y + LOOK_AROUND_M)), \
        keep_out


def pickable_off_workspace(found: Sequence[Detection]) -> list[Detection]:
    """Return the detections of ``found`` (a view off the workspace) that may be parts to pick
    up: OFF_WORKSPACE_MIN_PIXELS large at least, and no point within OUT_OF_REACH_M of a bin's
    outer walls."""
    return [d for d in found if int(d.mask.sum()) >= OFF_WORKSPACE_MIN_PIXELS
            and not in_a_bin_footprint(d.footprint, OUT_OF_REACH_M).any()]


def survey(robot: RobotInterface, classifier: AppearanceClassifier, rng: np.random.Generator,
           tilt_deg: float = SURVEY_TILT_DEG, signals: Signals = DISCARD,
           around: np.ndarray | None = None) -> Scene:
    """Capture a frame from the posture ``tilt_deg`` from vertical and return every labelled
    object in it (perhaps none) inside ``search_area(around)`` (off the workspace, those
    ``pickable_off_workspace``). Notes the frame's missing depth (``central_hole_fraction``,
    ``invalid_depth_fraction``) and the floor (``perception.note_floor``) in ``signals``.

    Raises SkillFailure camera.depth_hole when the frame is missing depth in its centre.
    """
    robot.move_joints(survey_posture(tilt_deg))
    obs = robot.capture()
    hole = missing_fraction(obs)
    signals.note("central_hole_fraction", hole)
    signals.note("invalid_depth_fraction", float(np.mean(obs.depth_m <= 0)))
    if hole > DEPTH_HOLE_FRACTION:
        raise SkillFailure("camera.depth_hole",
                           f"{hole:.0%} of the central image has no depth")
    region, keep_out = search_area(around)
    found = segment(obs, region, robot.base_pose()[:2], rng, signals, keep_out=keep_out)
    if keep_out is not None:
        found = pickable_off_workspace(found)
    return Scene(tuple(classifier.label(d, obs.rgb) for d in found), obs)


def look(robot: RobotInterface, classifier: AppearanceClassifier, rng: np.random.Generator,
         ignore: Sequence[np.ndarray] = (), tilt_deg: float = SURVEY_TILT_DEG,
         signals: Signals = DISCARD, around: np.ndarray | None = None) -> Scene:
    """Return the labelled objects of a ``survey`` (of the area ``around`` names), less those
    near ``ignore``.

    Raises SkillFailure camera.depth_hole when the frame is missing depth in its centre, and
    perceive.empty when no object is seen.
    """
    scene = survey(robot, classifier, rng, tilt_deg, signals, around)
    found = [d for d in scene.detections
             if all(np.hypot(*(d.centroid[:2] - p[:2])) > SKIPPED_RADIUS_M for p in ignore)]
    if not found:
        raise SkillFailure("perceive.empty", "no object stands on the workspace floor")
    return Scene(tuple(found), scene.observation)


def look_closer(robot: RobotInterface, classifier: AppearanceClassifier,
                rng: np.random.Generator, xy: np.ndarray, signals: Signals = DISCARD) -> Scene:
    """Stand the graspable cylinder over ``xy`` and look down at it from close: a second
    viewpoint on a place the survey should have seen something at, or could not see (off
    the workspace, where a part fell on the way to a bin: the base turns to face it first,
    since the way there may pass the bins). Returns the labelled objects in view inside
    ``search_area(xy)`` (perhaps none); raises SkillFailure camera.depth_hole as ``survey``."""
    xy = np.asarray(xy, dtype=float)[:2]
    robot.move_joints(control.LOOK)
    if not on_workspace(xy):
        control.face(robot, xy)
    control.align_cylinder(robot, xy)
    return survey(robot, classifier, rng, CLOSE_TILT_DEG, signals, xy)


def sweep_views(robot: RobotInterface) -> Iterator[None]:
    """Drive the base to each viewpoint of SWEEP_POSES in turn, yielding at each: the
    workspace seen across, from its sides, nearer than from home. Raises MotionTimeout."""
    for wx, wy, x, y, yaw in SWEEP_POSES:
        robot.move_joints(control.LOOK)
        control.go_to(robot, np.array([wx, wy, 0.0]))
        control.go_to(robot, np.array([x, y, yaw]))
        robot.localise()  # two metres from the last fix: see the objects where they are
        yield
        control.go_to(robot, np.array([wx, wy, 0.0]))


def in_view(obs: Observation, base_xy: np.ndarray) -> Callable[[np.ndarray], bool]:
    """Return a test of whether a world point lies where ``obs`` could show an object: in
    the image (with a margin), in front of the camera, on the workspace and outside the
    robot's own footprint."""
    camera_from_world = np.linalg.inv(obs.T_world_camera)
    (x0, x1), (y0, y1) = workspace_bounds()
    h, w = obs.depth_m.shape

    def visible(p: np.ndarray) -> bool:
        if not (x0 < p[0] < x1 and y0 < p[1] < y1):
            return False
        if np.hypot(p[0] - base_xy[0], p[1] - base_xy[1]) < ROBOT_CLEARANCE_M + 0.05:
            return False
        pc = apply(camera_from_world, np.asarray(p, dtype=float)[None])[0]
        if pc[2] <= 0.05:
            return False
        u, v = project(pc[None], obs.intrinsics)[0]
        return IN_VIEW_MARGIN_PX <= u < w - IN_VIEW_MARGIN_PX and \
            IN_VIEW_MARGIN_PX <= v < h - IN_VIEW_MARGIN_PX

    return visible
