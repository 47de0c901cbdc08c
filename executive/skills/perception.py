"""Perception: object instances from an RGB-D frame, standing on the floor.

The floor is found by fitting a plane to the depth points (RANSAC), so a small camera
calibration error does not lift the floor into "objects"; what stands more than a few millimetres
above it, or differs from the floor's own colour, inside the workspace and outside the robot's
own footprint, is split into connected regions, one per object (the objects are singulated).
Colour finds what depth noise hides: a 3 mm sheet stands less than two noise sigmas proud.

``segment`` takes its settings as an argument: ``MISSION`` (the default) is the simulator's, on
which the benchmarks' figures rest; ``RECORDED`` is for a physical sensor's frames (``executive
perceive``, ``grasp plan``): the support plane chosen as the surface things rest on, objects kept
to its extent and off the image's edge, a colour test that allows for the floor's own colour
gradient, and heaps split at depth steps (``regions.py``). docs/perception.md has the figures.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import cv2
import numpy as np

from ..geometry import apply
from ..robot.camera import Intrinsics, deproject
from ..robot.observation import Observation
from . import regions
from .signals import DISCARD, Signals

MIN_HEIGHT_M = 0.005
MIN_AREA_PX = 25
MIN_COLOUR_CONTRAST = 0.08
"""Chromaticity distance from the floor's median colour that marks an object pixel: bare floor
and mats stay under 0.055 in the `hsr` and `workshop` realities, the teal sheet is at 0.29."""
MIN_BRIGHTNESS = 60
"""Pixels darker than this (sum of 8-bit channels) have too noisy a chromaticity to judge."""
MAX_CLIPPED_SHARE = 0.02
"""Above this share of clipped floor pixels the adaptive colour test keeps to
MIN_COLOUR_CONTRAST."""
ROBOT_CLEARANCE_M = 0.32
"""Points this close to the base centre belong to the robot itself."""
FLOOR_TOLERANCE_M = 0.006
"""Points this near the fitted floor are its inliers."""
BENEATH_M = 0.018
"""A point this far below a candidate plane is evidence that the plane is no support."""
MAX_BENEATH_SHARE = 0.05
"""A support has at most this share of the image beneath it, away from the image's edge."""
SAMPLE_POINTS = 4000
"""About how many depth points the floor is fitted to."""


@dataclass(frozen=True)
class SegmentSettings:
    """How ``segment`` finds objects. ``MISSION`` is the simulator's (every new rule off);
    ``RECORDED`` turns on what a physical sensor's frames need."""

    ransac_iterations: int = 60
    level_cos: float = 0.95
    """The floor's normal is within acos(level_cos) of the world's z (0.95: ~18 deg)."""
    support_share: float | None = None
    """None: the floor is the plane with most inliers. A share: among the planes with at least
    that share of the best plane's inliers, the one with most inliers of those with little
    beneath them inside the image (``_support``): the surface things rest on rather than the
    top of a large object on it (a heap's box)."""
    support_extent: bool = False
    """Objects only inside the convex hull of the floor's inliers in the image: not the
    background beyond a table's edge, nor a bin's walls."""
    border_px: int = 0
    """Regions coming this near the image's edge are dropped (the robot's own gripper, an
    object cut by the edge); 0: none is."""
    adaptive_colour: bool = False
    """Compare colours with a smooth model of the floor's own colour, at a threshold raised to
    the floor's own spread (``regions.floor_contrast``), instead of its median colour at
    MIN_COLOUR_CONTRAST."""
    colour_minimum: float = MIN_COLOUR_CONTRAST
    """The adaptive test's lowest threshold; clipped pixels are judged at MIN_COLOUR_CONTRAST
    whatever it is."""
    colour_margin: float = regions.COLOUR_MARGIN
    """The adaptive test's threshold above the floor's own spread."""
    split_step_m: float | None = None
    """Split regions where depth steps by more than this between neighbouring pixels (touching
    objects in a heap); None: no split."""
    min_area_px: int = MIN_AREA_PX


MISSION = SegmentSettings(adaptive_colour=True, colour_minimum=0.012, colour_margin=0.01)
"""The simulator's: grey steel on the grey floor (a sheet offcut, a pile of chips) differs from
it by 0.018-0.026 in chromaticity, under the fixed 0.08 that MIN_COLOUR_CONTRAST sets for a
floor compared with its median colour; the floor's own model leaves a spread under 0.003."""
RECORDED = SegmentSettings(ransac_iterations=400, level_cos=math.cos(math.radians(45.0)),
                           support_share=0.5, support_extent=True, border_px=4,
                           adaptive_colour=True, split_step_m=0.008, min_area_px=80)
