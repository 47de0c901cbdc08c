"""The plan stage's rules over any policy's grasps: those across a low part's narrow side, near
its middle, or through a compact low part's middle, go ahead of the rest; none leaves the palm
on a tall object's top, none the tips within the lift's error of the floor."""

from __future__ import annotations

import numpy as np
import pytest

from executive.robot.hsr import TCP_FROM_PALM_M
from executive.skills.control import GraspPose
from executive.skills.grasping import GraspCandidate
from executive.skills.grasping.pca import PALM_CLEARANCE_M
from executive.skills.perception import Detection
from executive.skills.stages.grasp import FLOOR_GRASP_TCP_M
from executive.skills.stages.plan import LOW_PART_M, low_part_order, palm_clear, tips_clear


def lying(length_m: float, width_m: float, height_m: float, yaw: float) -> Detection:
    """A detection of a box footprint centred at (1, 0), its long side at ``yaw``."""
    u, v = np.meshgrid(np.linspace(-0.5, 0.5, 40), np.linspace(-0.5, 0.5, 25))
    local = np.column_stack([u.ravel() * length_m, v.ravel() * width_m])
    c, s = np.cos(yaw), np.sin(yaw)
    xy = local @ np.array([[c, s], [-s, c]]) + (1.0, 0.0)
    points = np.column_stack([xy, np.full(len(xy), height_m)])
    return Detection(np.zeros((4, 4), bool), points, points.mean(axis=0), height_m, (0, 0, 4, 4))


def candidate(along_m: float, theta: float, yaw: float, quality: float) -> GraspCandidate:
    x, y = 1.0 + along_m * np.cos(yaw), along_m * np.sin(yaw)
    return GraspCandidate(GraspPose(x, y, 0.011, theta), 0.1, quality, "dexnet_mm")


def test_a_flat_parts_grasps_across_its_narrow_side_near_the_middle_come_first():
    yaw = 0.4
    lengthwise = candidate(0.0, yaw + 0.1, yaw, 0.9)  # jaws along the long side
    across_end = candidate(0.035, yaw + np.pi / 2 + 0.2, yaw, 0.8)
    across_middle = candidate(-0.005, yaw - np.pi / 2 - 0.3, yaw, 0.7)  # theta wraps by pi
    corner = candidate(0.02, yaw + np.pi / 4 + 0.1, yaw, 0.85)  # 45 degrees off: not across
    ranked = low_part_order([lengthwise, across_end, corner, across_middle],
                            lying(0.08, 0.05, 0.012, yaw))
    assert ranked == [across_middle, across_end, lengthwise, corner]


def test_a_low_case_taken_from_the_floor_is_gripped_across_near_its_middle():
    # The drill-bit case (130 x 55 x 18 mm): Dex-Net MM's best grasps on it lay 20 degrees off
    # across and 3 cm from the middle, and fell on the way to the bin.
    yaw = -1.2
    off_middle = candidate(0.03, yaw + np.pi / 2 + 0.33, yaw, 0.98)
    middle = candidate(0.002, yaw + np.pi / 2 - 0.3, yaw, 0.9)
    ranked = low_part_order([off_middle, middle], lying(0.13, 0.055, 0.018, yaw))
    assert ranked == [middle, off_middle]


def test_tall_objects_keep_the_planners_order():
    yaw = 0.0
    grasps = [candidate(0.03, 0.0, yaw, 0.9), candidate(0.0, np.pi / 2, yaw, 0.8)]
    assert low_part_order(grasps, lying(0.08, 0.05, LOW_PART_M + 0.005, yaw)) == grasps


def test_a_round_low_part_is_gripped_through_its_middle_first():
    # The 54 mm spur gear: Dex-Net MM's grasps lay anywhere across it, and those whose jaw
    # line missed its middle by 2-3 cm closed on a chord of teeth and fell in transport.
    gear = lying(0.054, 0.054, 0.012, 0.0)
    chord = candidate(0.025, np.pi / 2, 0.0, 0.88)
    near = candidate(0.008, 0.3, 0.0, 0.8)
    middle = candidate(0.002, 1.1, 0.0, 0.76)
    off = candidate(0.015, 0.0, 0.0, 0.86)
    assert low_part_order([chord, near, off, middle], gear) == [near, middle, off, chord]


def test_the_pca_planners_best_grasp_stays_first_on_a_low_part():
    from executive.skills.grasping.pca import PcaPlanner

    for yaw in np.linspace(0.0, np.pi, 13):
        sheet = lying(0.08, 0.05, 0.012, yaw)
        ranked = PcaPlanner().plan(sheet, None)
        assert low_part_order(ranked, sheet) == ranked
        # On a compact plate its best grasp, through the centroid, stays first; its
        # lengthwise alternatives 12 mm and more off the middle go after its turned one.
        plate = lying(0.06, 0.055, 0.01, yaw)
        ranked = PcaPlanner().plan(plate, None)
        assert low_part_order(ranked, plate) == [ranked[0], ranked[-1], *ranked[1:-1]]


def test_no_grasp_leaves_the_palm_on_a_tall_objects_top():
    can = lying(0.06, 0.06, 0.177, 0.0)  # the lubricant can, upright
    low = candidate(0.0, 0.3, 0.0, 0.99)  # 11 mm up: the palm would be 96 mm up the can
    high = GraspCandidate(GraspPose(1.0, 0.0, 0.15, 0.3), 0.1, 0.9, "dexnet_mm")
    raised, kept = palm_clear([low, high], can)
    assert raised.pose.z + TCP_FROM_PALM_M == pytest.approx(0.177 + PALM_CLEARANCE_M)
    assert (raised.pose.x, raised.pose.theta, raised.quality) == (low.pose.x, 0.3, 0.99)
    assert kept == high
    assert palm_clear([low], lying(0.08, 0.05, 0.05, 0.0)) == [low]


def test_no_grasp_on_an_object_too_tall_for_a_floor_grasp_leaves_the_tips_near_the_floor():
    handle = lying(0.2, 0.032, 0.028, 0.0)  # a screwdriver's handle lying on a flat
    lowest = candidate(0.0, np.pi / 2, 0.0, 0.99)  # 11 mm: the tips 6 mm up
    raised, = tips_clear([lowest], handle)
    assert raised.pose.z == FLOOR_GRASP_TCP_M
    assert (raised.pose.x, raised.pose.theta, raised.quality) == (lowest.pose.x, np.pi / 2, 0.99)
    flat = lying(0.08, 0.05, 0.012, 0.0)  # taken from the floor: kept
    assert tips_clear([lowest], flat) == [lowest]
