"""The building blocks of the object catalogue: part and object types, geometry, and spawning.

Most objects are a rigid union of primitive parts (boxes, cylinders, spheres); the irregular and
adversarial benchmark objects are triangle meshes (``meshes.Mesh``). This module holds the ``Part``
and ``ObjectSpec`` data types, the geometry they need (rotation, bounds, volume, centroid), the part
builders the catalogue is written with (``box``, ``cylinder``, ``hex_prism_x``, ``ring_z``,
``slab``, ...), ``make_spec`` to assemble an object centred on its centroid, and ``spawn`` to build
one as a pybullet body. The objects themselves are in ``objects`` (with ``machine_shop`` and
``benchmark``).

Object frame: z up, the object in its natural resting pose (flat things lie flat), the origin at
the centroid of the parts (uniform density, so also the nominal centre of mass). All lengths are
metres, masses kilograms, angles radians.
"""

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pybullet as p
from scipy.spatial.transform import Rotation

from ...robot.site import CLASSES
from .meshes import Mesh

SHAPES = ("box", "cylinder", "sphere")
MAX_PARTS = 16
"""pybullet keeps only the first 16 shapes of a compound (silently), so no object has more."""

SPINNING_FRICTION = 0.002
ROLLING_FRICTION = 0.0005

ORIGIN = (0.0, 0.0, 0.0)
COS30 = math.cos(math.pi / 6)
"""Half the across-flats width of a hexagon per unit circumradius."""

_SIZE_LEN = {"box": 3, "cylinder": 2, "sphere": 1}
_HALF_PI = math.pi / 2


