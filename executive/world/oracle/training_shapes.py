"""Random adversarial and irregular objects for the training heaps, none of them a benchmark
object.

``random_adversarial`` draws the kinds of shape that defeat a centroid grasp, at random sizes:
arcs from a short C to a full ring (up to 170 mm across), hooks with or without a tall boss,
bent tapered handles, zigzag bars, mallets with a dense head and angle brackets. Swept shapes
are written to the mesh cache (``meshes.generated_obj``), split exactly into convex pieces.
``random_irregular`` takes a mesh from pybullet's random set, from the indices the benchmark
never uses (``random_set.training_indices``).
"""

from __future__ import annotations

import numpy as np

from ..catalogue import random_set
from ..catalogue.meshes import Mesh, Piece, arc, generated_obj, sweep, upright_prism
from ..catalogue.shapes import ObjectSpec, box, make_mesh_spec, make_spec, slab

KINDS = ("arc", "hook", "handle", "zigzag", "mallet", "bracket")


def random_adversarial(rng: np.random.Generator, index: int) -> ObjectSpec:
    """Return a random shape of one of ``KINDS``, as the class ``scrap``."""
    kind = KINDS[int(rng.integers(len(KINDS)))]
    colour = tuple(rng.uniform(0.2, 0.9, 3))
    friction = float(rng.uniform(0.4, 0.8))
    name = f"random_{kind}_{index}"
    if kind == "mallet":
        length, head = rng.uniform(0.08, 0.16), rng.uniform((0.02, 0.03, 0.025),
                                                             (0.04, 0.06, 0.05))
        thick = rng.uniform(0.012, 0.02)
        parts = (slab(0.0, -thick / 2, length, thick / 2, thick * 0.9),
                 slab(length, -head[1] / 2, length + head[0], head[1] / 2, head[2]))
        return make_spec(name, "random mallet", parts, float(rng.uniform(0.2, 0.7)), friction,
                         colour, cls="scrap", densities=(1.0, float(rng.uniform(3.0, 12.0))))
    if kind == "bracket":
        length, width = rng.uniform(0.06, 0.12), rng.uniform(0.03, 0.06)
        plate, wall, tall = rng.uniform(0.005, 0.012), rng.uniform(0.004, 0.01), \
            rng.uniform(0.025, 0.055)
        parts = (slab(0.0, -width / 2, length, width / 2, plate),
                 box(wall / 2, width / 2, tall / 2, (wall / 2, 0.0, tall / 2)))
        return make_spec(name, "random bracket", parts, float(rng.uniform(0.05, 0.25)),
                         friction, colour, cls="scrap")
    surfaces, pieces = _swept(kind, rng)
    mesh = Mesh(generated_obj(surfaces), generated_obj(pieces))
    mass = float(np.clip(mesh.geometry().volume_m3 * rng.uniform(600, 3000), 0.02, 0.6))
    return make_mesh_spec(name, f"random {kind}", mesh, mass, friction, colour, cls="scrap")


def _swept(kind: str, rng: np.random.Generator) -> tuple[list[Piece], list[Piece]]:
    """Return the surfaces and pieces of a random swept shape of ``kind``."""
    width, height = rng.uniform(0.008, 0.022), rng.uniform(0.008, 0.03)
    if kind == "arc":
        radius, span = rng.uniform(0.03, 0.08), rng.uniform(120.0, 360.0)
        start = rng.uniform(0.0, 360.0)
        closed = span > 350.0
        points = (arc(radius, 0.0, 360.0, 46)[:-1] if closed
                  else arc(radius, start, start + span, max(8, int(span / 8))))
        surface, pieces = sweep(points, width, height, closed=closed)
        return [surface], pieces
    if kind == "hook":
        shank = rng.uniform(0.05, 0.12)
        radius, turn = rng.uniform(0.015, 0.04), rng.uniform(120.0, 240.0)
        straight = np.column_stack([np.linspace(0.0, shank, 6), np.zeros(6)])[:-1]
        curl = arc(radius, -90.0, -90.0 + turn, 16, centre=(shank, radius))
        surface, pieces = sweep(np.vstack([straight, curl]), width, height)
        if rng.random() < 0.5:
            boss = upright_prism(rng.uniform(0.008, 0.015), rng.uniform(0.02, 0.045), sides=12)
            return [surface, boss], pieces + [boss]
        return [surface], pieces
    if kind == "handle":
        radius, span = rng.uniform(0.05, 0.15), rng.uniform(30.0, 110.0)
        points = arc(radius, -span / 2, span / 2, 14)
        taper = np.linspace(1.0, rng.uniform(0.3, 0.8), len(points))
        surface, pieces = sweep(points, width * 1.3 * taper, height * 1.2 * taper)
        return [surface], pieces
    corners = np.cumsum(rng.uniform(-0.06, 0.06, (int(rng.integers(3, 6)), 2)), axis=0)
    surface, pieces = sweep(corners, width, height)
    return [surface], pieces


def random_irregular(rng: np.random.Generator, index: int) -> ObjectSpec:
    """Return a mesh from pybullet's random set that the benchmark never uses."""
    indices = random_set.training_indices()
    chosen = indices[int(rng.integers(len(indices)))]
    mesh = random_set.scaled_mesh(chosen)
    assert mesh is not None
    mass = float(np.clip(mesh.geometry().volume_m3 * random_set.DENSITY_KG_M3, 0.02, 0.6))
    return make_mesh_spec(f"random_mesh_{chosen:03d}_{index}", f"random mesh {chosen:03d}",
                          mesh, mass, float(rng.uniform(0.4, 0.8)),
                          tuple(rng.uniform(0.2, 0.9, 3)), cls="scrap")
