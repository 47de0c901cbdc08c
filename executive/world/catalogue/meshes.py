"""Triangle-mesh objects: OBJ files, their convex pieces, their resting pose, and shapes swept
along a path.

A ``Mesh`` names two OBJ files: what the camera sees (``visual``) and what collides
(``collision``), the latter a set of convex pieces, one OBJ object (``o`` line) each, which
pybullet builds as a compound of convex hulls. A dynamic pybullet body takes a single mesh only
as its convex hull, so a non-convex shape needs that split: the hand-made benchmark meshes get
theirs from ``pybullet.vhacd`` (``handmade.build``), the random set's files come split, and the
shapes swept for training heaps are split exactly, one piece per path segment.

``Mesh.load`` reads the files once and returns the volume, centroid, bounds and rest rotation
that ``ObjectSpec`` and ``spawn`` need; ``sweep`` builds a band of rectangular cross-section
along a 2-D path (C and U shapes, rings, hooks, handles); ``write_obj`` writes pieces to a file.
"""

from __future__ import annotations

import functools
import hashlib
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.spatial import ConvexHull

Piece = tuple[np.ndarray, np.ndarray]
"""One convex piece or one surface: vertices (N, 3) in metres and triangles (M, 3) of indices."""

MESH_DIR = Path(__file__).with_name("mesh_files")
"""The committed hand-made benchmark meshes (visual and vhacd collision files)."""


@dataclass(frozen=True)
class Mesh:
    """An object's surface and collision pieces as OBJ files, scaled by ``scale``.

    The files' z axis is up unless ``rest`` is true, in which case the object is turned onto
    its most stable face (see ``stable_rotation``).
    """

    visual: str
    collision: str
    scale: float = 1.0
    rest: bool = False

    def geometry(self) -> MeshGeometry:
        """Return the mesh's volume, centroid, rotation and bounds; raises OSError for a
        missing file and ValueError for one with no vertices or faces."""
        return _geometry(self)


@dataclass(frozen=True)
class MeshGeometry:
    """What a mesh object's spec needs, in the object frame where one applies.

    ``rotation`` turns the file's frame into the resting frame; ``centroid`` is the volume
    centroid in the resting frame (before centring); ``lo``/``hi`` bound the visual surface in
    the object frame, centred on the centroid.
    """

    volume_m3: float
    centroid: np.ndarray
    rotation: np.ndarray
    lo: np.ndarray
    hi: np.ndarray


# -- OBJ files -------------------------------------------------------------------------------


def read_obj(path: str | Path, scale: float = 1.0) -> list[Piece]:
    """Return the pieces (one per ``o`` line, or one for a file without) of an OBJ file,
    vertices scaled. Raises OSError for a missing file and ValueError for an empty one."""
    vertices: list[list[float]] = []
    pieces: list[list[list[int]]] = [[]]
    for line in Path(path).read_text(encoding="utf-8").splitlines():
        fields = line.split()
        if not fields:
            continue
        if fields[0] == "v":
            vertices.append([float(x) for x in fields[1:4]])
        elif fields[0] == "f":
            pieces[-1].append([int(f.split("/")[0]) - 1 for f in fields[1:4]])
        elif fields[0] == "o" and pieces[-1]:
            pieces.append([])
    v = np.asarray(vertices) * scale
    if not len(v) or not pieces[0] or not np.isfinite(v).all():
        raise ValueError(f"{path}: no finite vertices and faces")
    out = []
    for faces in pieces:
        f = np.asarray(faces)
        used = np.unique(f)
        remap = np.full(len(v), -1)
        remap[used] = np.arange(len(used))
        out.append((v[used], remap[f]))
    return out


def write_obj(path: str | Path, pieces: Sequence[Piece]) -> None:
    """Write ``pieces`` as one OBJ file, an ``o`` object each (millimetre precision kept to
    a micrometre)."""
    lines, base = [], 1
    for n, (vertices, faces) in enumerate(pieces):
        lines.append(f"o piece_{n}")
        lines += [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in vertices]
        lines += [f"f {a + base} {b + base} {c + base}" for a, b, c in faces]
        base += len(vertices)
    Path(path).write_text("\n".join(lines) + "\n", encoding="utf-8")


