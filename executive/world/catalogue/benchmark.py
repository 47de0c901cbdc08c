"""The benchmark set of the catalogue: 25 graded test objects.

``level1`` returns ten basic shapes (yellow); ``level2`` eight adversarial shapes (red): four
contours made of bars and four that defeat a grasp at the centroid (a ring and a horseshoe
wider than the jaws' throw every way, a mallet whose steel head holds the mass far from its
footprint's centre, an angle bracket whose tall flange sets a centroid grasp above its plate);
``level3`` seven irregular meshes (teal): four from pybullet's random set (``random_set``) and
three hand-made (``handmade``: a hook, a curved tapered handle, a block with a slanted top).
``objects`` joins them into ``BENCHMARK``; ``docs/grasping.md`` says why each level is hard.
"""


from . import handmade, random_set
from .shapes import (
    ORIGIN,
    ObjectSpec,
    Part,
    box,
    cylinder,
    cylinder_x,
    hex_prism_z,
    make_mesh_spec,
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
    """Eight adversarial shapes in red: four contours of 20 mm bars and four that defeat a
    centroid grasp."""
    t, w = 0.02, 0.02
    contours = (
        ("l2_l_shape", "L shape", (slab(0, 0, 0.08, w, t), slab(0, w, w, 0.07, t))),
        ("l2_t_shape", "T shape", (slab(0, 0.05, 0.08, 0.07, t), slab(0.03, 0, 0.05, 0.05, t))),
        ("l2_cross", "cross", (slab(0, 0.03, 0.08, 0.05, t), slab(0.03, 0, 0.05, 0.08, t))),
        ("l2_e_shape", "E shape", (slab(0, 0, w, 0.08, t), slab(w, 0, 0.06, 0.015, t),
                                   slab(w, 0.0325, 0.06, 0.0475, t),
                                   slab(w, 0.065, 0.06, 0.08, t))),
    )
    reds = ((0.85, 0.15, 0.15), (0.80, 0.10, 0.20), (0.90, 0.20, 0.10), (0.75, 0.12, 0.12))
    bars = tuple(make_spec(object_id, name, parts, 500 * sum(volume(q) for q in parts), 0.6,
                           reds[i % len(reds)], level=2)
                 for i, (object_id, name, parts) in enumerate(contours))
    return bars + (
        make_mesh_spec("l2_ring", "ring 150 mm across", handmade.mesh("ring"), 0.11, 0.6,
                       (0.85, 0.20, 0.20), level=2),
        make_mesh_spec("l2_horseshoe", "horseshoe 152 mm across", handmade.mesh("horseshoe"),
                       0.10, 0.6, (0.80, 0.15, 0.25), level=2),
        make_spec("l2_mallet", "mallet with a steel head", _mallet(), 0.55, 0.6,
                  (0.90, 0.25, 0.15), level=2, densities=(0.7, 7.8)),
        make_spec("l2_bracket", "angle bracket", _bracket(), 0.12, 0.6, (0.78, 0.18, 0.18),
                  level=2),
    )


def _mallet() -> tuple:
    """A 150 mm wooden handle, 18 x 16 mm, ending in a 30 x 50 x 44 mm steel head."""
    return (slab(0.0, -0.009, 0.15, 0.009, 0.016), slab(0.15, -0.025, 0.18, 0.025, 0.044))


def _bracket() -> tuple:
    """An aluminium angle: a 110 x 45 x 8 mm plate with a 6 mm flange 45 mm tall at one end."""
    return (slab(0.0, -0.0225, 0.11, 0.0225, 0.008),
            box(0.003, 0.0225, 0.0225, (0.003, 0.0, 0.0225)))


def level3() -> tuple[ObjectSpec, ...]:
    """Seven irregular meshes in teal: four from pybullet's random set, three hand-made."""
    teals = ((0.10, 0.70, 0.70), (0.15, 0.65, 0.65), (0.05, 0.75, 0.70), (0.10, 0.60, 0.60))
    randoms = []
    for n, index in enumerate(random_set.benchmark_indices()):
        mesh = random_set.scaled_mesh(index)
        assert mesh is not None
        mass = random_set.DENSITY_KG_M3 * mesh.geometry().volume_m3
        randoms.append(make_mesh_spec(f"l3_random_{index:03d}", f"random object {index:03d}",
                                      mesh, mass, 0.6, teals[n % len(teals)], level=3))
    return tuple(randoms) + (
        make_mesh_spec("l3_hook", "J hook", handmade.mesh("hook"), 0.09, 0.5,
                       (0.20, 0.55, 0.55), level=3),
        make_mesh_spec("l3_curved_handle", "curved tapered handle",
                       handmade.mesh("curved_handle"), 0.05, 0.6, (0.10, 0.80, 0.75), level=3),
        make_mesh_spec("l3_slanted_block", "block with a slanted top",
                       handmade.mesh("slanted_block"), 0.04, 0.6, (0.05, 0.65, 0.75), level=3),
    )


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


def hard_cases() -> tuple[ObjectSpec, ...]:
    """Seven hard objects in teal: thin, tiny, heavy, slippery and a tilted compound. The
    benchmark's level 3 before it held meshes; kept for missions and tests (``HARD_CASES``)."""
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
