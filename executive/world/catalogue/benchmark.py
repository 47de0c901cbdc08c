"""The benchmark set of the catalogue: 25 graded test objects.

``level1`` returns ten basic shapes (yellow), ``level2`` eight adversarial contours (red) and
``level3`` seven hard cases: thin, tiny, heavy, slippery, irregular (teal). ``objects`` joins
them into ``BENCHMARK``.
"""

import math

from .shapes import (
    ORIGIN,
    ObjectSpec,
    Part,
    bar,
    box,
    cylinder,
    cylinder_x,
    hex_prism_z,
    make_spec,
    slab,
    sphere,
    volume,
)


def level1() -> tuple[ObjectSpec, ...]:
    """Ten basic shapes in yellow."""
    return (
        make_spec("l1_cube", "5 cm cube", (box(0.025, 0.025, 0.025),), 0.05, 0.6,
                  (0.95, 0.85, 0.10), level=1),
        make_spec("l1_cuboid", "cuboid", (box(0.04, 0.025, 0.015),), 0.07, 0.6,
                  (0.95, 0.80, 0.15), level=1),
        make_spec("l1_plate", "flat plate", (box(0.05, 0.035, 0.006),), 0.06, 0.6,
                  (0.90, 0.85, 0.20), level=1),
        make_spec("l1_cylinder_upright", "upright cylinder", (cylinder(0.025, 0.06),), 0.07, 0.6,
                  (1.00, 0.85, 0.05), level=1),
        make_spec("l1_cylinder_lying", "lying cylinder", (cylinder_x(0.02, 0.10, ORIGIN),), 0.07,
                  0.6, (0.95, 0.75, 0.10), level=1),
        make_spec("l1_hex_prism", "hexagonal prism", hex_prism_z(0.03, 0.04), 0.05, 0.6,
                  (0.90, 0.80, 0.05), level=1),
        make_spec("l1_tall_box", "tall box", (box(0.02, 0.02, 0.06),), 0.10, 0.6,
                  (1.00, 0.90, 0.20), level=1),
        make_spec("l1_small_cube", "3 cm cube", (box(0.015, 0.015, 0.015),), 0.015, 0.6,
                  (0.95, 0.90, 0.10), level=1),
        make_spec("l1_large_box", "10 cm box", (box(0.05, 0.05, 0.05),), 0.25, 0.6,
                  (0.85, 0.75, 0.10), level=1),
        make_spec("l1_disc", "disc", (cylinder(0.04, 0.012),), 0.035, 0.6,
                  (1.00, 0.80, 0.25), level=1),
    )


def level2() -> tuple[ObjectSpec, ...]:
    """Eight adversarial contours in red: 20 mm arms, 20 mm thick."""
    t, w = 0.02, 0.02
    star = tuple(box(0.045, 0.008, t / 2, (0.0, 0.0, t / 2), (0.0, 0.0, k * math.pi / 4))
                 for k in range(4))
    crescent = tuple(box(0.008, 0.035 * math.sin(math.radians(20)) + 0.003, t / 2,
                         (0.035 * math.cos(a), 0.035 * math.sin(a), t / 2), (0.0, 0.0, a))
                     for a in (math.radians(d) for d in (-80, -40, 0, 40, 80)))
    shapes = (
        ("l2_l_shape", "L shape", (slab(0, 0, 0.08, w, t), slab(0, w, w, 0.07, t))),
        ("l2_t_shape", "T shape", (slab(0, 0.05, 0.08, 0.07, t), slab(0.03, 0, 0.05, 0.05, t))),
        ("l2_cross", "cross", (slab(0, 0.03, 0.08, 0.05, t), slab(0.03, 0, 0.05, 0.08, t))),
        ("l2_u_shape", "U shape", (slab(0, 0, 0.07, w, t), slab(0, w, w, 0.07, t),
                                   slab(0.05, w, 0.07, 0.07, t))),
        ("l2_z_shape", "Z shape", (slab(0, 0.06, 0.07, 0.08, t), slab(0, 0, 0.07, w, t),
                                   bar(0.06, 0.07, 0.01, 0.01, w, t))),
        ("l2_star", "eight-point star", star),
        ("l2_e_shape", "E shape", (slab(0, 0, w, 0.08, t), slab(w, 0, 0.06, 0.015, t),
                                   slab(w, 0.0325, 0.06, 0.0475, t),
                                   slab(w, 0.065, 0.06, 0.08, t))),
        ("l2_crescent", "crescent", crescent),
    )
    reds = ((0.85, 0.15, 0.15), (0.80, 0.10, 0.20), (0.90, 0.20, 0.10), (0.75, 0.12, 0.12))
    return tuple(make_spec(object_id, name, parts, 500 * sum(volume(q) for q in parts), 0.6,
                           reds[i % len(reds)], level=2)
                 for i, (object_id, name, parts) in enumerate(shapes))


def _wedge() -> tuple[Part, ...]:
    """An 80 x 50 mm ramp rising to 30 mm, as a staircase of five 6 mm steps."""
    return tuple(box(0.008 * (5 - i), 0.025, 0.003, (0.008 * (5 - i), 0.0, 0.003 + 0.006 * i))
                 for i in range(5))


def _irregular() -> tuple[Part, ...]:
    """A lumpy compound: a flat base with two tilted blocks and a ball stuck on top."""
    return (box(0.025, 0.015, 0.0075, (0.0, 0.0, 0.0075)),
            box(0.02, 0.01, 0.012, (0.012, 0.006, 0.02), (0.4, 0.3, 0.6)),
            box(0.015, 0.012, 0.008, (-0.014, -0.006, 0.018), (-0.5, 0.2, -0.3)),
            sphere(0.011, (-0.004, 0.008, 0.03)))


def level3() -> tuple[ObjectSpec, ...]:
    """Seven hard objects in teal."""
    return (
        make_spec("l3_thin_rod", "thin long rod", (cylinder_x(0.004, 0.20, ORIGIN),), 0.027, 0.4,
                  (0.10, 0.70, 0.70), level=3),
        make_spec("l3_thin_sheet", "3 mm sheet", (box(0.05, 0.035, 0.0015),), 0.057, 0.4,
                  (0.15, 0.65, 0.65), level=3),
        make_spec("l3_tiny_cube", "2 cm cube", (box(0.01, 0.01, 0.01),), 0.006, 0.5,
                  (0.05, 0.75, 0.70), level=3),
        make_spec("l3_wedge", "wedge", _wedge(), 0.05, 0.6, (0.10, 0.60, 0.60), level=3),
        make_spec("l3_heavy_block", "heavy steel block", (box(0.03, 0.02, 0.024),), 0.9, 0.5,
                  (0.20, 0.55, 0.55), level=3),
        make_spec("l3_slippery_cylinder", "slippery cylinder", (cylinder(0.025, 0.08),), 0.12, 0.3,
                  (0.10, 0.80, 0.75), level=3),
        make_spec("l3_irregular", "irregular tilted compound", _irregular(), 0.06, 0.6,
                  (0.05, 0.65, 0.75), level=3),
    )