def generated_obj(pieces: Sequence[Piece]) -> str:
    """Return the path of an OBJ file holding ``pieces``, written once into the cache folder
    (``$EXECUTIVE_CACHE`` or ``~/.cache/executive``) under a name made from its content."""
    text_parts = [np.round(v, 6).tobytes() + f.astype(np.int64).tobytes() for v, f in pieces]
    digest = hashlib.sha256(b"".join(text_parts)).hexdigest()[:20]
    root = Path(os.environ.get("EXECUTIVE_CACHE", Path.home() / ".cache" / "executive"))
    path = root / "meshes" / f"{digest}.obj"
    if not path.exists():
        path.parent.mkdir(parents=True, exist_ok=True)
        partial = path.with_suffix(f".{os.getpid()}.part")
        write_obj(partial, pieces)
        os.replace(partial, path)
    return str(path)


# -- geometry ----------------------------------------------------------------------------------


def piece_volume(vertices: np.ndarray) -> tuple[float, np.ndarray]:
    """Return the volume and centroid of a convex piece (of the convex hull of its
    vertices), from the tetrahedra its hull's triangles make with an inner point."""
    hull = ConvexHull(vertices)
    inner = vertices[hull.vertices].mean(axis=0)
    a, b, c = (vertices[hull.simplices[:, k]] - inner for k in range(3))
    six = np.abs(np.einsum("ij,ij->i", a, np.cross(b, c)))
    centroid = inner + (six[:, None] * (a + b + c)).sum(axis=0) / (4 * six.sum())
    return float(six.sum() / 6), centroid


def hull_piece(vertices: np.ndarray) -> Piece:
    """Return the convex hull of ``vertices`` as a piece whose triangles face outwards."""
    hull = ConvexHull(vertices)
    inner = vertices[hull.vertices].mean(axis=0)
    faces = hull.simplices.copy()
    a, b, c = (vertices[faces[:, k]] for k in range(3))
    inward = np.einsum("ij,ij->i", np.cross(b - a, c - a), inner - a) > 0
    faces[inward] = faces[inward][:, ::-1]
    return vertices, faces


def stable_rotation(vertices: np.ndarray, centroid: np.ndarray) -> np.ndarray:
    """Return the rotation that sets the body on the face of its convex hull nearest the
    centroid whose foot (the centroid dropped onto the face's plane) lies inside the face:
    the pose a dropped object most often settles in, as Dex-Net's stable poses."""
    hull = ConvexHull(vertices)
    best, best_height = None, np.inf
    for equation in hull.equations:
        normal, offset = equation[:3], equation[3]
        height = -(normal @ centroid + offset)
        foot = centroid + height * normal
        coplanar = np.abs(hull.equations[:, :3] @ normal - 1) < 1e-6
        coplanar &= np.abs(hull.equations[:, 3] - offset) < 1e-9
        if height < best_height and _inside(foot, vertices[hull.simplices[coplanar]], normal):
            best, best_height = normal, height
    if best is None:
        return np.eye(3)
    return _rotation_onto(best, np.array([0.0, 0.0, -1.0]))


def _inside(point: np.ndarray, triangles: np.ndarray, normal: np.ndarray) -> bool:
    """Whether ``point`` lies in one of the coplanar ``triangles`` (T, 3, 3)."""
    for a, b, c in triangles:
        signs = [np.dot(np.cross(q - p, point - p), normal) for p, q in ((a, b), (b, c), (c, a))]
        if all(s >= -1e-12 for s in signs):
            return True
    return False