"""For frames of a physical sensor: see docs/perception.md for what each rule fixed."""


TOP_BAND_SHARE = 0.25
TOP_BAND_MIN_M = 0.01
"""``top_centre``'s band below an object's top: a quarter of its height, a centimetre at least
(the depth noise on a flat part's top)."""

KeepOut = Callable[[np.ndarray], np.ndarray]
"""A test of floor points (N, 2), world frame: True where no object is to be looked for."""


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
    clipped: bool = False
    """Whether the region may be only part of the object: it reaches the image's edge, or
    meets raised points left out of the search (beyond the workspace's edge, inside the
    robot's footprint, in a kept-out area), so its footprint is at most the object's."""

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
              tolerance_m: float = FLOOR_TOLERANCE_M, level_cos: float = 0.95,
              support_share: float | None = None, grid: np.ndarray | None = None) -> Plane:
    """Return the dominant near-horizontal plane of ``points`` (N, 3), by RANSAC then a
    least-squares refit on its inliers: its normal within acos(``level_cos``) of z.

    With a ``support_share``, the surface things rest on (``_support``): of the planes with at
    least that share of the best count of inliers, the one with most inliers that has little
    beneath it inside the image ``grid`` (H, W, 3 points, NaN where there is no depth; see
    ``support_grid``): not the top of a large object on the real support. Raises ValueError
    with fewer than 3 points.
    """
    if len(points) < 3:
        raise ValueError("a plane needs at least three points")
    best, best_count = Plane(np.array([0.0, 0.0, 1.0]), 0.0), -1
    candidates: list[tuple[int, Plane]] = []
    for _ in range(iterations):
        a, b, c = points[rng.choice(len(points), 3, replace=False)]
        normal = np.cross(b - a, c - a)
        norm = np.linalg.norm(normal)
        if norm < 1e-9:
            continue
        normal = normal / norm * np.sign(normal[2] or 1.0)
        if normal[2] < level_cos:  # the floor is level to within ~18 deg
            continue
        plane = Plane(normal, float(normal @ a))
        count = int(np.sum(np.abs(plane.height(points)) < tolerance_m))
        if support_share is not None:
            candidates.append((count, plane))
        if count > best_count:
            best, best_count = plane, count
    if support_share is not None and candidates:
        best = _support(candidates, support_share * best_count,
                        grid if grid is not None else points[None])
    inliers = points[np.abs(best.height(points)) < tolerance_m]
    if len(inliers) < 3:
        return best
    centre = inliers.mean(axis=0)
    normal = np.linalg.svd(inliers - centre, full_matrices=False)[2][-1]
    normal = normal * np.sign(normal[2])
    return Plane(normal, float(normal @ centre))


GRID_STEP_PX = 4
"""``support_grid`` keeps every this many pixels."""
MAX_SUPPORTS = 8
"""How many distinct candidate planes ``_support`` weighs."""


def support_grid(points: np.ndarray, valid: np.ndarray) -> np.ndarray:
    """Return the image's points (H, W, 3) on a coarse grid for ``fit_floor``, NaN where
    ``valid`` (H, W) is False."""
    grid = points[::GRID_STEP_PX, ::GRID_STEP_PX].astype(np.float64)
    grid[~valid[::GRID_STEP_PX, ::GRID_STEP_PX]] = np.nan
    return grid


def _support(candidates: list[tuple[int, Plane]], min_count: float, grid: np.ndarray) -> Plane:
    """Return the support among candidate planes (inlier count, plane) with at least
    ``min_count`` inliers: the one with most inliers of those under which at most
    MAX_BENEATH_SHARE of the ``grid``'s points lie, by more than BENEATH_M, in regions that do
    not reach the image's edge; else the one with least beneath it.

    What lies beneath a plane out to the image's edge is the background beyond a table's edge;
    what lies beneath it enclosed in the image is the floor around a box whose top the plane is.
    """
    distinct: list[tuple[int, Plane]] = []
    for count, plane in sorted(candidates, key=lambda c: -c[0]):
        if count < min_count or len(distinct) == MAX_SUPPORTS:
            break
        if all(float(plane.normal @ p.normal) < math.cos(math.radians(3.0))
               or abs(plane.offset - p.offset) > 0.01 for _, p in distinct):
            distinct.append((count, plane))
    valid = np.isfinite(grid[..., 0])
    total = max(int(valid.sum()), 1)
    enclosed = []
    for _, plane in distinct:
        height = plane.height(np.where(valid[..., None], grid, 0.0).reshape(-1, 3))
        beneath = (valid & (height.reshape(valid.shape) < -BENEATH_M)).astype(np.uint8)
        _, labels = cv2.connectedComponents(beneath, connectivity=8)
        edge = np.unique(np.concatenate([labels[0], labels[-1], labels[:, 0], labels[:, -1]]))
        enclosed.append(int(np.sum(beneath.astype(bool) & ~np.isin(labels, edge))) / total)
    for (_, plane), share in zip(distinct, enclosed, strict=True):
        if share <= MAX_BENEATH_SHARE:
            return plane
    return distinct[int(np.argmin(enclosed))][1]


