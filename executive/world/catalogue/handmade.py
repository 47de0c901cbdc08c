"""The hand-made benchmark meshes: shapes that defeat a centroid grasp, built as triangle meshes.

``SHAPES`` maps each mesh's name to a function that returns its surface and its convex pieces;
``build`` writes them to ``mesh_files/NAME.obj`` (what the camera sees) and
``mesh_files/NAME_pieces.obj`` (what collides). The files are committed so that a user can open
them in any mesh viewer; ``executive world meshes`` remakes them, and a test checks that
the committed files are what ``SHAPES`` builds today.

The swept shapes are split into convex pieces exactly, one per path segment. ``pybullet.vhacd``
was tried first: at 400,000 voxels its hulls overshoot these surfaces by 10-23 % in volume
(the horseshoe's eight hulls bulge 3 mm into its inner edge), more than the 3 mm the ray-cast
grasp judge works to.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from .meshes import MESH_DIR, Mesh, Piece, arc, hull_piece, sweep, upright_prism, write_obj

Shape = tuple[list[Piece], list[Piece]]
"""A hand-made mesh: its surfaces (what is seen) and its convex pieces (what collides)."""


def hook() -> Shape:
    """A J hook 10 mm tall: a 110 mm shank curled back through 220 degrees of a 30 mm radius,
    with a boss 22 mm across and 32 mm tall at the shank's end (a crane hook's eye)."""
    shank = np.column_stack([np.linspace(0.0, 0.11, 8), np.zeros(8)])[:-1]
    curl = arc(0.030, -90.0, 130.0, 20, centre=(0.11, 0.030))
    band, pieces = sweep(np.vstack([shank, curl]), 0.012, 0.010)
    boss = upright_prism(0.011, 0.032)
    return [band, boss], pieces + [boss]


def curved_handle() -> Shape:
    """A handle bent through 100 degrees of a 75 mm radius, tapering from 28 mm wide and
    34 mm tall to 10 mm and 8 mm: its centroid lies off the material, inside the bend."""
    points = arc(0.075, -50.0, 50.0, 20)
    taper = np.linspace(0.0, 1.0, len(points))
    return _single(sweep(points, 0.028 - 0.018 * taper, 0.034 - 0.026 * taper))


def slanted_block() -> Shape:
    """A 40 x 30 mm block whose top slopes across its width, from 32 mm on one long side to
    4 mm on the other: convex, its own single piece."""
    corners = [(x, y, z) for x in (-0.02, 0.02) for y in (-0.015, 0.015)
               for z in (0.0, 0.004 if y < 0 else 0.032)]
    block = hull_piece(np.asarray(corners, dtype=float))
    return [block], [block]


def ring() -> Shape:
    """A flat ring 150 mm across, 14 mm wall, 18 mm tall: wider than the throw every way, its
    centroid in the hole; only its wall can be grasped."""
    points = arc(0.068, 0.0, 360.0, 49)[:-1]
    return _single(sweep(points, 0.014, 0.018, closed=True))


def horseshoe() -> Shape:
    """A 280-degree arc 152 mm across, 16 mm wall, 20 mm tall: centroid in empty space, wider
    than the throw across both its axes."""
    return _single(sweep(arc(0.068, 40.0, 320.0, 36), 0.016, 0.020))


def _single(swept: tuple[Piece, list[Piece]]) -> Shape:
    return [swept[0]], swept[1]


SHAPES: dict[str, Callable[[], Shape]] = {
    "ring": ring, "horseshoe": horseshoe, "hook": hook, "curved_handle": curved_handle,
    "slanted_block": slanted_block,
}


def mesh(name: str) -> Mesh:
    """Return the committed mesh called ``name``; raises KeyError for an unknown name."""
    if name not in SHAPES:
        raise KeyError(f"no hand-made mesh {name!r}; expected one of {sorted(SHAPES)}")
    return Mesh(str(MESH_DIR / f"{name}.obj"), str(MESH_DIR / f"{name}_pieces.obj"))


def build(out_dir: Path = MESH_DIR) -> list[Path]:
    """Write every shape's surface and pieces to ``out_dir``; return the files written."""
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for name, shape in SHAPES.items():
        surfaces, pieces = shape()
        for path, content in ((out_dir / f"{name}.obj", surfaces),
                              (out_dir / f"{name}_pieces.obj", pieces)):
            write_obj(path, content)
            written.append(path)
    return written
