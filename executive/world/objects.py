"""A procedural catalogue of the objects the HSR clears from the floor, and how to spawn them.

Every object is a rigid union of primitive parts (boxes, cylinders, spheres), so no mesh files
are needed. Two sets are held:

* ``MACHINE_SHOP``: 40 everyday workshop objects, 8 in each of the five ``CLASSES``. Colour tells
  the classes apart: tools are dark metal (some with a dark red or amber tint), tubes are white,
  blue or green, boxes are cardboard tan or battery-box orange, 3D prints are magenta, pink or
  purple PLA, and scrap is rusty brown or bare light-grey metal.
* ``BENCHMARK``: 25 graded test objects. Level 1 is basic shapes, level 2 adversarial contours,
  level 3 hard cases (thin, tiny, heavy, slippery, irregular).

Object frame: z up, the object in its natural resting pose (flat things lie flat), the origin at
the centroid of the parts (uniform density, so also the nominal centre of mass). All lengths are
metres, masses kilograms, angles radians. Every object fits a parallel-jaw gripper with a 135 mm
opening across some horizontal direction and weighs at most 1.2 kg.
"""

import difflib
import math
from collections.abc import Sequence
from dataclasses import dataclass

import pybullet as p

CLASSES = ("tool", "tube", "box", "3d_print", "scrap")
SHAPES = ("box", "cylinder", "sphere")
MAX_PARTS = 16
"""pybullet keeps only the first 16 shapes of a compound (silently), so no object has more."""

SPINNING_FRICTION = 0.002
ROLLING_FRICTION = 0.0005

_ORIGIN = (0.0, 0.0, 0.0)
_SIZE_LEN = {"box": 3, "cylinder": 2, "sphere": 1}
_HALF_PI = math.pi / 2
_COS30 = math.cos(math.pi / 6)


# -- data ------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Part:
    """One primitive of an object, placed in the object frame.

    ``size`` is, for a box, its half extents (hx, hy, hz); for a cylinder, (radius, length) with
    the axis along the part's local z; for a sphere, (radius,).
    """

    shape: str
    size: tuple[float, ...]
    pos: tuple[float, float, float] = _ORIGIN
    rpy: tuple[float, float, float] = _ORIGIN

    def __post_init__(self) -> None:
        if self.shape not in SHAPES:
            raise ValueError(f"unknown part shape {self.shape!r}; expected one of {SHAPES}")
        if len(self.size) != _SIZE_LEN[self.shape] or min(self.size) <= 0:
            raise ValueError(f"a {self.shape} needs {_SIZE_LEN[self.shape]} positive sizes, "
                             f"got {self.size}")
        if len(self.pos) != 3 or len(self.rpy) != 3:
            raise ValueError(f"pos and rpy need three numbers, got {self.pos} and {self.rpy}")


@dataclass(frozen=True)
class ObjectSpec:
    """What an object is, what it is made of and how it behaves physically.

    Machine-shop objects have ``cls`` (one of ``CLASSES``) and no ``level``; benchmark objects
    have ``level`` (1, 2 or 3) and no ``cls``.
    """

    id: str
    name: str
    cls: str | None
    level: int | None
    parts: tuple[Part, ...]
    mass_kg: float
    friction: float
    rgba: tuple[float, float, float, float]

    def __post_init__(self) -> None:
        if (self.cls is None) == (self.level is None):
            raise ValueError(f"{self.id}: exactly one of cls and level must be set")
        if self.cls is not None and self.cls not in CLASSES:
            raise ValueError(f"{self.id}: unknown class {self.cls!r}; expected one of {CLASSES}")
        if self.level is not None and self.level not in (1, 2, 3):
            raise ValueError(f"{self.id}: level must be 1, 2 or 3, got {self.level}")
        if not 1 <= len(self.parts) <= MAX_PARTS:
            raise ValueError(f"{self.id}: needs 1 to {MAX_PARTS} parts, got {len(self.parts)}")
        if self.mass_kg <= 0 or self.friction < 0:
            raise ValueError(f"{self.id}: mass must be positive and friction non-negative")
        if len(self.rgba) != 4 or not all(0 <= c <= 1 for c in self.rgba):
            raise ValueError(f"{self.id}: rgba needs four numbers in [0, 1], got {self.rgba}")

    def size_m(self) -> tuple[float, float, float]:
        """Return the (x, y, z) extents of the axis-aligned box bounding all parts.

        Rotated boxes and spheres are bounded exactly; a cylinder is bounded by the box of its
        rotated local bounds, which is exact for axis-aligned and horizontal cylinders and
        matches what pybullet's getAABB reports.
        """
        lo, hi = _bounds(self.parts)
        return (hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2])

    @property
    def min_width_m(self) -> float:
        """The smallest horizontal extent (x or y): what a parallel jaw must span at least."""
        sx, sy, _ = self.size_m()
        return min(sx, sy)


# -- geometry --------------------------------------------------------------------------------


def _rotation(rpy: Sequence[float]) -> tuple[tuple[float, float, float], ...]:
    """Return the rotation matrix Rz(yaw) Ry(pitch) Rx(roll), pybullet's Euler convention."""
    cr, sr = math.cos(rpy[0]), math.sin(rpy[0])
    cp, sp = math.cos(rpy[1]), math.sin(rpy[1])
    cy, sy = math.cos(rpy[2]), math.sin(rpy[2])
    return (
        (cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr),
        (sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr),
        (-sp, cp * sr, cp * cr),
    )


def _local_half_extents(part: Part) -> tuple[float, float, float]:
    """Return the half extents of a part's bounding box in its own frame."""
    if part.shape == "box":
        return (part.size[0], part.size[1], part.size[2])
    if part.shape == "cylinder":
        return (part.size[0], part.size[0], part.size[1] / 2)
    return (part.size[0],) * 3


