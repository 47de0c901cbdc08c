"""Perception: object instances from an RGB-D frame, standing on the floor.

The floor is found by fitting a plane to the depth points (RANSAC), so a small camera
calibration error does not lift the floor into "objects"; what stands more than a few millimetres
above it, or differs from the floor's own colour, inside the workspace and outside the robot's
own footprint, is split into connected regions, one per object (the objects are singulated).
Colour finds what depth noise hides: a 3 mm sheet stands less than two noise sigmas proud.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import cv2
import numpy as np

from ..geometry import apply
from ..robot.camera import deproject
from ..robot.observation import Observation
from .signals import DISCARD, Signals

MIN_HEIGHT_M = 0.005
MIN_AREA_PX = 25
MIN_COLOUR_CONTRAST = 0.08
"""Chromaticity distance from the floor's median colour that marks an object pixel: bare floor
and mats stay under 0.055 in the `hsr` and `workshop` realities, the teal sheet is at 0.29."""
MIN_BRIGHTNESS = 60
"""Pixels darker than this (sum of 8-bit channels) have too noisy a chromaticity to judge."""
ROBOT_CLEARANCE_M = 0.32
"""Points this close to the base centre belong to the robot itself."""


@dataclass(frozen=True)
class Detection:
    """One object instance seen in a frame. Positions are in the world frame the robot
    believes (tracker base pose and encoders)."""

    mask: np.ndarray = field(repr=False)
    points: np.ndarray = field(repr=False)
    centroid: np.ndarray
    height_m: float
    bbox_px: tuple[int, int, int, int]
    label: str | None = None
    confidence: float = 0.0
    posterior: tuple[float, ...] | None = None
    """The classifier's probability of each class, in its order, for this view alone."""
    track: int | None = None
    """The id of the object's track once the view is associated (``tracking.TrackBook``)."""

    def with_label(self, label: str, confidence: float,
                   posterior: tuple[float, ...] | None = None) -> Detection:
        """Return a copy carrying a class label, its confidence and the view's posterior."""
        return replace(self, label=label, confidence=confidence, posterior=posterior)

    def with_track(self, track: int) -> Detection:
        """Return a copy carrying its track's id."""
        return replace(self, track=track)

    @property
    def footprint(self) -> np.ndarray:
        """Return the (N, 2) floor-plane coordinates of the object's points."""
        return self.points[:, :2]


@dataclass(frozen=True)
class Plane:
    """A plane n . x = d with unit normal n pointing up."""

    normal: np.ndarray
    offset: float

    def height(self, points: np.ndarray) -> np.ndarray:
        """Return each point's signed height above the plane."""
        return points @ self.normal - self.offset


def fit_floor(points: np.ndarray, rng: np.random.Generator, iterations: int = 60,
              tolerance_m: float = 0.006) -> Plane:
    """Return the dominant near-horizontal plane of ``points`` (N, 3), by RANSAC then a
    least-squares refit on its inliers. Raises ValueError with fewer than 3 points."""
    if len(points) < 3:
        raise ValueError("a plane needs at least three points")
    best, best_count = Plane(np.array([0.0, 0.0, 1.0]), 0.0), -1
    for _ in range(iterations):
        a, b, c = points[rng.choice(len(points), 3, replace=False)]
        normal = np.cross(b - a, c - a)
        norm = np.linalg.norm(normal)
        if norm < 1e-9:
            continue
        normal = normal / norm * np.sign(normal[2] or 1.0)
        if normal[2] < 0.95:  # the floor is level to within ~18 deg
            continue
        plane = Plane(normal, float(normal @ a))
        count = int(np.sum(np.abs(plane.height(points)) < tolerance_m))
        if count > best_count:
            best, best_count = plane, count
    inliers = points[np.abs(best.height(points)) < tolerance_m]
    if len(inliers) < 3:
        return best
    centre = inliers.mean(axis=0)
    normal = np.linalg.svd(inliers - centre, full_matrices=False)[2][-1]
    normal = normal * np.sign(normal[2])
    return Plane(normal, float(normal @ centre))