@dataclass(frozen=True)
class Segmentation:
    """What ``segment_frame`` found in a frame."""

    detections: list[Detection]
    floor: Plane
    """The fitted floor (the support plane), in the world frame."""
    floor_share: float
    """The share of the sampled depth points within FLOOR_TOLERANCE_M of it."""
    region: np.ndarray = field(repr=False)
    """Where objects were looked for (boolean image): the floor's extent with
    ``SegmentSettings.support_extent``, else every pixel."""


def segment(obs: Observation, workspace: tuple[tuple[float, float], tuple[float, float]],
            base_xy: np.ndarray, rng: np.random.Generator,
            signals: Signals = DISCARD, settings: SegmentSettings = MISSION,
            keep_out: KeepOut | None = None) -> list[Detection]:
    """Return the objects standing on the floor inside ``workspace`` ((x0, x1), (y0, y1)),
    less the floor points ``keep_out`` names (none without it).

    Depth is median-filtered first (the Xtion's noise is per pixel); a region is an object when
    it covers at least MIN_AREA_PX pixels more than MIN_HEIGHT_M above the fitted floor. The
    floor fit and the floor's colour are noted in ``signals`` (``note_floor``). Raises
    ValueError when fewer than three pixels have depth.
    """
    return segment_frame(obs, rng, workspace, base_xy, signals, settings, keep_out).detections