def _part_bounds(part: Part) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Return the (min, max) corners of a part's axis-aligned bounding box in the object frame."""
    if part.shape == "sphere":
        half = (part.size[0],) * 3
    else:
        rot, local = _rotation(part.rpy), _local_half_extents(part)
        half = tuple(sum(abs(rot[i][j]) * local[j] for j in range(3)) for i in range(3))
    return (tuple(c - h for c, h in zip(part.pos, half, strict=True)),
            tuple(c + h for c, h in zip(part.pos, half, strict=True)))


def _bounds(parts: Sequence[Part]) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Return the (min, max) corners of the box bounding all ``parts``."""
    corners = [_part_bounds(part) for part in parts]
    lo = tuple(min(c[0][i] for c in corners) for i in range(3))
    hi = tuple(max(c[1][i] for c in corners) for i in range(3))
    return lo, hi


def _volume(part: Part) -> float:
    """Return a part's volume in cubic metres."""
    if part.shape == "box":
        return 8 * part.size[0] * part.size[1] * part.size[2]
    if part.shape == "cylinder":
        return math.pi * part.size[0] ** 2 * part.size[1]
    return 4 / 3 * math.pi * part.size[0] ** 3


def _centroid(parts: Sequence[Part]) -> tuple[float, float, float]:
    """Return the volume-weighted centre of ``parts`` (overlaps counted twice)."""
    total = sum(_volume(part) for part in parts)
    x, y, z = (sum(_volume(part) * part.pos[i] for part in parts) / total for i in range(3))
    return (x, y, z)


def _centred(parts: Sequence[Part]) -> tuple[Part, ...]:
    """Return ``parts`` shifted so that their centroid is the origin."""
    c = _centroid(parts)
    return tuple(Part(part.shape, part.size, (part.pos[0] - c[0], part.pos[1] - c[1],
                                              part.pos[2] - c[2]), part.rpy) for part in parts)


# -- part helpers ----------------------------------------------------------------------------


def _box(hx: float, hy: float, hz: float, pos: Sequence[float] = _ORIGIN,
         rpy: Sequence[float] = _ORIGIN) -> Part:
    """A box with half extents (hx, hy, hz)."""
    return Part("box", (hx, hy, hz), tuple(pos), tuple(rpy))


def _cyl(radius: float, length: float, pos: Sequence[float] = _ORIGIN,
         rpy: Sequence[float] = _ORIGIN) -> Part:
    """A cylinder, upright unless rotated."""
    return Part("cylinder", (radius, length), tuple(pos), tuple(rpy))


def _cyl_x(radius: float, length: float, pos: Sequence[float], yaw: float = 0.0) -> Part:
    """A lying cylinder whose axis is along x (turned by ``yaw`` about z)."""
    return _cyl(radius, length, pos, (0.0, _HALF_PI, yaw))


def _cyl_y(radius: float, length: float, pos: Sequence[float]) -> Part:
    """A lying cylinder whose axis is along y."""
    return _cyl(radius, length, pos, (_HALF_PI, 0.0, 0.0))


def _sphere(radius: float, pos: Sequence[float]) -> Part:
    """A sphere."""
    return Part("sphere", (radius,), tuple(pos))


def _hex_z(circumradius: float, height: float, pos: Sequence[float] = _ORIGIN) -> tuple[Part, ...]:
    """An upright hexagonal prism: the union of three boxes turned by 0, 60 and 120 degrees."""
    hy = circumradius * _COS30
    return tuple(_box(circumradius / 2, hy, height / 2, pos, (0.0, 0.0, k * math.pi / 3))
                 for k in range(3))


def _hex_x(circumradius: float, length: float, pos: Sequence[float]) -> tuple[Part, ...]:
    """A hexagonal prism lying along x on one of its flats (a screwdriver or file handle)."""
    hz = circumradius * _COS30
    return tuple(_box(length / 2, circumradius / 2, hz, pos, (k * math.pi / 3, 0.0, 0.0))
                 for k in range(3))


def _ring_z(mid_radius: float, wall: float, height: float, n: int = 8) -> tuple[Part, ...]:
    """An upright polygonal ring of ``n`` wall boxes around the z axis."""
    half_side = (mid_radius + wall / 2) * math.tan(math.pi / n)
    return tuple(_box(wall / 2, half_side, height / 2,
                      (mid_radius * math.cos(a), mid_radius * math.sin(a), 0.0), (0.0, 0.0, a))
                 for a in (2 * math.pi * k / n for k in range(n)))


def _ring_x(mid_radius: float, wall: float, length: float, n: int = 8) -> tuple[Part, ...]:
    """A lying polygonal tube of ``n`` wall boxes around the x axis, resting on a flat."""
    half_side = (mid_radius + wall / 2) * math.tan(math.pi / n)
    return tuple(_box(length / 2, half_side, wall / 2,
                      (0.0, -mid_radius * math.sin(a), mid_radius * math.cos(a)), (a, 0.0, 0.0))
                 for a in (2 * math.pi * k / n for k in range(n)))


def _slab(x0: float, y0: float, x1: float, y1: float, thickness: float) -> Part:
    """A box spanning [x0, x1] x [y0, y1] in plan, standing on z = 0."""
    return _box((x1 - x0) / 2, (y1 - y0) / 2, thickness / 2,
                ((x0 + x1) / 2, (y0 + y1) / 2, thickness / 2))


