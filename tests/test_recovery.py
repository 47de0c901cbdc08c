"""The recovery state machine: ladders climbed per object, budgets, and its printout."""

from executive.recovery import DEFAULT_TABLE, RecoveryMachine, Rung


def test_a_failure_climbs_its_ladder_one_rung_at_a_time():
    machine = RecoveryMachine({"grasp.miss": (Rung("replan_excluding", 2),
                                              Rung("back_off_retry", 1), Rung("skip_object", 0))})
    actions = [machine.decide("grasp.miss", attempts=1).action for _ in range(3)]
    assert actions == ["replan_excluding", "replan_excluding", "back_off_retry"]
    assert machine.decide("grasp.miss", attempts=1).action == "skip_object"


def test_a_new_object_starts_at_the_bottom_of_the_ladder():
    machine = RecoveryMachine({"grasp.slip": (Rung("replan_excluding", 1), Rung("skip_object"))})
    machine.decide("grasp.slip", 1)
    machine.new_object()
    assert machine.decide("grasp.slip", 1).action == "replan_excluding"


def test_an_object_is_skipped_when_its_attempts_reach_the_budget():
    machine = RecoveryMachine(max_attempts_per_object=3)
    decision = machine.decide("grasp.miss", attempts=3)
    assert decision.action == "skip_object" and "budget of 3" in decision.reason


def test_the_mission_aborts_when_its_failures_reach_the_budget():
    machine = RecoveryMachine(max_failures=2)
    assert machine.decide("grasp.miss", 1).action != "abort"
    assert machine.decide("grasp.miss", 1).action == "abort"
    assert machine.state == "aborted"


def test_every_stage_timeout_uses_the_timeout_ladder():
    machine = RecoveryMachine()
    assert machine.decide("transport.timeout", 1).action == DEFAULT_TABLE["timeout"][0].action


def test_an_empty_workspace_finishes_after_one_more_look():
    machine = RecoveryMachine()
    assert machine.decide("perceive.empty", 1).action == "re_perceive"
    assert machine.decide("perceive.empty", 1).action == "finish"
    assert machine.state == "finished"


def test_a_planning_failure_looks_again_once_before_the_object_is_given_up():
    machine = RecoveryMachine()
    assert machine.decide("plan.no_grasp", 1).action == "re_perceive"
    assert machine.decide("plan.no_grasp", 2).action == "skip_object"


def test_transitions_are_counted_by_kind_and_action():
    machine = RecoveryMachine()
    machine.decide("grasp.miss", 1)
    machine.decide("grasp.miss", 1)
    assert machine.transitions == {"grasp.miss -> replan_excluding": 2}


def test_the_printout_names_every_state_kind_and_budget():
    text = RecoveryMachine().describe()
    for word in ("executing", "recovering", "finished", "aborted", "grasp.miss",
                 "transport.drop", "4 attempts per object"):
        assert word in text
