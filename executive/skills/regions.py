"""Image regions for perception on a physical sensor's frames (``perception.RECORDED``).

Three rules the simulator's frames do not need and a real sensor's do: where the support surface
extends in the image (objects are looked for only there), a colour test that models the floor's
own colour gradient instead of comparing every pixel with one median colour, and heaps split
where depth steps between neighbouring pixels.
"""

from __future__ import annotations

import cv2
import numpy as np

COLOUR_PERCENTILE = 90
"""The floor's own colour spread: this percentile of its pixels' distance from the model."""
COLOUR_MARGIN = 0.02
"""A pixel is coloured when it differs from the floor model by its spread plus this."""
SATURATED = 250
"""A pixel with a channel at or above this (8-bit) has clipped: its chromaticity is not its
colour's, so a fine threshold does not apply to it."""
MIN_FLOOR_PIXELS = 200
"""With fewer bright floor pixels than this (a black bin) there is no colour to compare with."""
FIT_PIXELS = 20000
"""About how many floor pixels the colour model is fitted to."""
SUPPORT_OPEN_PX = 5
"""The floor's inliers are opened by this before their extent is taken: an object's surface
crossing the plane leaves specks of inliers, not a part of the floor."""
SUPPORT_PART_SHARE = 0.1
"""Parts of the floor (split by the objects on it) at least this share of the largest count."""
RIM_PX = 14
"""The band inside the extent's edge where walls and the background beyond a table's edge rise
into it: cut from the objects before they are told apart, then given back to those it touches."""
RIM_SHARE = 0.5
"""A region with this share of its pixels in the rim is a wall or background, not an object."""