def _bar(x0: float, y0: float, x1: float, y1: float, width: float, thickness: float) -> Part:
    """A box of ``width`` from (x0, y0) to (x1, y1) in plan, standing on z = 0."""
    length = math.hypot(x1 - x0, y1 - y0)
    return _box(length / 2, width / 2, thickness / 2, ((x0 + x1) / 2, (y0 + y1) / 2, thickness / 2),
                (0.0, 0.0, math.atan2(y1 - y0, x1 - x0)))


def _lidded(lx: float, ly: float, lz: float, lid: float) -> tuple[Part, ...]:
    """A box of outer size (lx, ly, lz) on the floor whose top ``lid`` overhangs by 1 mm."""
    body = _box(lx / 2 - 0.001, ly / 2 - 0.001, (lz - lid) / 2, (0.0, 0.0, (lz - lid) / 2))
    cover = _box(lx / 2, ly / 2, lid / 2, (0.0, 0.0, lz - lid / 2))
    return (body, cover)


def _obj(object_id: str, name: str, parts: Sequence[Part], mass_kg: float, friction: float,
         rgba: Sequence[float], cls: str | None = None, level: int | None = None) -> ObjectSpec:
    """An ObjectSpec whose parts are centred on their centroid; ``rgba`` may omit alpha."""
    colour = tuple(rgba) + (1.0,) * (4 - len(rgba))
    return ObjectSpec(object_id, name, cls, level, _centred(parts), mass_kg, friction, colour)


# -- machine shop: tools ---------------------------------------------------------------------


def _screwdriver(handle_r: float, handle_len: float, shaft_r: float, shaft_len: float,
                 tip: Part) -> tuple[Part, ...]:
    """A hex handle along -x from the origin and a steel shaft along +x, lying on a flat."""
    axis_z = handle_r * _COS30
    return (*_hex_x(handle_r, handle_len, (-handle_len / 2, 0.0, axis_z)),
            _cyl_x(handle_r * 0.55, 0.012, (0.006, 0.0, axis_z)),
            _cyl_x(shaft_r, shaft_len, (shaft_len / 2, 0.0, axis_z)),
            Part(tip.shape, tip.size, (shaft_len + tip.pos[0], 0.0, axis_z), tip.rpy))


def _open_end_wrench() -> tuple[Part, ...]:
    """A 13/10 mm open-end spanner: a flat handle and a two-pronged jaw at each end."""
    z = 0.0045
    return (_box(0.05, 0.007, 0.003, (0.0, 0.0, z)),
            _box(0.006, 0.013, z, (0.056, 0.0, z)),
            _box(0.009, 0.0045, z, (0.071, 0.0105, z)),
            _box(0.009, 0.0045, z, (0.071, -0.0105, z)),
            _box(0.005, 0.011, z, (-0.055, 0.0, z)),
            _box(0.0075, 0.0035, z, (-0.0675, 0.0085, z)),
            _box(0.0075, 0.0035, z, (-0.0675, -0.0085, z)))


def _adjustable_wrench() -> tuple[Part, ...]:
    """A 150 mm adjustable wrench: handle, head, fixed and sliding jaw, worm screw."""
    z = 0.006
    return (_box(0.055, 0.009, 0.004, (-0.02, 0.0, z)),
            _box(0.016, 0.016, z, (0.05, 0.0, z)),
            _box(0.01, 0.006, z, (0.074, 0.017, z)),
            _box(0.008, 0.005, 0.0055, (0.072, -0.013, 0.0055)),
            _cyl_y(0.005, 0.014, (0.046, -0.004, z)))


def _pliers() -> tuple[Part, ...]:
    """160 mm combination pliers: two splayed handles, pivot, jaws and nose."""
    z = 0.005
    return (_box(0.05, 0.0065, z, (-0.045, 0.013, z), (0.0, 0.0, -0.12)),
            _box(0.05, 0.0065, z, (-0.045, -0.013, z), (0.0, 0.0, 0.12)),
            _cyl(0.010, 0.011, (0.008, 0.0, 0.0055)),
            _box(0.02, 0.009, z, (0.03, 0.0, z)),
            _box(0.011, 0.005, 0.004, (0.06, 0.0, 0.004)))


def _hex_key_case() -> tuple[Part, ...]:
    """A folding hex-key set: a body, two pivot bosses and one key swung half out."""
    return (_box(0.045, 0.012, 0.009, (0.0, 0.0, 0.009)),
            _cyl_y(0.008, 0.027, (0.037, 0.0, 0.009)),
            _cyl_y(0.008, 0.027, (-0.037, 0.0, 0.009)),
            _box(0.016, 0.0016, 0.0016, (0.058, 0.0, 0.013)))


def _file() -> tuple[Part, ...]:
    """A flat file: hex handle, ferrule and a 150 mm blade."""
    axis_z = 0.013 * _COS30
    return (*_hex_x(0.013, 0.09, (-0.045, 0.0, axis_z)),
            _cyl_x(0.008, 0.012, (0.006, 0.0, axis_z)),
            _box(0.075, 0.009, 0.0022, (0.087, 0.0, axis_z)))


def _hammer() -> tuple[Part, ...]:
    """A small (250 mm) hammer lying on its side: handle along x, head across along y."""
    return (_box(0.105, 0.011, 0.0085, (-0.02, 0.0, 0.012)),
            _box(0.012, 0.045, 0.012, (0.097, 0.0, 0.012)),
            _box(0.014, 0.014, 0.010, (0.097, 0.0, 0.012), (0.0, 0.0, math.pi / 4)))


