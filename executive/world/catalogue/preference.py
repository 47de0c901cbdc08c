"""The ``preference`` set: hand tools made of a handle and a head, for learning where an operator
prefers a tool to be grasped.

Five families, ``FAMILIES``: a scoop (an open pan), a ladle (a round bowl), a brush (a block
across the handle), a spatula (a thin blade on a neck) and a hammer (a dense head across the
handle). Each tool lies flat on the floor: the handle along the object's -x side, the head on
the +x side, both touching the floor. Handle and head of one tool share one colour, so only
geometry tells them apart: a preference for the handle cannot be read off the colour.

``PREFERENCE`` holds one nominal tool per family (the middle of each family's ranges).
``preference_variant`` draws a tool of a family at random sizes, proportions, mass and colour
within that family's ranges, so that benchmarks can test on tools never seen in training.

The handle's geometry is ground truth for the scripted operator (``world.oracle``) and never
leaves the world: ``handle_of`` reads it back from a spec, whose first part is always the
handle (a lying cylinder, or a box along x for the brush).

Every tool weighs at most 1.2 kg, has at most 16 parts, and its handle is at most 32 mm across,
well inside the gripper's 135 mm throw.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from .shapes import ObjectSpec, Part, box, cylinder, cylinder_x, make_spec, ring_z, slab

FAMILIES = ("scoop", "ladle", "brush", "spatula", "hammer")
PREFIX = "pref_"
"""Every preference tool's id starts with this, then its family."""
WALL_M = 0.004
"""Wall and plate thickness of the scoop's pan and the ladle's bowl."""

_RANGES: dict[str, dict[str, tuple[float, float]]] = {
    "scoop": {"handle_r": (0.010, 0.015), "handle_len": (0.10, 0.16), "pan_len": (0.08, 0.12),
              "pan_width": (0.07, 0.10), "wall_h": (0.025, 0.045), "mass": (0.15, 0.35)},
    "ladle": {"handle_r": (0.006, 0.010), "handle_len": (0.15, 0.22), "bowl_r": (0.035, 0.055),
              "bowl_h": (0.025, 0.045), "mass": (0.12, 0.30)},
    "brush": {"handle_hw": (0.010, 0.016), "handle_h": (0.016, 0.024),
              "handle_len": (0.12, 0.20), "head_len": (0.04, 0.06), "head_width": (0.10, 0.15),
              "head_h": (0.025, 0.040), "mass": (0.15, 0.40)},
    "spatula": {"handle_r": (0.009, 0.014), "handle_len": (0.11, 0.16),
                "neck_len": (0.03, 0.05), "blade_len": (0.08, 0.11),
                "blade_width": (0.06, 0.09), "blade_t": (0.004, 0.006), "mass": (0.08, 0.20)},
    "hammer": {"handle_r": (0.011, 0.016), "handle_len": (0.18, 0.26), "head_len": (0.025, 0.035),
               "head_width": (0.09, 0.12), "head_h": (0.030, 0.036), "head_density": (4.0, 8.0),
               "mass": (0.40, 0.90)},
}
"""Each family's size ranges (metres; mass in kilograms; the hammer head's density relative to
its handle). Variants draw each uniformly; the nominal tool takes the middle."""

_NOMINAL_COLOUR = {"scoop": (0.90, 0.90, 0.87), "ladle": (0.70, 0.72, 0.75),
                   "brush": (0.55, 0.38, 0.22), "spatula": (0.20, 0.22, 0.25),
                   "hammer": (0.75, 0.30, 0.15)}
COLOUR_RANGE = (0.2, 0.9)
"""A variant's colour: each channel uniform in this range, the same for handle and head."""
FRICTION_RANGE = (0.5, 0.8)


@dataclass(frozen=True)
class Handle:
    """A tool's handle in its object frame: the axis from ``start`` (where it meets the head) to
    ``end`` (its free end), and its ``radius`` (for a flat handle, its half-width across)."""

    start: tuple[float, float, float]
    end: tuple[float, float, float]
    radius: float

    @property
    def length_m(self) -> float:
        """The handle's length along its axis."""
        return math.dist(self.start, self.end)


# -- building --------------------------------------------------------------------------------


def _scoop(d: dict[str, float]) -> tuple[list[Part], list[float] | None]:
    r, length, a, w, h = d["handle_r"], d["handle_len"], d["pan_len"], d["pan_width"], \
        d["wall_h"]
    t = WALL_M
    parts = [cylinder_x(r, length, (-length / 2, 0.0, r)),
             slab(0.0, -w / 2, a, w / 2, t),
             box(t / 2, w / 2, h / 2, (t / 2, 0.0, h / 2)),
             box(a / 2, t / 2, h / 2, (a / 2, w / 2 - t / 2, h / 2)),
             box(a / 2, t / 2, h / 2, (a / 2, -(w / 2 - t / 2), h / 2))]
    return parts, None


def _ladle(d: dict[str, float]) -> tuple[list[Part], list[float] | None]:
    r, length, radius, h = d["handle_r"], d["handle_len"], d["bowl_r"], d["bowl_h"]
    walls = [Part(q.shape, q.size, (q.pos[0] + radius, q.pos[1], q.pos[2] + h / 2), q.rpy)
             for q in ring_z(radius - WALL_M / 2, WALL_M, h)]
    bottom = cylinder(radius, WALL_M, (radius, 0.0, WALL_M / 2))
    return [cylinder_x(r, length, (-length / 2, 0.0, r)), bottom, *walls], None


