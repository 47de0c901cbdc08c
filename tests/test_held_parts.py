"""Light parts stay in the jaws: the coupled fingers, the grip force chosen by the part's size
and the solver's grip iterations, pinned on whole single-part missions (the world's real
physics)."""

from executive.experiments.held_parts import DEFAULT_MISSION, HeldPartRun, run_part
from executive.robot.hsr import GRIP_FORCE_N
from executive.skills.stages.grasp import LIGHT_GRIP_FORCE_N


def test_a_three_gram_clip_is_gripped_gently_and_neither_squeezed_out_nor_dropped():
    # At a 30 N squeeze the clip was pressed out of the jaws on all four attempts (grasp.miss);
    # at 20 N it spun between the pads and fell on the way on 7 of 8 carries.
    run = run_part(HeldPartRun(DEFAULT_MISSION, "clip_1", 1))
    assert run["grip_forces_n"] == [LIGHT_GRIP_FORCE_N]
    assert run["other_failures"] == []
    assert run["transport_drops"] == 0
    assert run["max_carried_turn_rad"] < 0.6


def test_a_printed_hinge_does_not_pivot_out_of_the_jaws_while_the_base_turns():
    # With independent fingers it turned 1.5 rad between the pads and fell on the way.
    run = run_part(HeldPartRun(DEFAULT_MISSION, "hinge_1", 1))
    assert run["grip_forces_n"] == [GRIP_FORCE_N]  # 65 mm long: the full grip
    assert run["transport_drops"] == 0
    assert run["max_carried_turn_rad"] < 0.3
