"""Perception on a recorded frame from any RGB-D camera (``executive perceive``, and ``grasp plan``
without a mask): the mission's segmentation with the recorded-frame settings
(``perception.RECORDED``), its classifier, and the target the mission would choose.

The world frame is the camera pose's when one is given, else the one ``read_frame`` levels on the
fitted support plane. Either way the support plane is fitted, not assumed: its height under the
camera is reported, and a given pose that puts it far from z = 0, or tilts it, is warned about.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from ..geometry import apply
from ..robot.camera import deproject, project
from ..robot.observation import Observation
from .classify import AppearanceClassifier
from .grasping.recorded import RecordedFrame
from .perception import (
    FLOOR_TOLERANCE_M,
    MIN_SUPPORT_SHARE,
    RECORDED,
    SAMPLE_POINTS,
    Detection,
    Plane,
    fit_floor,
    nearest,
    plane_height,
    segment_frame,
    support_grid,
)

FLOOR_HEIGHT_WARN_M = 0.02
"""A given camera pose that puts the support plane further than this from z = 0 is warned of."""
FLOOR_TILT_WARN_DEG = 5.0
"""... or one that tilts it by more than this."""


@dataclass(frozen=True)
class FramePerception:
    """What perception found in a recorded frame."""

    detections: tuple[Detection, ...]
    target: Detection | None
    """The detection the mission would choose: nearest the camera's place on the floor."""
    floor: Plane
    floor_share: float
    """The share of the depth points on the support plane."""
    floor_height_m: float
    """The support plane's height (world z) beneath the camera."""
    floor_tilt_deg: float
    camera_xyz: np.ndarray
    pose_warnings: tuple[str, ...]
    """What the fitted plane says of a given camera pose (height far from z = 0, a tilt)."""
    warnings: tuple[str, ...]
    """Other warnings (no plane holds enough of the points)."""


def perceive_frame(recorded: RecordedFrame, classifier: AppearanceClassifier | None,
                   rng: np.random.Generator) -> FramePerception:
    """Return the objects on the support surface of ``recorded``, labelled by ``classifier``
    when there is one and the frame has colour, the target among them and the support plane.

    Warnings say when a given camera pose puts the plane further than FLOOR_HEIGHT_WARN_M
    from z = 0 or tilts it more than FLOOR_TILT_WARN_DEG (``pose_warnings``), and when no plane
    holds MIN_SUPPORT_SHARE of the points (``warnings``). Raises ValueError when fewer than
    three pixels have depth after filtering.
    """
    frame = recorded.frame
    depth = recorded.depth_m if recorded.depth_m is not None else frame.depth_m
    rgb = recorded.rgb if recorded.rgb is not None else np.zeros((*depth.shape, 3), np.uint8)
    obs = Observation(rgb, depth, frame.intrinsics, frame.T_world_camera, 0.0)
    found = segment_frame(obs, rng, settings=RECORDED)
    detections = found.detections
    if classifier is not None and recorded.rgb is not None:
        detections = [classifier.label(d, recorded.rgb) for d in detections]
    camera = frame.T_world_camera[:3, 3].copy()
    height, tilt, pose_warnings, warnings = _judge_support(recorded, found.floor,
                                                           found.floor_share)
    return FramePerception(tuple(detections), nearest(detections, camera[:2]), found.floor,
                           found.floor_share, height, tilt, camera, tuple(pose_warnings),
                           tuple(warnings))