# -- data ------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Part:
    """One primitive of an object, placed in the object frame.

    ``size`` is, for a box, its half extents (hx, hy, hz); for a cylinder, (radius, length) with
    the axis along the part's local z; for a sphere, (radius,).
    """

    shape: str
    size: tuple[float, ...]
    pos: tuple[float, float, float] = ORIGIN
    rpy: tuple[float, float, float] = ORIGIN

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
    have ``level`` (1, 2 or 3) and no ``cls``. An object is either ``parts`` or a ``mesh``
    (then ``parts`` is empty). ``com_offset`` is where the centre of mass lies from the
    centroid, for an object whose density is not uniform (a mallet's steel head).
    """

    id: str
    name: str
    cls: str | None
    level: int | None
    parts: tuple[Part, ...]
    mass_kg: float
    friction: float
    rgba: tuple[float, float, float, float]
    mesh: Mesh | None = None
    com_offset: tuple[float, float, float] = ORIGIN

    def __post_init__(self) -> None:
        if (self.cls is None) == (self.level is None):
            raise ValueError(f"{self.id}: exactly one of cls and level must be set")
        if self.cls is not None and self.cls not in CLASSES:
            raise ValueError(f"{self.id}: unknown class {self.cls!r}; expected one of {CLASSES}")
        if self.level is not None and self.level not in (1, 2, 3):
            raise ValueError(f"{self.id}: level must be 1, 2 or 3, got {self.level}")
        if self.mesh is not None:
            if self.parts:
                raise ValueError(f"{self.id}: a mesh object has no parts")
        elif not 1 <= len(self.parts) <= MAX_PARTS:
            raise ValueError(f"{self.id}: needs 1 to {MAX_PARTS} parts, got {len(self.parts)}")
        if self.mass_kg <= 0 or self.friction < 0:
            raise ValueError(f"{self.id}: mass must be positive and friction non-negative")
        if len(self.rgba) != 4 or not all(0 <= c <= 1 for c in self.rgba):
            raise ValueError(f"{self.id}: rgba needs four numbers in [0, 1], got {self.rgba}")

    def size_m(self) -> tuple[float, float, float]:
        """Return the (x, y, z) extents of the axis-aligned box bounding all parts.

        Rotated boxes and spheres are bounded exactly; a cylinder is bounded by the box of its
        rotated local bounds, which is exact for axis-aligned and horizontal cylinders and
        matches what pybullet's getAABB reports. A mesh is bounded by its surface's vertices.
        """
        lo, hi = self.bounds()
        return (hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2])

    def bounds(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """Return the (min, max) corners of the object's bounding box in the object frame."""
        if self.mesh is not None:
            geometry = self.mesh.geometry()
            return tuple(geometry.lo.tolist()), tuple(geometry.hi.tolist())
        return _bounds(self.parts)

    def volume_m3(self) -> float:
        """Return the object's volume (parts' or convex pieces' overlaps counted twice)."""
        if self.mesh is not None:
            return self.mesh.geometry().volume_m3
        return sum(volume(part) for part in self.parts)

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


def volume(part: Part) -> float:
    """Return a part's volume in cubic metres."""
    if part.shape == "box":
        return 8 * part.size[0] * part.size[1] * part.size[2]
    if part.shape == "cylinder":
        return math.pi * part.size[0] ** 2 * part.size[1]
    return 4 / 3 * math.pi * part.size[0] ** 3


def _centroid(parts: Sequence[Part]) -> tuple[float, float, float]:
    """Return the volume-weighted centre of ``parts`` (overlaps counted twice)."""
    total = sum(volume(part) for part in parts)
    x, y, z = (sum(volume(part) * part.pos[i] for part in parts) / total for i in range(3))
    return (x, y, z)


def _centred(parts: Sequence[Part]) -> tuple[Part, ...]:
    """Return ``parts`` shifted so that their centroid is the origin."""
    c = _centroid(parts)
    return tuple(Part(part.shape, part.size, (part.pos[0] - c[0], part.pos[1] - c[1],
                                              part.pos[2] - c[2]), part.rpy) for part in parts)


# -- part builders ---------------------------------------------------------------------------


def box(hx: float, hy: float, hz: float, pos: Sequence[float] = ORIGIN,
        rpy: Sequence[float] = ORIGIN) -> Part:
    """Return a box with half extents (hx, hy, hz) at ``pos``, turned by ``rpy``."""
    return Part("box", (hx, hy, hz), tuple(pos), tuple(rpy))


def cylinder(radius: float, length: float, pos: Sequence[float] = ORIGIN,
             rpy: Sequence[float] = ORIGIN) -> Part:
    """Return a cylinder at ``pos``, upright unless turned by ``rpy``."""
    return Part("cylinder", (radius, length), tuple(pos), tuple(rpy))


def cylinder_x(radius: float, length: float, pos: Sequence[float], yaw: float = 0.0) -> Part:
    """Return a lying cylinder whose axis is along x (turned by ``yaw`` about z)."""
    return cylinder(radius, length, pos, (0.0, _HALF_PI, yaw))


def cylinder_y(radius: float, length: float, pos: Sequence[float]) -> Part:
    """Return a lying cylinder whose axis is along y."""
    return cylinder(radius, length, pos, (_HALF_PI, 0.0, 0.0))


def sphere(radius: float, pos: Sequence[float]) -> Part:
    """Return a sphere of ``radius`` centred at ``pos``."""
    return Part("sphere", (radius,), tuple(pos))


def hex_prism_z(circumradius: float, height: float,
                pos: Sequence[float] = ORIGIN) -> tuple[Part, ...]:
    """Return an upright hexagonal prism: three boxes turned by 0, 60 and 120 degrees."""
    hy = circumradius * COS30
    return tuple(box(circumradius / 2, hy, height / 2, pos, (0.0, 0.0, k * math.pi / 3))
                 for k in range(3))


def hex_prism_x(circumradius: float, length: float, pos: Sequence[float]) -> tuple[Part, ...]:
    """Return a hexagonal prism lying along x on one of its flats (a screwdriver handle)."""
    hz = circumradius * COS30
    return tuple(box(length / 2, circumradius / 2, hz, pos, (k * math.pi / 3, 0.0, 0.0))
                 for k in range(3))


def ring_z(mid_radius: float, wall: float, height: float, n: int = 8) -> tuple[Part, ...]:
    """Return an upright polygonal ring of ``n`` wall boxes around the z axis."""
    half_side = (mid_radius + wall / 2) * math.tan(math.pi / n)
    return tuple(box(wall / 2, half_side, height / 2,
                     (mid_radius * math.cos(a), mid_radius * math.sin(a), 0.0), (0.0, 0.0, a))
                 for a in (2 * math.pi * k / n for k in range(n)))


def ring_x(mid_radius: float, wall: float, length: float, n: int = 8) -> tuple[Part, ...]:
    """Return a lying polygonal tube of ``n`` wall boxes around the x axis, resting on a flat."""
    half_side = (mid_radius + wall / 2) * math.tan(math.pi / n)
    return tuple(box(length / 2, half_side, wall / 2,
                     (0.0, -mid_radius * math.sin(a), mid_radius * math.cos(a)), (a, 0.0, 0.0))
                 for a in (2 * math.pi * k / n for k in range(n)))


def slab(x0: float, y0: float, x1: float, y1: float, thickness: float) -> Part:
    """Return a box spanning [x0, x1] x [y0, y1] in plan, standing on z = 0."""
    return box((x1 - x0) / 2, (y1 - y0) / 2, thickness / 2,
               ((x0 + x1) / 2, (y0 + y1) / 2, thickness / 2))


def bar(x0: float, y0: float, x1: float, y1: float, width: float, thickness: float) -> Part:
    """Return a box of ``width`` from (x0, y0) to (x1, y1) in plan, standing on z = 0."""
    length = math.hypot(x1 - x0, y1 - y0)
    return box(length / 2, width / 2, thickness / 2, ((x0 + x1) / 2, (y0 + y1) / 2, thickness / 2),
               (0.0, 0.0, math.atan2(y1 - y0, x1 - x0)))


def lidded_box(lx: float, ly: float, lz: float, lid: float) -> tuple[Part, ...]:
    """Return a box of outer size (lx, ly, lz) on the floor whose top ``lid`` overhangs 1 mm."""
    body = box(lx / 2 - 0.001, ly / 2 - 0.001, (lz - lid) / 2, (0.0, 0.0, (lz - lid) / 2))
    cover = box(lx / 2, ly / 2, lid / 2, (0.0, 0.0, lz - lid / 2))
    return (body, cover)


def make_spec(object_id: str, name: str, parts: Sequence[Part], mass_kg: float,
              friction: float, rgba: Sequence[float], cls: str | None = None,
              level: int | None = None, densities: Sequence[float] | None = None
              ) -> ObjectSpec:
    """Return an ObjectSpec whose parts are centred on their centroid; ``rgba`` may omit alpha.

    ``densities`` (one relative density per part) put the centre of mass where those
    densities do, away from the centroid; without them the density is uniform.
    """
    colour = tuple(rgba) + (1.0,) * (4 - len(rgba))
    centred = _centred(parts)
    com = ORIGIN
    if densities is not None:
        if len(densities) != len(parts) or min(densities) <= 0:
            raise ValueError(f"{object_id}: one positive density per part is needed")
        weights = [d * volume(q) for d, q in zip(densities, centred, strict=True)]
        com = tuple(sum(w * q.pos[i] for w, q in zip(weights, centred, strict=True))
                    / sum(weights) for i in range(3))
    return ObjectSpec(object_id, name, cls, level, centred, mass_kg, friction, colour,
                      com_offset=com)


def make_mesh_spec(object_id: str, name: str, mesh: Mesh, mass_kg: float, friction: float,
                   rgba: Sequence[float], cls: str | None = None,
                   level: int | None = None) -> ObjectSpec:
    """Return an ObjectSpec of a triangle mesh; ``rgba`` may omit alpha."""
    colour = tuple(rgba) + (1.0,) * (4 - len(rgba))
    return ObjectSpec(object_id, name, cls, level, (), mass_kg, friction, colour, mesh=mesh)


# -- spawning --------------------------------------------------------------------------------


def spawn(client: int, spec: ObjectSpec, position: Sequence[float], yaw: float = 0.0, *,
          mass_kg: float | None = None, friction: float | None = None,
          com_offset: Sequence[float] = ORIGIN) -> int:
    """Build ``spec`` as one rigid pybullet body and return its body id.

    The object frame goes to (position[0], position[1]) turned by ``yaw`` about z, raised so that
    the lowest point of the object is at height position[2]. ``mass_kg`` and ``friction``
    override the catalogue values; ``com_offset`` moves the centre of mass further from where
    the spec puts it (its own ``com_offset`` from the centroid, in the object frame). pybullet
    reports a body's pose at its centre of mass, so with a non-zero offset
    getBasePositionAndOrientation is that offset (rotated) away from the object frame. The
    friction given is the body's lateral coefficient; pybullet multiplies it by the floor's.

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
    if spec.mesh is not None:
        collision, visual = _mesh_shapes(client, spec)
        centroid = ORIGIN  # a mesh's shapes are placed about its centroid
    else:
        collision, visual = _part_shapes(client, spec)
        centroid = _centroid(spec.parts)
    lowest = spec.bounds()[0][2]
    offset = [a + b for a, b in zip(spec.com_offset, com_offset, strict=True)]
    com = [c + o for c, o in zip(centroid, offset, strict=True)]
    body = p.createMultiBody(
        baseMass=mass, baseCollisionShapeIndex=collision, baseVisualShapeIndex=visual,
        basePosition=[position[0], position[1], position[2] - lowest],
        baseOrientation=p.getQuaternionFromEuler((0.0, 0.0, yaw)),
        baseInertialFramePosition=com, physicsClientId=client)
    p.changeDynamics(body, -1, lateralFriction=mu, spinningFriction=SPINNING_FRICTION,
                     rollingFriction=ROLLING_FRICTION, physicsClientId=client)
    return body


def _part_shapes(client: int, spec: ObjectSpec) -> tuple[int, int]:
    """Return the collision and visual shape ids of a compound of primitive parts."""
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
    return collision, visual


def _mesh_shapes(client: int, spec: ObjectSpec) -> tuple[int, int]:
    """Return the collision and visual shape ids of a mesh object, turned onto its resting
    face and centred on its centroid (the body frame's origin)."""
    mesh = spec.mesh
    assert mesh is not None
    geometry = mesh.geometry()
    rotation = geometry.rotation
    quaternion = _quaternion(rotation)
    frame = (-geometry.centroid).tolist()
    scale = [mesh.scale] * 3
    collision = p.createCollisionShape(
        p.GEOM_MESH, fileName=mesh.collision, meshScale=scale, collisionFramePosition=frame,
        collisionFrameOrientation=quaternion, physicsClientId=client)
    visual = p.createVisualShape(
        p.GEOM_MESH, fileName=mesh.visual, meshScale=scale, rgbaColor=list(spec.rgba),
        visualFramePosition=frame, visualFrameOrientation=quaternion, physicsClientId=client)
    return collision, visual


def _quaternion(rotation: np.ndarray) -> list[float]:
    """Return pybullet's (x, y, z, w) quaternion of a 3 x 3 rotation matrix."""
    return Rotation.from_matrix(rotation).as_quat().tolist()