def _tools() -> tuple[ObjectSpec, ...]:
    """The eight tools."""
    flat_tip = _box(0.006, 0.0032, 0.0008, (0.006, 0.0, 0.0))
    cross_tip = _cyl_x(0.002, 0.008, (0.004, 0.0, 0.0))
    t = "tool"
    return (
        _obj("screwdriver_1", "flat screwdriver",
             _screwdriver(0.016, 0.10, 0.003, 0.10, flat_tip), 0.075, 0.6, (0.33, 0.09, 0.07), t),
        _obj("screwdriver_2", "phillips screwdriver",
             _screwdriver(0.015, 0.09, 0.0025, 0.075, cross_tip), 0.06, 0.6, (0.30, 0.25, 0.05), t),
        _obj("wrench_1", "open-end wrench", _open_end_wrench(), 0.09, 0.4, (0.22, 0.23, 0.25), t),
        _obj("wrench_2", "adjustable wrench", _adjustable_wrench(), 0.20, 0.4,
             (0.30, 0.31, 0.33), t),
        _obj("pliers_1", "combination pliers", _pliers(), 0.20, 0.6, (0.28, 0.07, 0.07), t),
        _obj("hex_key_case_1", "hex key set case", _hex_key_case(), 0.15, 0.5,
             (0.10, 0.10, 0.11), t),
        _obj("file_1", "flat file", _file(), 0.12, 0.5, (0.16, 0.16, 0.17), t),
        _obj("hammer_1", "small hammer", _hammer(), 0.30, 0.5, (0.29, 0.24, 0.06), t),
    )


# -- machine shop: tubes ---------------------------------------------------------------------


def _squeeze_tube(radius: float, length: float, crimp_half_width: float,
                  cap_r: float, cap_len: float) -> tuple[Part, ...]:
    """A lying squeeze tube: round body, flat crimped end, round cap."""
    return (_cyl_x(radius, length, (0.0, 0.0, radius)),
            _box(0.006, crimp_half_width, 0.0009, (-length / 2 - 0.005, 0.0, radius)),
            _cyl_x(cap_r, cap_len, (length / 2 + cap_len / 2, 0.0, radius)))


def _silicone_cartridge() -> tuple[Part, ...]:
    """A 300 ml cartridge lying on its side: barrel, rear rim and stepped nozzle."""
    r = 0.0245
    return (_cyl_x(r, 0.21, (0.0, 0.0, r)),
            _cyl_x(0.026, 0.004, (-0.103, 0.0, r)),
            _cyl_x(0.008, 0.03, (0.12, 0.0, r)),
            _cyl_x(0.0045, 0.04, (0.155, 0.0, r)))


def _epoxy_syringe() -> tuple[Part, ...]:
    """A double-barrel epoxy syringe: two barrels, finger flange, plunger, thumb pad, nozzle."""
    r = 0.0075
    return (_cyl_x(r, 0.085, (0.0, 0.0078, r)),
            _cyl_x(r, 0.085, (0.0, -0.0078, r)),
            _box(0.0015, 0.02, r, (-0.044, 0.0, r)),
            _box(0.02, 0.012, 0.005, (-0.065, 0.0, r)),
            _box(0.002, 0.016, r, (-0.087, 0.0, r)),
            _cyl_x(0.004, 0.02, (0.0525, 0.0, r)))


def _paint_marker() -> tuple[Part, ...]:
    """A paint marker lying on its pocket clip: body, cap and clip."""
    axis_z = 0.0125
    return (_cyl_x(0.0085, 0.11, (0.0, 0.0, axis_z)),
            _cyl_x(0.0095, 0.04, (0.07, 0.0, axis_z)),
            _box(0.014, 0.002, 0.0015, (0.071, 0.0, axis_z - 0.011)))


def _upright_bottle(body_r: float, body_h: float, neck_r: float, neck_h: float,
                    cap_r: float, cap_h: float) -> tuple[Part, ...]:
    """A standing can or bottle: body, neck or shoulder, cap."""
    return (_cyl(body_r, body_h, (0.0, 0.0, body_h / 2)),
            _cyl(neck_r, neck_h, (0.0, 0.0, body_h + neck_h / 2)),
            _cyl(cap_r, cap_h, (0.0, 0.0, body_h + neck_h + cap_h / 2)))


def _tubes() -> tuple[ObjectSpec, ...]:
    """The eight tubes, cartridges and bottles."""
    t = "tube"
    return (
        _obj("glue_tube_1", "glue tube", _squeeze_tube(0.011, 0.075, 0.016, 0.007, 0.018),
             0.04, 0.5, (0.93, 0.93, 0.90), t),
        _obj("silicone_cartridge_1", "silicone cartridge", _silicone_cartridge(), 0.38, 0.5,
             (0.86, 0.89, 0.95), t),
        _obj("grease_tube_1", "grease tube", _squeeze_tube(0.016, 0.12, 0.022, 0.006, 0.02),
             0.12, 0.5, (0.12, 0.55, 0.22), t),
        _obj("epoxy_syringe_1", "epoxy syringe", _epoxy_syringe(), 0.035, 0.5,
             (0.25, 0.50, 0.90), t),
        _obj("paint_marker_1", "paint marker", _paint_marker(), 0.02, 0.5, (0.10, 0.30, 0.75), t),
        _obj("lubricant_can_1", "lubricant spray can",
             _upright_bottle(0.026, 0.14, 0.02, 0.012, 0.012, 0.025), 0.25, 0.4,
             (0.12, 0.28, 0.65), t),
        _obj("pvc_pipe_1", "PVC pipe offcut", _ring_x(0.0185, 0.003, 0.10), 0.055, 0.45,
             (0.90, 0.90, 0.87), t),
        _obj("threadlock_bottle_1", "thread-lock bottle",
             _upright_bottle(0.012, 0.045, 0.007, 0.008, 0.009, 0.02), 0.025, 0.5,
             (0.15, 0.62, 0.30), t),
    )


# -- machine shop: boxes ---------------------------------------------------------------------


