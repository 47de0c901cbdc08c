"""World faults: each armed fault acts once, at its own hook point, when its condition holds."""

import numpy as np
import pytest

from executive.world.faults import BASE_ERROR_M, STALL_S, WorldFaults


def test_a_fault_acts_once_at_its_own_hook_point(world):
    world.faults.arm("depth_hole")
    world.faults.on_latency(world, 0.0)
    assert world.faults.armed == {"depth_hole"}
    holed = world.faults.on_depth(world, np.ones((4, 4)))
    assert holed[1:3, 1:3].sum() == 0.0 and holed.sum() == 12.0
    assert world.faults.on_depth(world, np.ones((4, 4))).sum() == 16.0
    assert world.faults.fired == ["depth_hole"]


def test_the_faults_at_one_point_act_in_a_fixed_order(world):
    world.faults.arm("base_error")
    world.faults.arm("stall")
    assert world.faults.on_latency(world, 0.5) == 0.5 + STALL_S
    executed = world.faults.on_base_motion(world, np.zeros(3))
    assert executed.tolist() == [0.0, BASE_ERROR_M, 0.0]
    assert world.faults.fired == ["stall", "base_error"]


def test_slip_waits_for_a_lift(world):
    world.faults.arm("slip")
    world.move_joints({"arm_flex": -0.3})
    assert world.faults.armed == {"slip"}
    world.move_joints({"arm_lift": 0.2})
    assert world.faults.armed == set() and world.faults.fired == ["slip"]


def test_a_cleared_fault_never_acts(world):
    world.faults.arm("empty_view")
    world.faults.clear()
    assert world.faults.on_capture(world, world.render_frame) == world.render_frame
    assert world.faults.fired == []


def test_an_unknown_fault_is_refused():
    with pytest.raises(ValueError, match="unknown world fault 'jam'"):
        WorldFaults().arm("jam")
