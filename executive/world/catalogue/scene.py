"""Scenes: which objects go where on the workspace floor, drawn from a seed."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from ...robot.site import CLASSES, workspace_bounds
from .objects import MACHINE_SHOP, ObjectSpec

if TYPE_CHECKING:
    from ..world import World

MARGIN_M = 0.12
"""Keep objects this far inside the workspace edge."""
LARGEST_FIRST_TRIES = 8


def choose_machine_shop(per_class: int, rng: np.random.Generator) -> list[ObjectSpec]:
    """Return ``per_class`` distinct machine-shop objects of each class, drawn from ``rng``.

    Raises ValueError when a class has fewer than ``per_class`` objects.
    """
    chosen = []
    for cls in CLASSES:
        members = [o for o in MACHINE_SHOP if o.cls == cls]
        if per_class > len(members):
            raise ValueError(f"class '{cls}' has {len(members)} objects, {per_class} asked for")
        chosen += [members[i] for i in rng.choice(len(members), per_class, replace=False)]
    return chosen


def scatter(world: World, specs: Sequence[ObjectSpec], rng: np.random.Generator,
            spacing_m: float = 0.05, settle_s: float = 1.0) -> list[int]:
    """Place ``specs`` singulated at random positions and yaws on the workspace floor.

    Objects keep ``spacing_m`` between their bounding circles. They are placed in the order
    given; when that leaves no room for one, the largest are placed first instead, drawn again
    up to ``LARGEST_FIRST_TRIES`` times (the benchmark's 25 objects need that). Returns the body
    ids, in the order of ``specs``. Raises ValueError when they cannot all be fitted.
    """
    placed = _placements(specs, rng, spacing_m)
    by_size = sorted(range(len(specs)), key=lambda i: -_radius(specs[i]))
    for _ in range(LARGEST_FIRST_TRIES if placed is None else 0):
        largest_first = _placements([specs[i] for i in by_size], rng, spacing_m)
        if largest_first is not None:
            placed = [pose for _, pose in sorted(zip(by_size, largest_first, strict=True))]
            break
    if placed is None:
        raise ValueError(f"no room on the workspace for {len(specs)} objects "
                         f"{spacing_m * 1e3:.0f} mm apart")
    bodies = [world.add_object(spec, x, y, yaw)
              for spec, (x, y, yaw) in zip(specs, placed, strict=True)]
    world.settle(settle_s)
    return bodies


def _radius(spec: ObjectSpec) -> float:
    sx, sy, _ = spec.size_m()
    return 0.5 * float(np.hypot(sx, sy))


def _placements(specs: Sequence[ObjectSpec], rng: np.random.Generator,
                spacing_m: float) -> list[tuple[float, float, float]] | None:
    """Return an (x, y, yaw) for each spec, drawn in order, or None when one finds no room in
    500 draws."""
    (x0, x1), (y0, y1) = workspace_bounds()
    placed: list[tuple[float, float, float]] = []
    poses = []
    for spec in specs:
        radius = _radius(spec)
        for _ in range(500):
            x = rng.uniform(x0 + MARGIN_M + radius, x1 - MARGIN_M - radius)
            y = rng.uniform(y0 + MARGIN_M + radius, y1 - MARGIN_M - radius)
            if all(np.hypot(x - px, y - py) > radius + pr + spacing_m for px, py, pr in placed):
                break
        else:
            return None
        placed.append((x, y, radius))
        poses.append((x, y, float(rng.uniform(-np.pi, np.pi))))
    return poses


def closest_object(label: str | None, length_m: float, width_m: float,
                   height_m: float) -> ObjectSpec:
    """Return the catalogue object most like one seen: of class ``label`` (a benchmark object
    for None), with the footprint (length >= width) and height nearest what was seen."""
    from .objects import BENCHMARK

    pool = [o for o in MACHINE_SHOP if o.cls == label] if label else list(BENCHMARK)
    if not pool:
        raise ValueError(f"no catalogue object of class {label!r}")

    def distance(spec: ObjectSpec) -> float:
        sx, sy, sz = spec.size_m()
        return float(np.hypot(max(sx, sy) - length_m, min(sx, sy) - width_m)
                     + abs(sz - height_m))

    return min(pool, key=distance)


def lay_out(world: World, placements: Sequence[tuple[ObjectSpec, float, float, float]],
            settle_s: float = 1.0) -> list[int]:
    """Place each (spec, x, y, yaw) on the floor, ``yaw`` the direction of the object's longer
    horizontal extent; return the body ids in order."""
    bodies = []
    for spec, x, y, yaw in placements:
        sx, sy, _ = spec.size_m()
        bodies.append(world.add_object(spec, x, y, yaw if sx >= sy else yaw + np.pi / 2))
    world.settle(settle_s)
    return bodies
