"""Irregular objects from the procedurally generated set that ships with pybullet.

``pybullet_data/random_urdfs/NNN/NNN.obj`` (NNN from 000 to 999) are irregular blobs, each a
union of convex pieces, one OBJ object each, which pybullet builds as a compound. No download is
needed and the files are the same on every machine with pybullet 3.2.7.

The selection rule, fixed before any policy was measured on these objects:

1. each mesh rests on its most stable face (``meshes.stable_rotation``) and is scaled uniformly
   so that its longer horizontal extent is ``LENGTH_M`` (90 mm);
2. it is kept if its vertices are finite, it has at least ``MIN_PIECES`` (3) convex pieces
   (so it is not convex), it stands at most ``MAX_HEIGHT_M`` (60 mm) tall, and its shorter
   horizontal extent is from 25 to 80 mm (so the 135 mm jaws span it with room);
3. the benchmark takes the first ``BENCHMARK_COUNT`` (4) kept indices counting up from 0; the
   training heaps draw from the kept indices from ``TRAINING_START`` (500) up, so the two never
   share a mesh.

``scaled_mesh`` applies the rule to one index; ``benchmark_indices`` and ``training_indices``
return the two sets.
"""

from __future__ import annotations

import functools
import itertools
from collections.abc import Iterator
from pathlib import Path

import pybullet_data

from .meshes import Mesh, read_obj

LENGTH_M = 0.09
MIN_PIECES = 3
MAX_HEIGHT_M = 0.06
WIDTH_RANGE_M = (0.025, 0.08)
BENCHMARK_COUNT = 4
TRAINING_START = 500
COUNT = 1000
DENSITY_KG_M3 = 600.0
"""Hard plastic or wood."""


def mesh_path(index: int) -> Path:
    """Return the OBJ file of the random object ``index`` (0-999)."""
    return Path(pybullet_data.getDataPath()) / "random_urdfs" / f"{index:03d}" / f"{index:03d}.obj"


def scaled_mesh(index: int) -> Mesh | None:
    """Return the random object ``index`` at the scale the rule gives it, or None when the rule
    leaves it out."""
    try:
        pieces = read_obj(mesh_path(index))
    except ValueError:
        return None
    if len(pieces) < MIN_PIECES:
        return None
    unit = Mesh(str(mesh_path(index)), str(mesh_path(index)), 1.0, rest=True).geometry()
    extent = unit.hi - unit.lo
    scale = LENGTH_M / max(extent[0], extent[1])
    size = extent * scale
    if size[2] > MAX_HEIGHT_M or not WIDTH_RANGE_M[0] <= min(size[0], size[1]) <= WIDTH_RANGE_M[1]:
        return None
    return Mesh(str(mesh_path(index)), str(mesh_path(index)), float(scale), rest=True)


def _kept(indices: range) -> Iterator[int]:
    return (i for i in indices if scaled_mesh(i) is not None)


@functools.lru_cache(maxsize=1)
def benchmark_indices() -> tuple[int, ...]:
    """Return the random objects in the benchmark: the first kept ones."""
    return tuple(itertools.islice(_kept(range(TRAINING_START)), BENCHMARK_COUNT))


@functools.lru_cache(maxsize=1)
def training_indices() -> tuple[int, ...]:
    """Return the random objects training heaps draw from: kept, from TRAINING_START up."""
    return tuple(_kept(range(TRAINING_START, COUNT)))
