"""The machine-shop set of the catalogue: 40 everyday workshop objects, 8 in each class.

Colour tells the classes apart: tools are dark metal (some with a dark red or amber tint), tubes
are white, blue or green, boxes are cardboard tan or battery-box orange, 3D prints are magenta,
pink or purple PLA, and scrap is rusty brown or bare light-grey metal. ``tools``, ``tubes``,
``boxes``, ``prints`` and ``scrap`` each return one class's eight objects; ``objects`` joins them
into ``MACHINE_SHOP``.
"""

import math

from .shapes import (
    COS30,
    ObjectSpec,
    Part,
    box,
    cylinder,
    cylinder_x,
    cylinder_y,
    hex_prism_x,
    lidded_box,
    make_spec,
    ring_x,
    ring_z,
)

# -- tools -----------------------------------------------------------------------------------


def _screwdriver(handle_r: float, handle_len: float, shaft_r: float, shaft_len: float,
                 tip: Part) -> tuple[Part, ...]:
    """A hex handle along -x from the origin and a steel shaft along +x, lying on a flat."""
    axis_z = handle_r * COS30
    return (*hex_prism_x(handle_r, handle_len, (-handle_len / 2, 0.0, axis_z)),
            cylinder_x(handle_r * 0.55, 0.012, (0.006, 0.0, axis_z)),
            cylinder_x(shaft_r, shaft_len, (shaft_len / 2, 0.0, axis_z)),
            Part(tip.shape, tip.size, (shaft_len + tip.pos[0], 0.0, axis_z), tip.rpy))


def _open_end_wrench() -> tuple[Part, ...]:
    """A 13/10 mm open-end spanner: a flat handle and a two-pronged jaw at each end."""
    z = 0.0045
    return (box(0.05, 0.007, 0.003, (0.0, 0.0, z)),
            box(0.006, 0.013, z, (0.056, 0.0, z)),
            box(0.009, 0.0045, z, (0.071, 0.0105, z)),
            box(0.009, 0.0045, z, (0.071, -0.0105, z)),
            box(0.005, 0.011, z, (-0.055, 0.0, z)),
            box(0.0075, 0.0035, z, (-0.0675, 0.0085, z)),
            box(0.0075, 0.0035, z, (-0.0675, -0.0085, z)))


def _adjustable_wrench() -> tuple[Part, ...]:
    """A 150 mm adjustable wrench: handle, head, fixed and sliding jaw, worm screw."""
    z = 0.006
    return (box(0.055, 0.009, 0.004, (-0.02, 0.0, z)),
            box(0.016, 0.016, z, (0.05, 0.0, z)),
            box(0.01, 0.006, z, (0.074, 0.017, z)),
            box(0.008, 0.005, 0.0055, (0.072, -0.013, 0.0055)),
            cylinder_y(0.005, 0.014, (0.046, -0.004, z)))


def _pliers() -> tuple[Part, ...]:
    """160 mm combination pliers: two splayed handles, pivot, jaws and nose."""
    z = 0.005
    return (box(0.05, 0.0065, z, (-0.045, 0.013, z), (0.0, 0.0, -0.12)),
            box(0.05, 0.0065, z, (-0.045, -0.013, z), (0.0, 0.0, 0.12)),
            cylinder(0.010, 0.011, (0.008, 0.0, 0.0055)),
            box(0.02, 0.009, z, (0.03, 0.0, z)),
            box(0.011, 0.005, 0.004, (0.06, 0.0, 0.004)))


def _hex_key_case() -> tuple[Part, ...]:
    """A folding hex-key set: a body, two pivot bosses and one key swung half out."""
    return (box(0.045, 0.012, 0.009, (0.0, 0.0, 0.009)),
            cylinder_y(0.008, 0.027, (0.037, 0.0, 0.009)),
            cylinder_y(0.008, 0.027, (-0.037, 0.0, 0.009)),
            box(0.016, 0.0016, 0.0016, (0.058, 0.0, 0.013)))