def segment(obs: Observation, workspace: tuple[tuple[float, float], tuple[float, float]],
            base_xy: np.ndarray, rng: np.random.Generator,
            signals: Signals = DISCARD) -> list[Detection]:
    """Return the objects standing on the floor inside ``workspace`` ((x0, x1), (y0, y1)).

    Depth is median-filtered first (the Xtion's noise is per pixel); a region is an object when
    it covers at least MIN_AREA_PX pixels more than MIN_HEIGHT_M above the fitted floor. The
    floor fit and the floor's colour are noted in ``signals`` (``note_floor``).
    """
    depth = cv2.medianBlur(obs.depth_m.astype(np.float32), 5).astype(np.float64)
    valid = depth > 0
    points = apply(obs.T_world_camera, deproject(depth, obs.intrinsics)).reshape(
        depth.shape + (3,))
    sample = points[valid][:: max(1, valid.sum() // 4000)]
    floor = fit_floor(sample, rng)
    height = floor.height(points.reshape(-1, 3)).reshape(depth.shape)
    (x0, x1), (y0, y1) = workspace
    inside = ((points[..., 0] > x0) & (points[..., 0] < x1) & (points[..., 1] > y0)
              & (points[..., 1] < y1)
              & (np.hypot(points[..., 0] - base_xy[0], points[..., 1] - base_xy[1])
                 > ROBOT_CLEARANCE_M))
    near_floor = valid & inside & (np.abs(height) < MIN_HEIGHT_M)
    note_floor(signals, floor, sample, obs.rgb[near_floor], base_xy)
    coloured = colour_contrast(obs.rgb, near_floor) > MIN_COLOUR_CONTRAST
    candidate = valid & inside & (height < 0.4)
    # Depth noise leaves specks that an opening removes; colour does not, and opening it would
    # cut an object's thin parts (a ring's sides) away.
    raised = cv2.morphologyEx((candidate & (height > MIN_HEIGHT_M)).astype(np.uint8),
                              cv2.MORPH_OPEN, np.ones((3, 3), np.uint8))
    flat = candidate & coloured & (height > -MIN_HEIGHT_M)
    mask = (raised.astype(bool) | flat).astype(np.uint8)
    count, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    detections = []
    for index in range(1, count):
        if stats[index, cv2.CC_STAT_AREA] < MIN_AREA_PX:
            continue
        region = labels == index
        pts = points[region]
        u, v, w, h = (int(stats[index, k]) for k in (cv2.CC_STAT_LEFT, cv2.CC_STAT_TOP,
                                                       cv2.CC_STAT_WIDTH, cv2.CC_STAT_HEIGHT))
        top = float(np.percentile(height[region], 95))
        detections.append(Detection(region, pts, pts.mean(axis=0), top, (u, v, u + w, v + h)))
    return detections


def note_floor(signals: Signals, floor: Plane, sample: np.ndarray, floor_rgb: np.ndarray,
               base_xy: np.ndarray, tolerance_m: float = 0.006) -> None:
    """Note the fitted floor: ``floor_residual_mm`` (RMS height of the fit's inliers),
    ``floor_tilt_deg`` (its normal from vertical), ``floor_height_mm`` (its height under the
    base), and ``floor_rgb_mean`` / ``floor_rgb_std`` of the bare floor's pixels."""
    heights = floor.height(sample)
    inliers = heights[np.abs(heights) < tolerance_m]
    signals.note("floor_residual_mm", 1e3 * float(np.sqrt(np.mean(inliers**2)))
                 if len(inliers) else float("nan"))
    signals.note("floor_tilt_deg", np.degrees(np.arccos(min(1.0, float(floor.normal[2])))))
    at_base = np.array([base_xy[0], base_xy[1], 0.0])
    signals.note("floor_height_mm", -1e3 * float(floor.height(at_base[None])[0]), 2)
    if len(floor_rgb):
        signals.note("floor_rgb_mean", floor_rgb.mean(axis=0), 2)
        signals.note("floor_rgb_std", floor_rgb.std(axis=0), 2)


def footprint(detection: Detection) -> tuple[float, float, float]:
    """Return the detection's footprint on the floor: its length and width along its principal
    axes (metres, the 2nd to 98th percentile of its points) and the long axis' yaw (radians,
    in [-pi/2, pi/2))."""
    xy = detection.footprint - detection.footprint.mean(axis=0)
    if len(xy) < 3:
        return 0.0, 0.0, 0.0
    _, vectors = np.linalg.eigh(np.cov(xy.T))
    axes = xy @ vectors[:, ::-1]
    spans = np.percentile(axes, 98, axis=0) - np.percentile(axes, 2, axis=0)
    yaw = float(np.arctan2(vectors[1, -1], vectors[0, -1]))
    yaw = (yaw + np.pi / 2) % np.pi - np.pi / 2
    return float(spans[0]), float(spans[1]), yaw


def span_along(detection: Detection, theta: float) -> float:
    """Return the detection's extent (metres, 2nd to 98th percentile of its points) along the
    floor direction at angle ``theta``: how wide the jaws see it across their axis."""
    if len(detection.points) < 2:
        return 0.0
    along = detection.footprint @ np.array([np.cos(theta), np.sin(theta)])
    return float(np.percentile(along, 98) - np.percentile(along, 2))


def colour_contrast(rgb: np.ndarray, floor: np.ndarray) -> np.ndarray:
    """Return each pixel's chromaticity distance from the median chromaticity of the pixels
    in ``floor`` (a boolean mask); 0 for pixels too dark to judge. Chromaticity (each channel
    over their sum) ignores brightness, so shading and a dimmer light do not count."""
    total = rgb.astype(np.float32).sum(axis=2, keepdims=True)
    chroma = rgb / np.maximum(total, 1.0)
    if not floor.any():
        return np.zeros(rgb.shape[:2])
    reference = np.median(chroma[floor], axis=0)
    contrast = np.linalg.norm(chroma - reference, axis=2)
    contrast[total[..., 0] < MIN_BRIGHTNESS] = 0.0
    return contrast


def nearest(detections: list[Detection], xy: np.ndarray) -> Detection | None:
    """Return the detection whose centroid is nearest ``xy`` on the floor, or None."""
    if not detections:
        return None
    return min(detections, key=lambda d: float(np.hypot(*(d.centroid[:2] - xy))))


def missing_fraction(obs: Observation) -> float:
    """Return the fraction of pixels with no depth in the central half of the image."""
    h, w = obs.depth_m.shape
    centre = obs.depth_m[h // 4 : 3 * h // 4, w // 4 : 3 * w // 4]
    return float(np.mean(centre <= 0))