def _hinged_case(lx: float, ly: float, lz: float) -> tuple[Part, ...]:
    """A flat plastic case with a hinge along its back edge and a latch at the front."""
    return (*_lidded(lx, ly, lz, lz * 0.4),
            _cyl_x(0.003, lx * 0.7, (0.0, -ly / 2 - 0.002, lz - 0.004)),
            _box(0.008, 0.002, 0.004, (0.0, ly / 2 + 0.001, lz - 0.006)))


def _boxes() -> tuple[ObjectSpec, ...]:
    """The eight boxes and cases."""
    b = "box"
    return (
        _obj("battery_box_1", "battery box", _lidded(0.11, 0.07, 0.03, 0.008), 0.20, 0.5,
             (0.95, 0.50, 0.08), b),
        _obj("screw_box_1", "screw box", _lidded(0.08, 0.05, 0.035, 0.01), 0.25, 0.6,
             (0.70, 0.54, 0.34), b),
        _obj("fuse_box_1", "fuse assortment box", _hinged_case(0.09, 0.055, 0.02), 0.07, 0.45,
             (0.92, 0.45, 0.12), b),
        _obj("drill_bit_case_1", "drill-bit case", _hinged_case(0.13, 0.055, 0.018), 0.22, 0.45,
             (0.85, 0.40, 0.10), b),
        _obj("cardboard_box_1", "small cardboard box", _lidded(0.10, 0.08, 0.06, 0.004), 0.09,
             0.6, (0.74, 0.58, 0.38), b),
        _obj("relay_box_1", "relay box", _lidded(0.085, 0.045, 0.04, 0.006), 0.12, 0.6,
             (0.80, 0.66, 0.46), b),
        _obj("tape_box_1", "tape box", _lidded(0.09, 0.09, 0.05, 0.005), 0.14, 0.6,
             (0.66, 0.50, 0.30), b),
        _obj("connector_box_1", "connector box", _hinged_case(0.11, 0.065, 0.025), 0.12, 0.45,
             (1.00, 0.58, 0.18), b),
    )


# -- machine shop: 3D prints -----------------------------------------------------------------


def _l_bracket() -> tuple[Part, ...]:
    """A 40 x 40 x 30 mm printed L bracket with a corner gusset."""
    return (_box(0.02, 0.015, 0.002, (0.02, 0.0, 0.002)),
            _box(0.002, 0.015, 0.018, (0.002, 0.0, 0.022)),
            _box(0.01, 0.002, 0.002, (0.009, 0.0, 0.011), (0.0, -math.pi / 4, 0.0)))


def _hinge() -> tuple[Part, ...]:
    """A printed butt hinge lying open: two leaves and the knuckle."""
    return (_box(0.015, 0.02, 0.0015, (0.0175, 0.0, 0.0015)),
            _box(0.015, 0.02, 0.0015, (-0.0175, 0.0, 0.0015)),
            _cyl_y(0.005, 0.04, (0.0, 0.0, 0.005)))


def _gear() -> tuple[Part, ...]:
    """A 54 mm spur gear lying flat: disc, hub and twelve teeth."""
    teeth = tuple(_box(0.003, 0.002, 0.004, (0.024 * math.cos(a), 0.024 * math.sin(a), 0.004),
                       (0.0, 0.0, a)) for a in (math.pi * k / 6 for k in range(12)))
    return (_cyl(0.022, 0.008, (0.0, 0.0, 0.004)), _cyl(0.008, 0.012, (0.0, 0.0, 0.006)), *teeth)


def _clip() -> tuple[Part, ...]:
    """A printed U clip lying flat: back, two arms and inward hooks."""
    z = 0.005
    return (_box(0.002, 0.009, z, (-0.012, 0.0, z)),
            _box(0.012, 0.0015, z, (0.0, 0.0075, z)),
            _box(0.012, 0.0015, z, (0.0, -0.0075, z)),
            _box(0.0015, 0.0025, z, (0.0105, 0.0045, z)),
            _box(0.0015, 0.0025, z, (0.0105, -0.0045, z)))


def _cable_holder() -> tuple[Part, ...]:
    """A cable comb: a base strip with four upright fingers."""
    fingers = tuple(_box(0.002, 0.01, 0.007, (x, 0.0, 0.01)) for x in (-0.021, -0.007, 0.007,
                                                                       0.021))
    return (_box(0.025, 0.01, 0.0015, (0.0, 0.0, 0.0015)), *fingers)


def _knob() -> tuple[Part, ...]:
    """A control knob: skirt, grip and pointer ridge."""
    return (_cyl(0.018, 0.004, (0.0, 0.0, 0.002)),
            _cyl(0.014, 0.018, (0.0, 0.0, 0.013)),
            _box(0.006, 0.0015, 0.001, (0.006, 0.0, 0.023)))


def _enclosure_lid() -> tuple[Part, ...]:
    """A 100 x 60 mm enclosure lid lying rim down: top plate and four rim walls."""
    return (_box(0.05, 0.03, 0.0015, (0.0, 0.0, 0.0105)),
            _box(0.05, 0.0015, 0.0045, (0.0, 0.0285, 0.0045)),
            _box(0.05, 0.0015, 0.0045, (0.0, -0.0285, 0.0045)),
            _box(0.0015, 0.027, 0.0045, (0.0485, 0.0, 0.0045)),
            _box(0.0015, 0.027, 0.0045, (-0.0485, 0.0, 0.0045)))