def check_support(recorded: RecordedFrame, rng: np.random.Generator) -> list[str]:
    """Return the pose warnings ``perceive_frame`` would give about the frame's support plane
    (its height and tilt under a given camera pose), fitting only the plane: for planning on a
    frame with a mask. An empty list when fewer than three pixels have depth."""
    frame = recorded.frame
    depth = recorded.depth_m if recorded.depth_m is not None else frame.depth_m
    valid = depth > 0
    if valid.sum() < 3:
        return []
    image = apply(frame.T_world_camera, deproject(depth, frame.intrinsics))
    points = image[valid.ravel()]
    sample = points[:: max(1, len(points) // SAMPLE_POINTS)]
    floor = fit_floor(sample, rng, RECORDED.ransac_iterations, level_cos=RECORDED.level_cos,
                      support_share=RECORDED.support_share,
                      grid=support_grid(image.reshape(*depth.shape, 3), valid))
    share = float(np.mean(np.abs(floor.height(sample)) < FLOOR_TOLERANCE_M))
    return _judge_support(recorded, floor, share)[2]


def _judge_support(recorded: RecordedFrame, floor: Plane,
                   share: float) -> tuple[float, float, list[str], list[str]]:
    """Return the support plane's height beneath the camera, its tilt (deg), the warnings
    about the camera pose and the others."""
    camera = recorded.frame.T_world_camera[:3, 3]
    height = plane_height(floor, camera[:2])
    tilt = float(np.degrees(np.arccos(min(1.0, float(floor.normal[2])))))
    pose_warnings, warnings = [], []
    if recorded.pose_given and abs(height) > FLOOR_HEIGHT_WARN_M:
        pose_warnings.append(f"the support plane fitted to the depth lies at z = {height:.3f} m "
                        "beneath the camera, not at z = 0: check the camera pose")
    if recorded.pose_given and tilt > FLOOR_TILT_WARN_DEG:
        pose_warnings.append(f"the support plane fitted to the depth is tilted {tilt:.1f} deg in "
                        "the world frame: check the camera pose")
    if share < MIN_SUPPORT_SHARE:
        warnings.append(f"no plane holds {MIN_SUPPORT_SHARE:.0%} of the depth points (the best "
                        f"{share:.0%}): heights are above a guessed support")
    return height, tilt, pose_warnings, warnings


def describe(seen: FramePerception) -> dict:
    """Return what ``executive perceive`` prints: every instance (box in pixels, mask area,
    class, confidence, distance from the camera, centroid, height above the support), the
    target's index, and the support plane."""
    rows = []
    for d in seen.detections:
        rows.append({"box_px": list(d.bbox_px), "area_px": int(d.mask.sum()),
                     "class": d.label, "confidence": round(d.confidence, 3),
                     "distance_m": round(float(np.linalg.norm(d.centroid - seen.camera_xyz)), 4),
                     "centroid_m": [round(float(c), 4) for c in d.centroid],
                     "height_m": round(d.height_m, 4)})
    target = next((i for i, d in enumerate(seen.detections) if d is seen.target), None)
    return {"instances": rows, "target": target,
            "support": {"height_m": round(seen.floor_height_m, 4),
                        "tilt_deg": round(seen.floor_tilt_deg, 2),
                        "share": round(seen.floor_share, 3),
                        "normal": [round(float(v), 4) for v in seen.floor.normal]},
            "warnings": [*seen.pose_warnings, *seen.warnings]}


PALETTE = np.random.default_rng(11).integers(60, 256, size=(64, 3))


def draw(picture: np.ndarray, seen: FramePerception, frame: RecordedFrame) -> np.ndarray:
    """Return ``picture`` (BGR, the frame's size) with every instance drawn: its box, its mask's
    outline and its label in its own colour, the target's box thick and marked at its
    centroid."""
    out = picture.copy()
    k = frame.frame.intrinsics
    for n, d in enumerate(seen.detections):
        colour = tuple(int(c) for c in PALETTE[n % len(PALETTE)])
        contours, _ = cv2.findContours(d.mask.astype(np.uint8), cv2.RETR_EXTERNAL,
                                       cv2.CHAIN_APPROX_SIMPLE)
        cv2.drawContours(out, contours, -1, colour, 1)
        is_target = d is seen.target
        u0, v0, u1, v1 = d.bbox_px
        cv2.rectangle(out, (u0, v0), (u1 - 1, v1 - 1), colour, 3 if is_target else 1)
        text = f"{n} {d.label or ''} {d.confidence:.2f}" if d.label else str(n)
        cv2.putText(out, text + (" TARGET" if is_target else ""), (u0, max(v0 - 4, 10)),
                    cv2.FONT_HERSHEY_SIMPLEX, 0.4, colour, 1, cv2.LINE_AA)
        if is_target:
            camera = frame.frame.camera_points(d.centroid[None])
            u, v = project(camera, k)[0]
            cv2.drawMarker(out, (int(round(u)), int(round(v))), (0, 0, 255), cv2.MARKER_CROSS,
                           14, 2)
    return out
