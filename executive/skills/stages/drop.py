"""Drop: lower the object to just above the bin's rim and open the jaws."""

from __future__ import annotations

from collections.abc import Sequence

import cv2
import numpy as np

from ...geometry import apply
from ...robot.camera import deproject
from ...robot.contract import RobotInterface
from ...robot.hsr import MAX_THROW_M
from ...robot.observation import Observation
from ...robot.site import in_a_bin_footprint
from .. import control
from ..failures import SkillFailure
from ..perception import Detection, segment
from ..signals import DISCARD, Signals
from .perceive import CLOSE_TILT_DEG, survey_posture

DROP_HEIGHT_M = 0.26
"""Grasp-point height when the jaws open over a bin (rims stand 0.18 m high)."""
BESIDE_BIN_M = 0.4
"""The release check looks at the floor this far around the bin's centre."""
BIN_MARGIN_M = 0.04
"""Points this near a bin's outer walls are taken for the bin: the base's and the camera's
errors, and the walls' flying pixels, put a few centimetres of it outside its true place."""
BESIDE_BIN_MIN_PIXELS = 60
"""A blob this large outside every bin, once an opening has removed the thin slivers that depth
noise leaves along the walls, is an object on the floor (a 3 cm part is ~150 pixels there)."""


def drop(robot: RobotInterface, signals: Signals = DISCARD) -> float:
    """Lower the held object to just above the bin's rim, open the jaws and let it fall;
    return the jaw width reached. Notes ``release_width_mm`` (the jaws once open) and
    ``reopenings`` (how many times they had to be opened again).

    A jaw that did not open (the object wedged between the pads) is opened again after a
    small lift, up to three times.
    """
    robot.move_joints({"arm_lift": control.cylinder_lift(robot, DROP_HEIGHT_M)})
    width = robot.command_gripper(MAX_THROW_M)
    reopenings = 0
    for _ in range(3):
        if width > MAX_THROW_M - 0.01:
            break
        control.lift(robot, 0.02)
        robot.command_gripper(width - 0.01)
        width = robot.command_gripper(MAX_THROW_M)
        reopenings += 1
    signals.note("release_width_mm", 1e3 * width, 2)
    signals.note("reopenings", reopenings)
    robot.wait(1.0)
    robot.move_joints({"arm_lift": control.CARRY_LIFT_M})
    return width


def check_release(robot: RobotInterface, bin_xy: np.ndarray, rng: np.random.Generator,
                  signals: Signals = DISCARD) -> None:
    """Look down past the graspable cylinder, still over the bin, at the floor around it.
    Notes ``beside_bin_objects``: how many objects lie on the floor outside every bin there.

    Raises SkillFailure drop.outside_bin when there is one: the object missed its bin (or
    bounced out of it), and only this look can tell, since the jaws opened either way.
    """
    robot.move_joints(survey_posture(CLOSE_TILT_DEG))
    obs = robot.capture()
    x, y = np.asarray(bin_xy, dtype=float)[:2]
    region = ((x - BESIDE_BIN_M, x + BESIDE_BIN_M), (y - BESIDE_BIN_M, y + BESIDE_BIN_M))
    blobs = beside_bins(obs, segment(obs, region, robot.base_pose()[:2], rng))
    signals.note("beside_bin_objects", len(blobs))
    if blobs:
        where = blobs[0]
        raise SkillFailure("drop.outside_bin", f"an object lies on the floor beside the bins at "
                           f"({where[0]:.2f}, {where[1]:.2f}) m after the release")


def beside_bins(obs: Observation, found: Sequence[Detection]) -> list[np.ndarray]:
    """Return the floor position (x, y) of each blob of ``found`` pixels lying outside every
    bin's walls (less BIN_MARGIN_M) and at least BESIDE_BIN_MIN_PIXELS large after an
    opening, largest first."""
    if not found:
        return []
    mask = np.logical_or.reduce([d.mask for d in found])
    points = apply(obs.T_world_camera, deproject(obs.depth_m, obs.intrinsics)).reshape(
        mask.shape + (3,))
    outside = mask & ~in_a_bin_footprint(points[..., :2].reshape(-1, 2),
                                         BIN_MARGIN_M).reshape(mask.shape)
    opened = cv2.morphologyEx(outside.astype(np.uint8), cv2.MORPH_OPEN,
                              np.ones((5, 5), np.uint8))
    count, labels, stats, _ = cv2.connectedComponentsWithStats(opened)
    blobs = [(stats[i, cv2.CC_STAT_AREA], points[labels == i][:, :2].mean(axis=0))
             for i in range(1, count) if stats[i, cv2.CC_STAT_AREA] >= BESIDE_BIN_MIN_PIXELS]
    return [xy for _, xy in sorted(blobs, key=lambda b: -b[0])]