def _brush(d: dict[str, float]) -> tuple[list[Part], list[float] | None]:
    hw, hh, length = d["handle_hw"], d["handle_h"], d["handle_len"]
    a, b, h = d["head_len"], d["head_width"], d["head_h"]
    bristles = 0.4 * h
    return [box(length / 2, hw, hh / 2, (-length / 2, 0.0, hh / 2)),
            box(a / 2 - 0.003, b / 2 - 0.003, bristles / 2, (a / 2, 0.0, bristles / 2)),
            box(a / 2, b / 2, (h - bristles) / 2, (a / 2, 0.0, bristles + (h - bristles) / 2))
            ], None


def _spatula(d: dict[str, float]) -> tuple[list[Part], list[float] | None]:
    r, length, neck, blade = d["handle_r"], d["handle_len"], d["neck_len"], d["blade_len"]
    width, t = d["blade_width"], d["blade_t"]
    return [cylinder_x(r, length, (-length / 2, 0.0, r)),
            slab(0.0, -0.007, neck, 0.007, t),
            slab(neck, -width / 2, neck + blade, width / 2, t)], None


def _hammer(d: dict[str, float]) -> tuple[list[Part], list[float] | None]:
    r, length, a, b, h = d["handle_r"], d["handle_len"], d["head_len"], d["head_width"], \
        d["head_h"]
    parts = [cylinder_x(r, length, (-length / 2, 0.0, r)),
             box(a / 2, b / 2, h / 2, (a / 2, 0.0, h / 2))]
    return parts, [1.0, d["head_density"]]


_BUILDERS = {"scoop": _scoop, "ladle": _ladle, "brush": _brush, "spatula": _spatula,
             "hammer": _hammer}


def _tool(object_id: str, name: str, family: str, dims: dict[str, float],
          rgb: tuple[float, float, float], friction: float) -> ObjectSpec:
    parts, densities = _BUILDERS[family](dims)
    return make_spec(object_id, name, parts, dims["mass"], friction, rgb, cls="tool",
                     densities=densities)


def _check_family(family: str) -> None:
    if family not in FAMILIES:
        raise ValueError(f"unknown tool family {family!r}; expected one of {FAMILIES}")


def nominal_tool(family: str) -> ObjectSpec:
    """Return the nominal tool of ``family`` (every size at the middle of its range).
    Raises ValueError for an unknown family."""
    _check_family(family)
    dims = {k: (lo + hi) / 2 for k, (lo, hi) in _RANGES[family].items()}
    return _tool(f"{PREFIX}{family}", family, family, dims, _NOMINAL_COLOUR[family], 0.6)


def preference_variant(family: str, rng: np.random.Generator) -> ObjectSpec:
    """Return a tool of ``family`` with sizes, mass, friction and colour drawn uniformly within
    the family's ranges from ``rng``; the same generator state gives the same tool. Its id is
    ``pref_<family>_<six digits drawn first>``. Raises ValueError for an unknown family."""
    _check_family(family)
    tag = int(rng.integers(1_000_000))
    dims = {k: float(rng.uniform(lo, hi)) for k, (lo, hi) in _RANGES[family].items()}
    rgb = tuple(float(c) for c in rng.uniform(*COLOUR_RANGE, 3))
    friction = float(rng.uniform(*FRICTION_RANGE))
    return _tool(f"{PREFIX}{family}_{tag:06d}", f"{family} variant {tag:06d}", family, dims,
                 rgb, friction)


def preference() -> tuple[ObjectSpec, ...]:
    """Return the nominal tool of each family, in ``FAMILIES`` order."""
    return tuple(nominal_tool(f) for f in FAMILIES)


# -- reading a tool back ---------------------------------------------------------------------


def family_of(spec: ObjectSpec) -> str:
    """Return the family of a preference tool. Raises ValueError for any other object."""
    if spec.id.startswith(PREFIX):
        family = spec.id[len(PREFIX):].split("_")[0]
        if family in FAMILIES:
            return family
    raise ValueError(f"{spec.id} is not a preference tool")


def handle_of(spec: ObjectSpec) -> Handle:
    """Return the handle of a preference tool, in its object frame (ground truth: for the
    scripted operator only). Raises ValueError for an object that is not a preference tool."""
    family_of(spec)
    part, head = spec.parts[0], spec.parts[1]
    rotation = Rotation.from_euler("xyz", part.rpy).as_matrix()  # Rz Ry Rx, pybullet's order
    if part.shape == "cylinder":
        axis, half, radius = rotation[:, 2], part.size[1] / 2, part.size[0]
    else:
        axis, half, radius = rotation[:, 0], part.size[0], part.size[1]
    centre = np.asarray(part.pos)
    ends = [centre - half * axis, centre + half * axis]
    if np.linalg.norm(ends[0] - head.pos) > np.linalg.norm(ends[1] - head.pos):
        ends.reverse()
    start, end = ((float(e[0]), float(e[1]), float(e[2])) for e in ends)
    return Handle(start, end, float(radius))