def _file() -> tuple[Part, ...]:
    """A flat file: hex handle, ferrule and a 150 mm blade."""
    axis_z = 0.013 * COS30
    return (*hex_prism_x(0.013, 0.09, (-0.045, 0.0, axis_z)),
            cylinder_x(0.008, 0.012, (0.006, 0.0, axis_z)),
            box(0.075, 0.009, 0.0022, (0.087, 0.0, axis_z)))


def _hammer() -> tuple[Part, ...]:
    """A small (250 mm) hammer lying on its side: handle along x, head across along y."""
    return (box(0.105, 0.011, 0.0085, (-0.02, 0.0, 0.012)),
            box(0.012, 0.045, 0.012, (0.097, 0.0, 0.012)),
            box(0.014, 0.014, 0.010, (0.097, 0.0, 0.012), (0.0, 0.0, math.pi / 4)))


def tools() -> tuple[ObjectSpec, ...]:
    """The eight tools."""
    flat_tip = box(0.006, 0.0032, 0.0008, (0.006, 0.0, 0.0))
    cross_tip = cylinder_x(0.002, 0.008, (0.004, 0.0, 0.0))
    t = "tool"
    return (
        make_spec("screwdriver_1", "flat screwdriver",
                  _screwdriver(0.016, 0.10, 0.003, 0.10, flat_tip), 0.075, 0.6,
                  (0.33, 0.09, 0.07), t),
        make_spec("screwdriver_2", "phillips screwdriver",
                  _screwdriver(0.015, 0.09, 0.0025, 0.075, cross_tip), 0.06, 0.6,
                  (0.30, 0.25, 0.05), t),
        make_spec("wrench_1", "open-end wrench", _open_end_wrench(), 0.09, 0.4,
                  (0.22, 0.23, 0.25), t),
        make_spec("wrench_2", "adjustable wrench", _adjustable_wrench(), 0.20, 0.4,
                  (0.30, 0.31, 0.33), t),
        make_spec("pliers_1", "combination pliers", _pliers(), 0.20, 0.6, (0.28, 0.07, 0.07), t),
        make_spec("hex_key_case_1", "hex key set case", _hex_key_case(), 0.15, 0.5,
                  (0.10, 0.10, 0.11), t),
        make_spec("file_1", "flat file", _file(), 0.12, 0.5, (0.16, 0.16, 0.17), t),
        make_spec("hammer_1", "small hammer", _hammer(), 0.30, 0.5, (0.29, 0.24, 0.06), t),
    )


# -- tubes -----------------------------------------------------------------------------------


def _squeeze_tube(radius: float, length: float, crimp_half_width: float,
                  cap_r: float, cap_len: float) -> tuple[Part, ...]:
    """A lying squeeze tube: round body, flat crimped end, round cap."""
    return (cylinder_x(radius, length, (0.0, 0.0, radius)),
            box(0.006, crimp_half_width, 0.0009, (-length / 2 - 0.005, 0.0, radius)),
            cylinder_x(cap_r, cap_len, (length / 2 + cap_len / 2, 0.0, radius)))


def _silicone_cartridge() -> tuple[Part, ...]:
    """A 300 ml cartridge lying on its side: barrel, rear rim and stepped nozzle."""
    r = 0.0245
    return (cylinder_x(r, 0.21, (0.0, 0.0, r)),
            cylinder_x(0.026, 0.004, (-0.103, 0.0, r)),
            cylinder_x(0.008, 0.03, (0.12, 0.0, r)),
            cylinder_x(0.0045, 0.04, (0.155, 0.0, r)))