def floor_contrast(rgb: np.ndarray, floor: np.ndarray, minimum: float,
                   min_brightness: float, margin: float = COLOUR_MARGIN
                   ) -> tuple[np.ndarray, float]:
    """Return each pixel's chromaticity distance from a smooth model of the floor's colour, and
    the threshold above which a pixel differs from the floor.

    The model is quadratic in the image coordinates, fitted by trimmed least squares to the
    ``floor`` pixels (boolean mask) bright enough to judge: a lighting gradient across a table is
    the floor's colour, not an object's. The threshold is ``minimum`` or the floor's own spread
    (COLOUR_PERCENTILE of its distances) plus ``margin``, whichever is higher; infinite (no
    pixel is coloured) when fewer than MIN_FLOOR_PIXELS floor pixels are bright. Pixels darker
    than ``min_brightness`` (sum of 8-bit channels) have distance 0.
    """
    total = rgb.astype(np.float32).sum(axis=2)
    chroma = rgb.astype(np.float32) / np.maximum(total, 1.0)[..., None]
    bright = total >= min_brightness
    reference = floor & bright
    if reference.sum() < MIN_FLOOR_PIXELS:
        return np.zeros(rgb.shape[:2]), float("inf")
    h, w = total.shape
    v, u = np.nonzero(reference)
    step = max(1, len(u) // FIT_PIXELS)
    u, v = u[::step], v[::step]
    basis = _quadratic(u / w * 2 - 1, v / h * 2 - 1)
    colours = chroma[v, u].astype(np.float64)
    keep = np.ones(len(u), bool)
    for _ in range(3):  # refit on the best 80 %: a sheet lying on the floor is no part of it
        coef = np.linalg.lstsq(basis[keep], colours[keep], rcond=None)[0]
        residual = np.linalg.norm(basis @ coef - colours, axis=1)
        keep = residual <= np.percentile(residual, 80)
    vv, uu = np.mgrid[0:h, 0:w]
    model = (_quadratic(uu.ravel() / w * 2 - 1, vv.ravel() / h * 2 - 1) @ coef).reshape(h, w, 3)
    contrast = np.linalg.norm(chroma - model, axis=2)
    contrast[~bright] = 0.0
    spread = float(np.percentile(contrast[reference], COLOUR_PERCENTILE))
    return contrast, max(minimum, spread + margin)


def _quadratic(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Return the quadratic basis (N, 6) of coordinates ``x``, ``y`` (N,)."""
    return np.column_stack([np.ones_like(x), x, y, x * x, x * y, y * y])


def support_extent(inliers: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Return the image region (boolean) the support surface spans, and its rim.

    The region is the convex hull of the support's inlier pixels (``inliers``, boolean), after
    an opening and leaving out parts under SUPPORT_PART_SHARE of the largest: objects standing
    on the surface lie inside it; the background beyond a table's edge and a bin's walls do not.
    The rim is the band RIM_PX wide inside its edge (not along the image's edge, where the
    support may run out of view), where those rise into it. Every pixel, and no rim, when no
    inlier is left.
    """
    opened = cv2.morphologyEx(inliers.astype(np.uint8), cv2.MORPH_OPEN,
                              np.ones((SUPPORT_OPEN_PX, SUPPORT_OPEN_PX), np.uint8))
    count, labels, stats, _ = cv2.connectedComponentsWithStats(opened, connectivity=8)
    if count <= 1:
        return np.ones(inliers.shape, bool), np.zeros(inliers.shape, bool)
    areas = stats[1:, cv2.CC_STAT_AREA]
    parts = 1 + np.nonzero(areas >= SUPPORT_PART_SHARE * areas.max())[0]
    v, u = np.nonzero(np.isin(labels, parts))
    hull = cv2.convexHull(np.column_stack([u, v]).astype(np.int32))
    region = np.zeros(inliers.shape, np.uint8)
    cv2.fillConvexPoly(region, hull, 1)
    padded = cv2.copyMakeBorder(region, RIM_PX, RIM_PX, RIM_PX, RIM_PX, cv2.BORDER_REPLICATE)
    size = 2 * RIM_PX + 1
    core = cv2.erode(padded, cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (size, size)))
    core = core[RIM_PX:-RIM_PX, RIM_PX:-RIM_PX]
    return region.astype(bool), region.astype(bool) & ~core.astype(bool)


def on_rim(region: np.ndarray, rim: np.ndarray) -> bool:
    """Return True when RIM_SHARE or more of ``region``'s pixels lie on the support's ``rim``:
    a strip of wall or background along the support's edge."""
    return bool(np.sum(region & rim) >= RIM_SHARE * np.sum(region))


def split_at_steps(mask: np.ndarray, depth_m: np.ndarray, step_m: float, min_area_px: int,
                   cut: np.ndarray | None = None) -> tuple[int, np.ndarray]:
    """Return (count, labels) of ``mask``'s regions (boolean) split where depth steps by more
    than ``step_m`` between 4-neighbours, as ``cv2.connectedComponents`` returns them (label 0
    the background, 1..count-1 regions).

    Of each step the farther pixel is cut, and so are the pixels of ``cut`` (the support's
    rim), so no region crosses a step or joins another through the rim; regions under
    ``min_area_px`` and the cut pixels then join the nearest larger region within RIM_PX, so an
    object keeps its rim and slivers along a steep side are no objects of their own, while a
    strip of wall inside the rim, touching no object, is dropped.
    """
    valid = depth_m > 0
    far = np.zeros(mask.shape, bool) if cut is None else cut.copy()
    for axis in (0, 1):
        a = depth_m[:-1] if axis == 0 else depth_m[:, :-1]
        b = depth_m[1:] if axis == 0 else depth_m[:, 1:]
        both = (valid[:-1] & valid[1:]) if axis == 0 else (valid[:, :-1] & valid[:, 1:])
        step = both & (np.abs(a - b) > step_m)
        first, second = step & (a > b), step & (b > a)
        if axis == 0:
            far[:-1] |= first
            far[1:] |= second
        else:
            far[:, :-1] |= first
            far[:, 1:] |= second
    count, labels = cv2.connectedComponents((mask & ~far).astype(np.uint8), connectivity=4)
    areas = np.bincount(labels.ravel(), minlength=count)
    big = np.nonzero(areas >= min_area_px)[0]
    big = big[big > 0]
    seeds = np.isin(labels, big)
    if not seeds.any():
        return 1, np.zeros(mask.shape, np.int32)
    distance, nearest = cv2.distanceTransformWithLabels((~seeds).astype(np.uint8), cv2.DIST_L2,
                                                        3, labelType=cv2.DIST_LABEL_PIXEL)
    lookup = np.zeros(int(nearest.max()) + 1, np.int32)
    lookup[nearest[seeds]] = labels[seeds]
    joined = np.where(seeds, labels, np.where(mask & (distance <= RIM_PX), lookup[nearest], 0))
    order = np.zeros(count, np.int32)
    order[big] = np.arange(1, len(big) + 1)
    return len(big) + 1, order[joined]