def _prints() -> tuple[ObjectSpec, ...]:
    """The eight 3D-printed parts, all in magenta, pink or purple PLA."""
    d = "3d_print"
    return (
        _obj("bracket_1", "L bracket", _l_bracket(), 0.012, 0.45, (0.92, 0.10, 0.72), d),
        _obj("hinge_1", "printed hinge", _hinge(), 0.01, 0.45, (0.55, 0.15, 0.85), d),
        _obj("gear_1", "spur gear", _gear(), 0.012, 0.45, (1.00, 0.30, 0.65), d),
        _obj("clip_1", "U clip", _clip(), 0.003, 0.45, (0.70, 0.30, 1.00), d),
        _obj("spacer_1", "spacer ring", _ring_z(0.0125, 0.004, 0.01), 0.004, 0.45,
             (0.85, 0.05, 0.50), d),
        _obj("cable_holder_1", "cable holder", _cable_holder(), 0.006, 0.45,
             (0.78, 0.35, 0.85), d),
        _obj("knob_1", "control knob", _knob(), 0.01, 0.5, (0.60, 0.10, 0.60), d),
        _obj("enclosure_lid_1", "enclosure lid", _enclosure_lid(), 0.03, 0.45,
             (0.95, 0.20, 0.85), d),
    )


# -- machine shop: scrap ---------------------------------------------------------------------


def _sheet_offcut() -> tuple[Part, ...]:
    """A 1.5 mm sheet-metal offcut with one edge folded up 12 mm."""
    return (_box(0.04, 0.025, 0.00075, (0.0, 0.0, 0.00075)),
            _box(0.04, 0.00075, 0.006, (0.0, 0.02425, 0.006)))


def _bent_strip() -> tuple[Part, ...]:
    """A 20 x 3 mm flat bar bent into a shallow inverted V, resting on its two ends."""
    a, half = math.radians(15), 0.03
    return (_box(half, 0.01, 0.0015, (-half * math.cos(a), 0.0, -half * math.sin(a)), (0, -a, 0)),
            _box(half, 0.01, 0.0015, (half * math.cos(a), 0.0, -half * math.sin(a)), (0, a, 0)))


def _extrusion() -> tuple[Part, ...]:
    """An 80 mm offcut of 20 x 20 slotted aluminium profile, lying along x."""
    corners = tuple(_box(0.04, 0.0035, 0.0035, (0.0, sy * 0.0065, 0.01 + sz * 0.0065))
                    for sy in (-1, 1) for sz in (-1, 1))
    return (*corners, _box(0.04, 0.004, 0.004, (0.0, 0.0, 0.01)))


def _bolt(x: float, y: float, axis_z: float, yaw: float) -> tuple[Part, ...]:
    """An M8 x 40 bolt with its nut, lying with the axis at ``axis_z`` and turned by ``yaw``."""
    c, s = math.cos(yaw), math.sin(yaw)

    def along(d: float) -> tuple[float, float, float]:
        return (x + d * c, y + d * s, axis_z)

    return (_box(0.0027, 0.0065, 0.0065, along(-0.0227), (0.0, 0.0, yaw)),
            _cyl_x(0.004, 0.04, along(0.0), yaw),
            _box(0.0033, 0.0065, 0.0065, along(0.0133), (0.0, 0.0, yaw)))


def _cable_bundle() -> tuple[Part, ...]:
    """Five 6 mm cable offcuts of different lengths stacked three below, two above."""
    r, pitch = 0.0032, 0.0065
    upper_z = r + math.sqrt(pitch**2 - (pitch / 2) ** 2)
    return (_cyl_x(r, 0.12, (0.0, -pitch, r)),
            _cyl_x(r, 0.14, (0.01, 0.0, r)),
            _cyl_x(r, 0.10, (-0.008, pitch, r)),
            _cyl_x(r, 0.13, (0.004, -pitch / 2, upper_z)),
            _cyl_x(r, 0.11, (-0.004, pitch / 2, upper_z)))


def _chip_pile() -> tuple[Part, ...]:
    """A small clump of steel turning chips: five lying flat, three tilted on top."""
    return (_box(0.008, 0.003, 0.001, (0.0, 0.0, 0.001), (0.0, 0.0, 0.3)),
            _box(0.007, 0.0025, 0.001, (0.008, 0.006, 0.001), (0.0, 0.0, 1.2)),
            _box(0.009, 0.003, 0.001, (-0.007, 0.005, 0.001), (0.0, 0.0, -0.6)),
            _box(0.006, 0.003, 0.001, (0.004, -0.008, 0.001), (0.0, 0.0, 2.0)),
            _box(0.008, 0.002, 0.001, (-0.006, -0.006, 0.001), (0.0, 0.0, 0.9)),
            _box(0.008, 0.003, 0.001, (0.002, 0.001, 0.0045), (0.3, 0.2, 0.7)),
            _box(0.007, 0.002, 0.0012, (-0.003, 0.002, 0.0065), (-0.4, 0.3, -1.0)),
            _box(0.006, 0.003, 0.001, (0.001, -0.002, 0.0088), (0.5, -0.3, 2.2)))