def segment_frame(obs: Observation, rng: np.random.Generator,
                  workspace: tuple[tuple[float, float], tuple[float, float]] | None = None,
                  base_xy: np.ndarray | None = None, signals: Signals = DISCARD,
                  settings: SegmentSettings = MISSION,
                  keep_out: KeepOut | None = None) -> Segmentation:
    """Return the objects on the floor of ``obs`` with the floor they stand on, as ``segment``
    finds them, inside ``workspace``, outside the robot's footprint about ``base_xy`` (None:
    anywhere) and off the floor points ``keep_out`` names. Raises ValueError when fewer than
    three pixels have depth."""
    depth = cv2.medianBlur(obs.depth_m.astype(np.float32), 5).astype(np.float64)
    valid = depth > 0
    points = apply(obs.T_world_camera, deproject(depth, obs.intrinsics)).reshape(
        depth.shape + (3,))
    sample = points[valid][:: max(1, valid.sum() // SAMPLE_POINTS)]
    grid = support_grid(points, valid) if settings.support_share is not None else None
    floor = fit_floor(sample, rng, settings.ransac_iterations, level_cos=settings.level_cos,
                      support_share=settings.support_share, grid=grid)
    height = floor.height(points.reshape(-1, 3)).reshape(depth.shape)
    inside = _inside(points, workspace, base_xy)
    if keep_out is not None:
        inside &= ~keep_out(points[..., :2].reshape(-1, 2)).reshape(inside.shape)
    near_floor = valid & inside & (np.abs(height) < MIN_HEIGHT_M)
    note_floor(signals, floor, sample, obs.rgb[near_floor],
               obs.T_world_camera[:2, 3] if base_xy is None else base_xy)
    if settings.adaptive_colour:
        contrast, threshold = regions.floor_contrast(obs.rgb, near_floor,
                                                     settings.colour_minimum, MIN_BRIGHTNESS,
                                                     settings.colour_margin)
        coloured = contrast > _clipping_aware(threshold, obs.rgb, near_floor)
    else:
        coloured = colour_contrast(obs.rgb, near_floor) > MIN_COLOUR_CONTRAST
    candidate = valid & inside & (height < 0.4)
    left_out = valid & ~inside & (height > MIN_HEIGHT_M) & (height < 0.4)
    region, rim = np.ones(depth.shape, bool), np.zeros(depth.shape, bool)
    if settings.support_extent:
        region, rim = regions.support_extent(valid & (np.abs(height) < FLOOR_TOLERANCE_M))
        candidate &= region
    # Depth noise leaves specks that an opening removes; colour does not, and opening it would
    # cut an object's thin parts (a ring's sides) away.
    raised = cv2.morphologyEx((candidate & (height > MIN_HEIGHT_M)).astype(np.uint8),
                              cv2.MORPH_OPEN, np.ones((3, 3), np.uint8))
    flat = candidate & coloured & (height > -MIN_HEIGHT_M)
    mask = (raised.astype(bool) | flat).astype(np.uint8)
    if settings.split_step_m is None and not settings.support_extent:
        count, labels = cv2.connectedComponents(mask, connectivity=8)
    else:
        step = np.inf if settings.split_step_m is None else settings.split_step_m
        count, labels = regions.split_at_steps(mask.astype(bool), depth, step,
                                               settings.min_area_px,
                                               rim if settings.support_extent else None)
    areas = np.bincount(labels.ravel(), minlength=count)
    detections = []
    for index in range(1, count):
        if areas[index] < settings.min_area_px:
            continue
        region_px = labels == index
        v, u = np.nonzero(region_px)
        if _near_border(u, v, depth.shape, settings.border_px) \
                or (settings.support_extent and regions.on_rim(region_px, rim)):
            continue
        pts = points[region_px]
        top = float(np.percentile(height[region_px], 95))
        detections.append(Detection(region_px, pts, pts.mean(axis=0), top,
                                    (int(u.min()), int(v.min()), int(u.max()) + 1,
                                     int(v.max()) + 1),
                                    clipped=_clipped(region_px, u, v, left_out)))
    share = float(np.mean(np.abs(floor.height(sample)) < FLOOR_TOLERANCE_M))
    return Segmentation(detections, floor, share, region)


def _clipping_aware(threshold: float, rgb: np.ndarray, floor: np.ndarray) -> np.ndarray:
    """Return the colour threshold for each pixel: ``threshold``, but at least
    MIN_COLOUR_CONTRAST for a clipped pixel, and for every pixel when more than
    MAX_CLIPPED_SHARE of the ``floor`` has clipped (an overexposed floor's colour is its clipping,
    and the few pixels that escape it differ from it without being objects)."""
    clipped = rgb.max(axis=2) >= regions.SATURATED
    coarse = max(threshold, MIN_COLOUR_CONTRAST)
    if floor.any() and float(np.mean(clipped[floor])) > MAX_CLIPPED_SHARE:
        return np.full(clipped.shape, coarse)
    return np.where(clipped, coarse, threshold)


def _inside(points: np.ndarray,
            workspace: tuple[tuple[float, float], tuple[float, float]] | None,
            base_xy: np.ndarray | None) -> np.ndarray:
    """Return where ``points`` (H, W, 3) lie inside ``workspace`` and outside the robot's
    footprint about ``base_xy`` (either None: no such limit)."""
    inside = np.ones(points.shape[:2], bool)
    if workspace is not None:
        (x0, x1), (y0, y1) = workspace
        inside = ((points[..., 0] > x0) & (points[..., 0] < x1) & (points[..., 1] > y0)
                  & (points[..., 1] < y1))
    if base_xy is not None:
        inside &= (np.hypot(points[..., 0] - base_xy[0], points[..., 1] - base_xy[1])
                   > ROBOT_CLEARANCE_M)
    return inside


CLIP_MARGIN_PX = 2
"""A region this near the image's edge, or this near a raised point left out of the search,
may continue beyond what was seen."""


def _clipped(region: np.ndarray, u: np.ndarray, v: np.ndarray, left_out: np.ndarray) -> bool:
    """Return True when ``region`` (boolean image, pixels ``u``, ``v``) comes within
    CLIP_MARGIN_PX of the image's edge or of a ``left_out`` pixel."""
    if _near_border(u, v, region.shape, CLIP_MARGIN_PX):
        return True
    m = CLIP_MARGIN_PX
    h, w = region.shape
    v0, v1, u0, u1 = max(v.min() - m, 0), min(v.max() + m + 1, h), max(u.min() - m, 0), \
        min(u.max() + m + 1, w)
    near = cv2.dilate(region[v0:v1, u0:u1].astype(np.uint8), np.ones((2 * m + 1,) * 2, np.uint8))
    return bool((near.astype(bool) & left_out[v0:v1, u0:u1]).any())


def _near_border(u: np.ndarray, v: np.ndarray, shape: tuple[int, ...], margin: int) -> bool:
    """Return True when pixels (u, v) come within ``margin`` pixels of the image's edge."""
    if margin <= 0:
        return False
    h, w = shape[:2]
    return bool(u.min() < margin or v.min() < margin or u.max() >= w - margin
                or v.max() >= h - margin)


LEVELLING_COS = math.cos(math.radians(60.0))
"""Without a camera pose, the support may face the camera up to 60 deg off its optical axis."""
MIN_SUPPORT_SHARE = 0.1
"""A support plane holds at least this share of the depth points, or the frame has none."""
FLIP = np.diag([1.0, -1.0, -1.0, 1.0])
"""The optical frame turned about x: z towards the camera, y up the image."""


def levelled_pose(depth_m: np.ndarray, intrinsics: Intrinsics, rng: np.random.Generator,
                  settings: SegmentSettings = RECORDED) -> np.ndarray | None:
    """Return T_world_camera of a world levelled on the support plane fitted to ``depth_m``
    (metres, holes as 0): z along the plane's normal towards the camera, the plane at z = 0,
    the origin on it beneath the camera, x along the image's rows. The plane is chosen as
    ``fit_floor`` chooses it with ``settings``, facing the camera to within 60 deg.

    Returns None when fewer than three pixels have depth or the best plane holds under
    MIN_SUPPORT_SHARE of the points (no support in view). Never raises for finite depths.
    """
    valid = np.isfinite(depth_m) & (depth_m > 0)
    if valid.sum() < 3:
        return None
    image = apply(FLIP, deproject(np.where(valid, depth_m, 0.0), intrinsics))
    points = image[valid.ravel()]
    sample = points[:: max(1, len(points) // SAMPLE_POINTS)]
    plane = fit_floor(sample, rng, settings.ransac_iterations, level_cos=LEVELLING_COS,
                      support_share=settings.support_share,
                      grid=support_grid(image.reshape(*depth_m.shape, 3), valid))
    share = float(np.mean(np.abs(plane.height(sample)) < FLOOR_TOLERANCE_M))
    height_m = -plane.offset  # the camera, at the origin, above the plane
    normal = plane.normal
    along = np.array([1.0, 0.0, 0.0]) - normal[0] * normal
    if share < MIN_SUPPORT_SHARE or not height_m > 0 or np.linalg.norm(along) < 1e-6:
        return None
    x = along / np.linalg.norm(along)
    T_flip_world = np.eye(4)
    T_flip_world[:3, :3] = np.column_stack([x, np.cross(normal, x), normal])
    T_flip_world[:3, 3] = -height_m * normal
    return np.linalg.inv(T_flip_world) @ FLIP


def plane_height(plane: Plane, xy: np.ndarray) -> float:
    """Return the height z at which ``plane`` crosses the vertical line through ``xy``."""
    n = plane.normal
    return float((plane.offset - n[0] * xy[0] - n[1] * xy[1]) / n[2])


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


def top_centre(detection: Detection) -> np.ndarray:
    """Return the floor position (x, y) of the detection's top: the mean of its points within
    TOP_BAND_SHARE of its height (TOP_BAND_MIN_M at least) below its top. Seen from aside, a
    tall object's mean point leans towards its near side and along the mixed pixels its depth
    edge trails away from the camera (a 0.18 m can's by 6 cm at 1.1 m); its top does neither.
    For a flat object it is the mean point."""
    z = detection.points[:, 2]
    if len(z) < 3:
        return detection.centroid[:2].copy()
    low, top = np.percentile(z, [2, 98])
    band = max(TOP_BAND_SHARE * (top - low), TOP_BAND_MIN_M)
    return detection.footprint[z >= top - band].mean(axis=0)


def span_along(detection: Detection, theta: float) -> float:
    """Return the detection's extent (metres, 2nd to 98th percentile of its points) along the
    floor direction at angle ``theta``: how wide the jaws see it across their axis."""
    if len(detection.points) < 2:
        return 0.0
    along = detection.footprint @ np.array([np.cos(theta), np.sin(theta)])
    return float(np.percentile(along, 98) - np.percentile(along, 2))


def largest_span(detection: Detection, directions: int = 12) -> float:
    """Return the detection's largest extent (metres) on the floor: the widest ``span_along``
    over ``directions`` directions evenly spread over half a turn."""
    if len(detection.points) < 2:
        return 0.0
    theta = np.linspace(0.0, np.pi, directions, endpoint=False)
    along = detection.footprint @ np.stack([np.cos(theta), np.sin(theta)])
    low, high = np.percentile(along, [2, 98], axis=0)
    return float(np.max(high - low))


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
