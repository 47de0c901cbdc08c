"""The object catalogue the HSR clears from the floor: its two sets and look-up by id.

* ``MACHINE_SHOP``: 40 everyday workshop objects, 8 in each of the five ``CLASSES``, built in
  ``machine_shop``.
* ``BENCHMARK``: 25 graded test objects, built in ``benchmark``. Level 1 is basic shapes, level 2
  adversarial shapes, level 3 irregular meshes.
* ``HARD_CASES``: seven hard objects (thin, tiny, heavy, slippery), the benchmark's former level
  3, for missions and tests.
* ``PREFERENCE``: five handle-and-head tools (scoop, ladle, brush, spatula, hammer), each of one
  colour, for learning an operator's grasp preference, built in ``preference`` (which also draws
  random variants of them; variants are not found by ``by_id``).

Every object weighs at most 1.2 kg and has a grasp for a parallel-jaw gripper with a 135 mm throw:
most fit between the jaws across some horizontal direction; a few adversarial ones (the ring, the
horseshoe) are wider every way and can be gripped only by their wall. The object types, their
geometry and ``spawn`` (which builds an object in pybullet) live in ``shapes``; ``CLASSES``,
``ObjectSpec``, ``Part`` and ``spawn`` are re-exported here.
"""

import difflib

from .benchmark import hard_cases, level1, level2, level3
from .machine_shop import boxes, prints, scrap, tools, tubes
from .preference import preference
from .shapes import CLASSES, ObjectSpec, Part, spawn

__all__ = ["BENCHMARK", "CLASSES", "HARD_CASES", "MACHINE_SHOP", "PREFERENCE", "ObjectSpec", "Part",
           "by_id", "spawn"]

MACHINE_SHOP: tuple[ObjectSpec, ...] = tools() + tubes() + boxes() + prints() + scrap()
BENCHMARK: tuple[ObjectSpec, ...] = level1() + level2() + level3()
HARD_CASES: tuple[ObjectSpec, ...] = hard_cases()
PREFERENCE: tuple[ObjectSpec, ...] = preference()
_ALL = MACHINE_SHOP + BENCHMARK + HARD_CASES + PREFERENCE


# -- access ----------------------------------------------------------------------------------


def by_id(object_id: str) -> ObjectSpec:
    """Return the machine-shop, benchmark, hard-case or preference object called ``object_id``.

    Raises KeyError, naming the closest ids, when there is none.
    """
    for spec in _ALL:
        if spec.id == object_id:
            return spec
    close = difflib.get_close_matches(object_id, [s.id for s in _ALL], n=3, cutoff=0.4)
    hint = f"; did you mean {', '.join(close)}?" if close else ""
    raise KeyError(f"no object with id {object_id!r}{hint}")