def _epoxy_syringe() -> tuple[Part, ...]:
    """A double-barrel epoxy syringe: two barrels, finger flange, plunger, thumb pad, nozzle."""
    r = 0.0075
    return (cylinder_x(r, 0.085, (0.0, 0.0078, r)),
            cylinder_x(r, 0.085, (0.0, -0.0078, r)),
            box(0.0015, 0.02, r, (-0.044, 0.0, r)),
            box(0.02, 0.012, 0.005, (-0.065, 0.0, r)),
            box(0.002, 0.016, r, (-0.087, 0.0, r)),
            cylinder_x(0.004, 0.02, (0.0525, 0.0, r)))


def _paint_marker() -> tuple[Part, ...]:
    """A paint marker lying on its pocket clip: body, cap and clip."""
    axis_z = 0.0125
    return (cylinder_x(0.0085, 0.11, (0.0, 0.0, axis_z)),
            cylinder_x(0.0095, 0.04, (0.07, 0.0, axis_z)),
            box(0.014, 0.002, 0.0015, (0.071, 0.0, axis_z - 0.011)))


def _upright_bottle(body_r: float, body_h: float, neck_r: float, neck_h: float,
                    cap_r: float, cap_h: float) -> tuple[Part, ...]:
    """A standing can or bottle: body, neck or shoulder, cap."""
    return (cylinder(body_r, body_h, (0.0, 0.0, body_h / 2)),
            cylinder(neck_r, neck_h, (0.0, 0.0, body_h + neck_h / 2)),
            cylinder(cap_r, cap_h, (0.0, 0.0, body_h + neck_h + cap_h / 2)))


def tubes() -> tuple[ObjectSpec, ...]:
    """The eight tubes, cartridges and bottles."""
    t = "tube"
    return (
        make_spec("glue_tube_1", "glue tube", _squeeze_tube(0.011, 0.075, 0.016, 0.007, 0.018),
                  0.04, 0.5, (0.93, 0.93, 0.90), t),
        make_spec("silicone_cartridge_1", "silicone cartridge", _silicone_cartridge(), 0.38, 0.5,
                  (0.86, 0.89, 0.95), t),
        make_spec("grease_tube_1", "grease tube", _squeeze_tube(0.016, 0.12, 0.022, 0.006, 0.02),
                  0.12, 0.5, (0.12, 0.55, 0.22), t),
        make_spec("epoxy_syringe_1", "epoxy syringe", _epoxy_syringe(), 0.035, 0.5,
                  (0.25, 0.50, 0.90), t),
        make_spec("paint_marker_1", "paint marker", _paint_marker(), 0.02, 0.5,
                  (0.10, 0.30, 0.75), t),
        make_spec("lubricant_can_1", "lubricant spray can",
                  _upright_bottle(0.026, 0.14, 0.02, 0.012, 0.012, 0.025), 0.25, 0.4,
                  (0.12, 0.28, 0.65), t),
        make_spec("pvc_pipe_1", "PVC pipe offcut", ring_x(0.0185, 0.003, 0.10), 0.055, 0.45,
                  (0.90, 0.90, 0.87), t),
        make_spec("threadlock_bottle_1", "thread-lock bottle",
                  _upright_bottle(0.012, 0.045, 0.007, 0.008, 0.009, 0.02), 0.025, 0.5,
                  (0.15, 0.62, 0.30), t),
    )


# -- boxes -----------------------------------------------------------------------------------


def _hinged_case(lx: float, ly: float, lz: float) -> tuple[Part, ...]:
    """A flat plastic case with a hinge along its back edge and a latch at the front."""
    return (*lidded_box(lx, ly, lz, lz * 0.4),
            cylinder_x(0.003, lx * 0.7, (0.0, -ly / 2 - 0.002, lz - 0.004)),
            box(0.008, 0.002, 0.004, (0.0, ly / 2 + 0.001, lz - 0.006)))