def _scrap() -> tuple[ObjectSpec, ...]:
    """The eight pieces of scrap."""
    s = "scrap"
    bolts = (*_bolt(0.0, -0.007, 0.0065, 0.0), *_bolt(0.008, 0.007, 0.0065, 0.0),
             *_bolt(0.004, 0.0, 0.0195, 0.5))
    return (
        _obj("sheet_metal_1", "sheet-metal offcut", _sheet_offcut(), 0.06, 0.4,
             (0.68, 0.69, 0.71), s),
        _obj("bent_strip_1", "bent steel strip", _bent_strip(), 0.055, 0.55,
             (0.50, 0.25, 0.10), s),
        _obj("extrusion_1", "aluminium extrusion offcut", _extrusion(), 0.045, 0.45,
             (0.76, 0.77, 0.80), s),
        _obj("wood_block_1", "wood block offcut", (_box(0.045, 0.0225, 0.0125),), 0.046, 0.55,
             (0.46, 0.33, 0.20), s),
        _obj("bolt_cluster_1", "rusty bolt cluster", bolts, 0.09, 0.6, (0.48, 0.24, 0.10), s),
        _obj("sponge_1", "dirty sponge",
             (_box(0.05, 0.0325, 0.0125, (0.0, 0.0, 0.0125)),
              _box(0.05, 0.0325, 0.0025, (0.0, 0.0, 0.0275))), 0.012, 1.0, (0.55, 0.53, 0.47), s),
        _obj("cable_bundle_1", "cable offcut bundle", _cable_bundle(), 0.06, 0.6,
             (0.58, 0.58, 0.60), s),
        _obj("chip_pile_1", "pile of steel chips", _chip_pile(), 0.01, 0.5, (0.70, 0.71, 0.74), s),
    )


# -- benchmark -------------------------------------------------------------------------------


def _level1() -> tuple[ObjectSpec, ...]:
    """Ten basic shapes in yellow."""
    return (
        _obj("l1_cube", "5 cm cube", (_box(0.025, 0.025, 0.025),), 0.05, 0.6,
             (0.95, 0.85, 0.10), level=1),
        _obj("l1_cuboid", "cuboid", (_box(0.04, 0.025, 0.015),), 0.07, 0.6,
             (0.95, 0.80, 0.15), level=1),
        _obj("l1_plate", "flat plate", (_box(0.05, 0.035, 0.006),), 0.06, 0.6,
             (0.90, 0.85, 0.20), level=1),
        _obj("l1_cylinder_upright", "upright cylinder", (_cyl(0.025, 0.06),), 0.07, 0.6,
             (1.00, 0.85, 0.05), level=1),
        _obj("l1_cylinder_lying", "lying cylinder", (_cyl_x(0.02, 0.10, _ORIGIN),), 0.07, 0.6,
             (0.95, 0.75, 0.10), level=1),
        _obj("l1_hex_prism", "hexagonal prism", _hex_z(0.03, 0.04), 0.05, 0.6,
             (0.90, 0.80, 0.05), level=1),
        _obj("l1_tall_box", "tall box", (_box(0.02, 0.02, 0.06),), 0.10, 0.6,
             (1.00, 0.90, 0.20), level=1),
        _obj("l1_small_cube", "3 cm cube", (_box(0.015, 0.015, 0.015),), 0.015, 0.6,
             (0.95, 0.90, 0.10), level=1),
        _obj("l1_large_box", "10 cm box", (_box(0.05, 0.05, 0.05),), 0.25, 0.6,
             (0.85, 0.75, 0.10), level=1),
        _obj("l1_disc", "disc", (_cyl(0.04, 0.012),), 0.035, 0.6, (1.00, 0.80, 0.25), level=1),
    )


def _level2() -> tuple[ObjectSpec, ...]:
    """Eight adversarial contours in red: 20 mm arms, 20 mm thick."""
    t, w = 0.02, 0.02
    star = tuple(_box(0.045, 0.008, t / 2, (0.0, 0.0, t / 2), (0.0, 0.0, k * math.pi / 4))
                 for k in range(4))
    crescent = tuple(_box(0.008, 0.035 * math.sin(math.radians(20)) + 0.003, t / 2,
                          (0.035 * math.cos(a), 0.035 * math.sin(a), t / 2), (0.0, 0.0, a))
                     for a in (math.radians(d) for d in (-80, -40, 0, 40, 80)))
    shapes = (
        ("l2_l_shape", "L shape", (_slab(0, 0, 0.08, w, t), _slab(0, w, w, 0.07, t))),
        ("l2_t_shape", "T shape", (_slab(0, 0.05, 0.08, 0.07, t), _slab(0.03, 0, 0.05, 0.05, t))),
        ("l2_cross", "cross", (_slab(0, 0.03, 0.08, 0.05, t), _slab(0.03, 0, 0.05, 0.08, t))),
        ("l2_u_shape", "U shape", (_slab(0, 0, 0.07, w, t), _slab(0, w, w, 0.07, t),
                                   _slab(0.05, w, 0.07, 0.07, t))),
        ("l2_z_shape", "Z shape", (_slab(0, 0.06, 0.07, 0.08, t), _slab(0, 0, 0.07, w, t),
                                   _bar(0.06, 0.07, 0.01, 0.01, w, t))),
        ("l2_star", "eight-point star", star),
        ("l2_e_shape", "E shape", (_slab(0, 0, w, 0.08, t), _slab(w, 0, 0.06, 0.015, t),
                                   _slab(w, 0.0325, 0.06, 0.0475, t),
                                   _slab(w, 0.065, 0.06, 0.08, t))),
        ("l2_crescent", "crescent", crescent),
    )
    reds = ((0.85, 0.15, 0.15), (0.80, 0.10, 0.20), (0.90, 0.20, 0.10), (0.75, 0.12, 0.12))
    return tuple(_obj(object_id, name, parts, 500 * sum(_volume(q) for q in parts), 0.6,
                      reds[i % len(reds)], level=2)
                 for i, (object_id, name, parts) in enumerate(shapes))


def _wedge() -> tuple[Part, ...]:
    """An 80 x 50 mm ramp rising to 30 mm, as a staircase of five 6 mm steps."""
    return tuple(_box(0.008 * (5 - i), 0.025, 0.003, (0.008 * (5 - i), 0.0, 0.003 + 0.006 * i))
                 for i in range(5))