def _rotation_onto(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Return the rotation that turns unit vector ``u`` onto unit vector ``v``."""
    axis = np.cross(u, v)
    s, c = np.linalg.norm(axis), float(u @ v)
    if s < 1e-12:
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    k = axis / s
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + s * K + (1 - c) * K @ K


@functools.lru_cache(maxsize=256)
def _geometry(mesh: Mesh) -> MeshGeometry:
    pieces = read_obj(mesh.collision, mesh.scale)
    masses = [piece_volume(v) for v, _ in pieces]
    volume = sum(m for m, _ in masses)
    centroid = sum(m * c for m, c in masses) / volume
    seen = pieces if mesh.visual == mesh.collision else read_obj(mesh.visual, mesh.scale)
    surface = np.vstack([v for v, _ in seen])
    rotation = stable_rotation(surface, centroid) if mesh.rest else np.eye(3)
    turned = (surface - centroid) @ rotation.T
    return MeshGeometry(volume, rotation @ centroid, rotation, turned.min(axis=0),
                        turned.max(axis=0))


# -- swept shapes ----------------------------------------------------------------------------


def sweep(path: Sequence[Sequence[float]], width: float | Sequence[float],
          height: float | Sequence[float], closed: bool = False) -> tuple[Piece, list[Piece]]:
    """Return a band swept along a 2-D ``path`` (metres): its surface and its convex pieces.

    The band stands on z = 0 with a rectangular section ``width`` across the path and
    ``height`` tall, each a number or one per path point (a taper). A ``closed`` path makes a
    ring. The surface is one closed mesh; each piece is the segment between two path points,
    convex where the path bends less sharply than the band is wide. Raises ValueError for
    fewer than two points or a non-positive width or height.
    """
    xy = np.asarray(path, dtype=float)
    n = len(xy)
    w = np.broadcast_to(np.asarray(width, dtype=float), (n,))
    h = np.broadcast_to(np.asarray(height, dtype=float), (n,))
    if n < 2 or xy.shape[1:] != (2,) or min(w.min(), h.min()) <= 0:
        raise ValueError("a sweep needs two or more 2-D points and positive widths and heights")
    left, right = _offsets(xy, w, closed)
    # Per point: left-bottom, right-bottom, right-top, left-top.
    corners = np.stack([np.column_stack([left, np.zeros(n)]),
                        np.column_stack([right, np.zeros(n)]),
                        np.column_stack([right, h]),
                        np.column_stack([left, h])], axis=1)
    segments = [(i, (i + 1) % n) for i in range(n if closed else n - 1)]
    faces = []
    for i, j in segments:
        for k in range(4):
            a, b = 4 * i + k, 4 * i + (k + 1) % 4
            c, d = 4 * j + (k + 1) % 4, 4 * j + k
            faces += [(a, d, c), (a, c, b)]
    if not closed:
        faces += [(0, 1, 2), (0, 2, 3)]
        e = 4 * (n - 1)
        faces += [(e, e + 2, e + 1), (e, e + 3, e + 2)]
    surface = (corners.reshape(-1, 3), np.asarray(faces))
    pieces = []
    for i, j in segments:
        pieces.append(hull_piece(np.vstack([corners[i], corners[j]])))
    return surface, pieces


def _offsets(xy: np.ndarray, w: np.ndarray, closed: bool) -> tuple[np.ndarray, np.ndarray]:
    """Return the band's left and right edges: each point moved half its width along the
    mitred normal of the path there."""
    n = len(xy)
    tangents = np.empty_like(xy)
    for i in range(n):
        prev = xy[i - 1] if closed or i > 0 else xy[i]
        nxt = xy[(i + 1) % n] if closed or i < n - 1 else xy[i]
        tangents[i] = nxt - prev
    tangents /= np.linalg.norm(tangents, axis=1, keepdims=True)
    normals = np.column_stack([-tangents[:, 1], tangents[:, 0]])
    return xy + normals * (w / 2)[:, None], xy - normals * (w / 2)[:, None]


def upright_prism(radius: float, height: float, centre: Sequence[float] = (0.0, 0.0),
                  sides: int = 16) -> Piece:
    """Return an upright prism of ``sides`` sides standing on z = 0 (a cylinder, near
    enough), centred on ``centre``."""
    a = np.linspace(0.0, 2 * np.pi, sides, endpoint=False)
    ring = np.column_stack([centre[0] + radius * np.cos(a), centre[1] + radius * np.sin(a)])
    return hull_piece(np.vstack([np.column_stack([ring, np.full(sides, z)])
                                 for z in (0.0, height)]))


def arc(radius: float, start_deg: float, stop_deg: float, points: int,
        centre: Sequence[float] = (0.0, 0.0)) -> np.ndarray:
    """Return ``points`` points on a circular arc, from ``start_deg`` to ``stop_deg``."""
    a = np.radians(np.linspace(start_deg, stop_deg, points))
    return np.column_stack([centre[0] + radius * np.cos(a), centre[1] + radius * np.sin(a)])