def boxes() -> tuple[ObjectSpec, ...]:
    """The eight boxes and cases."""
    b = "box"
    return (
        make_spec("battery_box_1", "battery box", lidded_box(0.11, 0.07, 0.03, 0.008), 0.20, 0.5,
                  (0.95, 0.50, 0.08), b),
        make_spec("screw_box_1", "screw box", lidded_box(0.08, 0.05, 0.035, 0.01), 0.25, 0.6,
                  (0.70, 0.54, 0.34), b),
        make_spec("fuse_box_1", "fuse assortment box", _hinged_case(0.09, 0.055, 0.02), 0.07, 0.45,
                  (0.92, 0.45, 0.12), b),
        make_spec("drill_bit_case_1", "drill-bit case", _hinged_case(0.13, 0.055, 0.018), 0.22,
                  0.45, (0.85, 0.40, 0.10), b),
        make_spec("cardboard_box_1", "small cardboard box", lidded_box(0.10, 0.08, 0.06, 0.004),
                  0.09, 0.6, (0.74, 0.58, 0.38), b),
        make_spec("relay_box_1", "relay box", lidded_box(0.085, 0.045, 0.04, 0.006), 0.12, 0.6,
                  (0.80, 0.66, 0.46), b),
        make_spec("tape_box_1", "tape box", lidded_box(0.09, 0.09, 0.05, 0.005), 0.14, 0.6,
                  (0.66, 0.50, 0.30), b),
        make_spec("connector_box_1", "connector box", _hinged_case(0.11, 0.065, 0.025), 0.12, 0.45,
                  (1.00, 0.58, 0.18), b),
    )


# -- 3D prints -------------------------------------------------------------------------------


def _l_bracket() -> tuple[Part, ...]:
    """A 40 x 40 x 30 mm printed L bracket with a corner gusset."""
    return (box(0.02, 0.015, 0.002, (0.02, 0.0, 0.002)),
            box(0.002, 0.015, 0.018, (0.002, 0.0, 0.022)),
            box(0.01, 0.002, 0.002, (0.009, 0.0, 0.011), (0.0, -math.pi / 4, 0.0)))


def _hinge() -> tuple[Part, ...]:
    """A printed butt hinge lying open: two leaves and the knuckle."""
    return (box(0.015, 0.02, 0.0015, (0.0175, 0.0, 0.0015)),
            box(0.015, 0.02, 0.0015, (-0.0175, 0.0, 0.0015)),
            cylinder_y(0.005, 0.04, (0.0, 0.0, 0.005)))


def _gear() -> tuple[Part, ...]:
    """A 54 mm spur gear lying flat: disc, hub and twelve teeth."""
    teeth = tuple(box(0.003, 0.002, 0.004, (0.024 * math.cos(a), 0.024 * math.sin(a), 0.004),
                      (0.0, 0.0, a)) for a in (math.pi * k / 6 for k in range(12)))
    return (cylinder(0.022, 0.008, (0.0, 0.0, 0.004)), cylinder(0.008, 0.012, (0.0, 0.0, 0.006)),
            *teeth)


def _clip() -> tuple[Part, ...]:
    """A printed U clip lying flat: back, two arms and inward hooks."""
    z = 0.005
    return (box(0.002, 0.009, z, (-0.012, 0.0, z)),
            box(0.012, 0.0015, z, (0.0, 0.0075, z)),
            box(0.012, 0.0015, z, (0.0, -0.0075, z)),
            box(0.0015, 0.0025, z, (0.0105, 0.0045, z)),
            box(0.0015, 0.0025, z, (0.0105, -0.0045, z)))


def _cable_holder() -> tuple[Part, ...]:
    """A cable comb: a base strip with four upright fingers."""
    fingers = tuple(box(0.002, 0.01, 0.007, (x, 0.0, 0.01))
                    for x in (-0.021, -0.007, 0.007, 0.021))
    return (box(0.025, 0.01, 0.0015, (0.0, 0.0, 0.0015)), *fingers)