def _irregular() -> tuple[Part, ...]:
    """A lumpy compound: a flat base with two tilted blocks and a ball stuck on top."""
    return (_box(0.025, 0.015, 0.0075, (0.0, 0.0, 0.0075)),
            _box(0.02, 0.01, 0.012, (0.012, 0.006, 0.02), (0.4, 0.3, 0.6)),
            _box(0.015, 0.012, 0.008, (-0.014, -0.006, 0.018), (-0.5, 0.2, -0.3)),
            _sphere(0.011, (-0.004, 0.008, 0.03)))


def _level3() -> tuple[ObjectSpec, ...]:
    """Seven hard objects in teal."""
    return (
        _obj("l3_thin_rod", "thin long rod", (_cyl_x(0.004, 0.20, _ORIGIN),), 0.027, 0.4,
             (0.10, 0.70, 0.70), level=3),
        _obj("l3_thin_sheet", "3 mm sheet", (_box(0.05, 0.035, 0.0015),), 0.057, 0.4,
             (0.15, 0.65, 0.65), level=3),
        _obj("l3_tiny_cube", "2 cm cube", (_box(0.01, 0.01, 0.01),), 0.006, 0.5,
             (0.05, 0.75, 0.70), level=3),
        _obj("l3_wedge", "wedge", _wedge(), 0.05, 0.6, (0.10, 0.60, 0.60), level=3),
        _obj("l3_heavy_block", "heavy steel block", (_box(0.03, 0.02, 0.024),), 0.9, 0.5,
             (0.20, 0.55, 0.55), level=3),
        _obj("l3_slippery_cylinder", "slippery cylinder", (_cyl(0.025, 0.08),), 0.12, 0.3,
             (0.10, 0.80, 0.75), level=3),
        _obj("l3_irregular", "irregular tilted compound", _irregular(), 0.06, 0.6,
             (0.05, 0.65, 0.75), level=3),
    )


MACHINE_SHOP: tuple[ObjectSpec, ...] = _tools() + _tubes() + _boxes() + _prints() + _scrap()
BENCHMARK: tuple[ObjectSpec, ...] = _level1() + _level2() + _level3()
_ALL = MACHINE_SHOP + BENCHMARK


# -- access ----------------------------------------------------------------------------------


def by_id(object_id: str) -> ObjectSpec:
    """Return the machine-shop or benchmark object called ``object_id``.

    Raises KeyError, naming the closest ids, when there is none.
    """
    for spec in _ALL:
        if spec.id == object_id:
            return spec
    close = difflib.get_close_matches(object_id, [s.id for s in _ALL], n=3, cutoff=0.4)
    hint = f"; did you mean {', '.join(close)}?" if close else ""
    raise KeyError(f"no object with id {object_id!r}{hint}")


def spawn(client: int, spec: ObjectSpec, position: Sequence[float], yaw: float = 0.0, *,
          mass_kg: float | None = None, friction: float | None = None,
          com_offset: Sequence[float] = _ORIGIN) -> int:
    """Build ``spec`` as one rigid pybullet body and return its body id.

    The object frame goes to (position[0], position[1]) turned by ``yaw`` about z, raised so that
    the lowest point of the object is at height position[2]. ``mass_kg`` and ``friction``
    override the catalogue values; ``com_offset`` moves the centre of mass from the centroid (in
    the object frame). pybullet reports a body's pose at its centre of mass, so with a non-zero
    offset getBasePositionAndOrientation is that offset (rotated) away from the object frame.
    The friction given is the body's lateral coefficient; pybullet multiplies it by the floor's.

    Raises ValueError for a position or com_offset that is not three numbers, a non-positive
    mass or a negative friction, and pybullet.error when ``client`` is not connected.
    """
    if len(position) != 3 or len(com_offset) != 3:
        raise ValueError(f"position and com_offset need three numbers, got {position}, "
                         f"{com_offset}")
    mass = spec.mass_kg if mass_kg is None else mass_kg
    mu = spec.friction if friction is None else friction
    if mass <= 0 or mu < 0:
        raise ValueError(f"mass must be positive and friction non-negative, got {mass}, {mu}")
    shapes = [{"box": p.GEOM_BOX, "cylinder": p.GEOM_CYLINDER, "sphere": p.GEOM_SPHERE}[q.shape]
              for q in spec.parts]
    geometry = {
        "shapeTypes": shapes,
        "radii": [q.size[0] if q.shape != "box" else 0.0 for q in spec.parts],
        "halfExtents": [list(q.size) if q.shape == "box" else [0.0] * 3 for q in spec.parts],
        "lengths": [q.size[1] if q.shape == "cylinder" else 0.0 for q in spec.parts],
    }
    positions = [list(q.pos) for q in spec.parts]
    orientations = [p.getQuaternionFromEuler(q.rpy) for q in spec.parts]
    collision = p.createCollisionShapeArray(
        **geometry, collisionFramePositions=positions,
        collisionFrameOrientations=orientations, physicsClientId=client)
    visual = p.createVisualShapeArray(
        **geometry, rgbaColors=[list(spec.rgba)] * len(shapes), visualFramePositions=positions,
        visualFrameOrientations=orientations, physicsClientId=client)
    lowest = _bounds(spec.parts)[0][2]
    com = [c + o for c, o in zip(_centroid(spec.parts), com_offset, strict=True)]
    body = p.createMultiBody(
        baseMass=mass, baseCollisionShapeIndex=collision, baseVisualShapeIndex=visual,
        basePosition=[position[0], position[1], position[2] - lowest],
        baseOrientation=p.getQuaternionFromEuler((0.0, 0.0, yaw)),
        baseInertialFramePosition=com, physicsClientId=client)
    p.changeDynamics(body, -1, lateralFriction=mu, spinningFriction=SPINNING_FRICTION,
                     rollingFriction=ROLLING_FRICTION, physicsClientId=client)
    return body
