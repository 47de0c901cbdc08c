"""Light parts stay in the jaws: the coupled fingers, the 20 N grip and the solver's grip
iterations, pinned on whole single-part missions (the world's real physics)."""

from executive.experiments.held_parts import DEFAULT_MISSION, HeldPartRun, run_part


def test_a_three_gram_clip_is_not_squeezed_out_of_the_closing_jaws():
    # At a 30 N squeeze the clip was pressed out of the jaws on all four attempts (grasp.miss).
    run = run_part(HeldPartRun(DEFAULT_MISSION, "clip_1", 1))
    assert run["other_failures"] == []


def test_a_printed_hinge_does_not_pivot_out_of_the_jaws_while_the_base_turns():
    # With independent fingers it turned 1.5 rad between the pads and fell on the way.
    run = run_part(HeldPartRun(DEFAULT_MISSION, "hinge_1", 1))
    assert run["transport_drops"] == 0
    assert run["max_carried_turn_rad"] < 0.3