def _knob() -> tuple[Part, ...]:
    """A control knob: skirt, grip and pointer ridge."""
    return (cylinder(0.018, 0.004, (0.0, 0.0, 0.002)),
            cylinder(0.014, 0.018, (0.0, 0.0, 0.013)),
            box(0.006, 0.0015, 0.001, (0.006, 0.0, 0.023)))


def _enclosure_lid() -> tuple[Part, ...]:
    """A 100 x 60 mm enclosure lid lying rim down: top plate and four rim walls."""
    return (box(0.05, 0.03, 0.0015, (0.0, 0.0, 0.0105)),
            box(0.05, 0.0015, 0.0045, (0.0, 0.0285, 0.0045)),
            box(0.05, 0.0015, 0.0045, (0.0, -0.0285, 0.0045)),
            box(0.0015, 0.027, 0.0045, (0.0485, 0.0, 0.0045)),
            box(0.0015, 0.027, 0.0045, (-0.0485, 0.0, 0.0045)))


def prints() -> tuple[ObjectSpec, ...]:
    """The eight 3D-printed parts, all in magenta, pink or purple PLA."""
    d = "3d_print"
    return (
        make_spec("bracket_1", "L bracket", _l_bracket(), 0.012, 0.45, (0.92, 0.10, 0.72), d),
        make_spec("hinge_1", "printed hinge", _hinge(), 0.01, 0.45, (0.55, 0.15, 0.85), d),
        make_spec("gear_1", "spur gear", _gear(), 0.012, 0.45, (1.00, 0.30, 0.65), d),
        make_spec("clip_1", "U clip", _clip(), 0.003, 0.45, (0.70, 0.30, 1.00), d),
        make_spec("spacer_1", "spacer ring", ring_z(0.0125, 0.004, 0.01), 0.004, 0.45,
                  (0.85, 0.05, 0.50), d),
        make_spec("cable_holder_1", "cable holder", _cable_holder(), 0.006, 0.45,
                  (0.78, 0.35, 0.85), d),
        make_spec("knob_1", "control knob", _knob(), 0.01, 0.5, (0.60, 0.10, 0.60), d),
        make_spec("enclosure_lid_1", "enclosure lid", _enclosure_lid(), 0.03, 0.45,
                  (0.95, 0.20, 0.85), d),
    )


# -- scrap -----------------------------------------------------------------------------------


def _sheet_offcut() -> tuple[Part, ...]:
    """A 1.5 mm sheet-metal offcut with one edge folded up 12 mm."""
    return (box(0.04, 0.025, 0.00075, (0.0, 0.0, 0.00075)),
            box(0.04, 0.00075, 0.006, (0.0, 0.02425, 0.006)))


def _bent_strip() -> tuple[Part, ...]:
    """A 20 x 3 mm flat bar bent into a shallow inverted V, resting on its two ends."""
    a, half = math.radians(15), 0.03
    return (box(half, 0.01, 0.0015, (-half * math.cos(a), 0.0, -half * math.sin(a)), (0, -a, 0)),
            box(half, 0.01, 0.0015, (half * math.cos(a), 0.0, -half * math.sin(a)), (0, a, 0)))


def _extrusion() -> tuple[Part, ...]:
    """An 80 mm offcut of 20 x 20 slotted aluminium profile, lying along x."""
    corners = tuple(box(0.04, 0.0035, 0.0035, (0.0, sy * 0.0065, 0.01 + sz * 0.0065))
                    for sy in (-1, 1) for sz in (-1, 1))
    return (*corners, box(0.04, 0.004, 0.004, (0.0, 0.0, 0.01)))


def _bolt(x: float, y: float, axis_z: float, yaw: float) -> tuple[Part, ...]:
    """An M8 x 40 bolt with its nut, lying with the axis at ``axis_z`` and turned by ``yaw``."""
    c, s = math.cos(yaw), math.sin(yaw)

    def along(d: float) -> tuple[float, float, float]:
        return (x + d * c, y + d * s, axis_z)

    return (box(0.0027, 0.0065, 0.0065, along(-0.0227), (0.0, 0.0, yaw)),
            cylinder_x(0.004, 0.04, along(0.0), yaw),
            box(0.0033, 0.0065, 0.0065, along(0.0133), (0.0, 0.0, yaw)))


