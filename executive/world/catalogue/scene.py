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

    Objects keep ``spacing_m`` between their bounding circles. Returns the body ids, in the
    order of ``specs``. Raises ValueError when they cannot all be fitted.
    """
    (x0, x1), (y0, y1) = workspace_bounds()
    placed: list[tuple[float, float, float]] = []
    bodies = []
    for spec in specs:
        sx, sy, _ = spec.size_m()
        radius = 0.5 * float(np.hypot(sx, sy))
        for _ in range(500):
            x = rng.uniform(x0 + MARGIN_M + radius, x1 - MARGIN_M - radius)
            y = rng.uniform(y0 + MARGIN_M + radius, y1 - MARGIN_M - radius)
            if all(np.hypot(x - px, y - py) > radius + pr + spacing_m for px, py, pr in placed):
                break
        else:
            raise ValueError(f"no room left on the workspace for '{spec.id}'")
        placed.append((x, y, radius))
        bodies.append(world.add_object(spec, x, y, float(rng.uniform(-np.pi, np.pi))))
    world.settle(settle_s)
    return bodies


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