def _cable_bundle() -> tuple[Part, ...]:
    """Five 6 mm cable offcuts of different lengths stacked three below, two above."""
    r, pitch = 0.0032, 0.0065
    upper_z = r + math.sqrt(pitch**2 - (pitch / 2) ** 2)
    return (cylinder_x(r, 0.12, (0.0, -pitch, r)),
            cylinder_x(r, 0.14, (0.01, 0.0, r)),
            cylinder_x(r, 0.10, (-0.008, pitch, r)),
            cylinder_x(r, 0.13, (0.004, -pitch / 2, upper_z)),
            cylinder_x(r, 0.11, (-0.004, pitch / 2, upper_z)))


def _chip_pile() -> tuple[Part, ...]:
    """A small clump of steel turning chips: five lying flat, three tilted on top."""
    return (box(0.008, 0.003, 0.001, (0.0, 0.0, 0.001), (0.0, 0.0, 0.3)),
            box(0.007, 0.0025, 0.001, (0.008, 0.006, 0.001), (0.0, 0.0, 1.2)),
            box(0.009, 0.003, 0.001, (-0.007, 0.005, 0.001), (0.0, 0.0, -0.6)),
            box(0.006, 0.003, 0.001, (0.004, -0.008, 0.001), (0.0, 0.0, 2.0)),
            box(0.008, 0.002, 0.001, (-0.006, -0.006, 0.001), (0.0, 0.0, 0.9)),
            box(0.008, 0.003, 0.001, (0.002, 0.001, 0.0045), (0.3, 0.2, 0.7)),
            box(0.007, 0.002, 0.0012, (-0.003, 0.002, 0.0065), (-0.4, 0.3, -1.0)),
            box(0.006, 0.003, 0.001, (0.001, -0.002, 0.0088), (0.5, -0.3, 2.2)))


def scrap() -> tuple[ObjectSpec, ...]:
    """The eight pieces of scrap."""
    s = "scrap"
    bolts = (*_bolt(0.0, -0.007, 0.0065, 0.0), *_bolt(0.008, 0.007, 0.0065, 0.0),
             *_bolt(0.004, 0.0, 0.0195, 0.5))
    return (
        make_spec("sheet_metal_1", "sheet-metal offcut", _sheet_offcut(), 0.06, 0.4,
                  (0.68, 0.69, 0.71), s),
        make_spec("bent_strip_1", "bent steel strip", _bent_strip(), 0.055, 0.55,
                  (0.50, 0.25, 0.10), s),
        make_spec("extrusion_1", "aluminium extrusion offcut", _extrusion(), 0.045, 0.45,
                  (0.76, 0.77, 0.80), s),
        make_spec("wood_block_1", "wood block offcut", (box(0.045, 0.0225, 0.0125),), 0.046, 0.55,
                  (0.46, 0.33, 0.20), s),
        make_spec("bolt_cluster_1", "rusty bolt cluster", bolts, 0.09, 0.6, (0.48, 0.24, 0.10), s),
        make_spec("sponge_1", "dirty sponge",
                  (box(0.05, 0.0325, 0.0125, (0.0, 0.0, 0.0125)),
                   box(0.05, 0.0325, 0.0025, (0.0, 0.0, 0.0275))),
                  0.012, 1.0, (0.55, 0.53, 0.47), s),
        make_spec("cable_bundle_1", "cable offcut bundle", _cable_bundle(), 0.06, 0.6,
                  (0.58, 0.58, 0.60), s),
        make_spec("chip_pile_1", "pile of steel chips", _chip_pile(), 0.01, 0.5,
                  (0.70, 0.71, 0.74), s),
    )
