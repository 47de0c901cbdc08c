"""Fault injection in the real simulator: each fault is detected as the right failure, the
recovery table's transition is taken, retries stop at their bound, and every object is
accounted for in the report."""

import textwrap
from collections import Counter

import pytest

from executive.faults import parse_fault
from executive.mission import load_mission
from executive.runner import RunOptions, run_mission

ONE_OBJECT = """
world: {ids: [battery_box_1], seed: 3}
"""


@pytest.fixture(scope="module")
def one_object(tmp_path_factory):
    path = tmp_path_factory.mktemp("missions") / "one.yaml"
    path.write_text(textwrap.dedent(ONE_OBJECT))
    return load_mission(path)


def _run(mission, *faults, **kw):
    return run_mission(mission, RunOptions(inject=tuple(parse_fault(f) for f in faults),
                                           **kw)).report


ENDING_FAILURES = Counter({"perceive.empty": 2})
ENDING_RECOVERIES = Counter({"perceive.empty -> re_perceive": 1, "perceive.empty -> finish": 1})
"""Every run ends so: the floor looks empty, the robot looks again, then finishes."""


CASES = [
    ("grasp.miss@1", {"grasp.miss": 1}, {"grasp.miss -> replan_excluding": 1}, 2),
    ("grasp.slip@1", {"grasp.slip": 1}, {"grasp.slip -> replan_excluding": 1}, 2),
    # The first survey shows a bare floor, and no track is live yet: the sweep from the
    # workspace's sides, before perceive gives up, finds the box.
    ("perceive.empty@1", {}, {}, 1),
    # @1 spoils the first look at every object: the final survey of the bare floor too.
    ("camera.depth_hole@1", {"camera.depth_hole": 2}, {"camera.depth_hole -> re_perceive": 2},
     1),
    # The survey is made as sure of the wrong class as the classifier was of the right one;
    # the close view disagrees, the pooled class still favours the box (0.69 against 0.31, no
    # tie), and the box goes to its own bin without another look.
    ("perceive.misclassify@1", {}, {}, 1),
    ("control.ik_fail@1", {"control.ik_fail": 1}, {"control.ik_fail -> realign_base": 1}, 1),
    ("control.base_error@1", {"control.base_error": 1},
     {"control.base_error -> realign_base": 1}, 1),
    ("grasp.timeout@1", {"grasp.timeout": 1}, {"grasp.timeout -> back_off_retry": 1}, 2),
    # A view with no grasp on the box is not the box's last: the robot looks again.
    ("plan.no_grasp@1", {"plan.no_grasp": 1}, {"plan.no_grasp -> re_perceive": 1}, 1),
]
"""Fault, the failures and recoveries it adds to the ending, the grasps the box takes."""


@pytest.mark.parametrize("fault, failures, recoveries, attempts", CASES,
                         ids=[case[0] for case in CASES])
def test_a_fault_is_detected_recovered_and_the_object_still_placed(one_object, fault, failures,
                                                                  recoveries, attempts):
    report = _run(one_object, fault)
    # The seeded run repeats exactly: the injected failure and its recovery, nothing else.
    assert report["failures_by_kind"] == ENDING_FAILURES + Counter(failures)
    assert report["recoveries"] == ENDING_RECOVERIES + Counter(recoveries)
    (obj,) = report["objects"]
    assert (obj["fate"], obj["bin"], obj["attempts"]) == ("placed", "box", attempts)
    assert report["status"] == "success"


def test_a_drop_in_transport_is_detected_and_the_object_picked_up_again_until_placed(
        one_object):
    report = _run(one_object, "transport.drop@1")
    # The drop is detected and the robot looks again. The box fell away from where it was
    # seen, but its track follows it: it is the same object at attempt 2, so the fault armed
    # for attempt 1 does not fire again, and the second carry gets it to its bin.
    assert report["failures_by_kind"] == ENDING_FAILURES + Counter({"transport.drop": 1})
    assert report["recoveries"] == ENDING_RECOVERIES + Counter(
        {"transport.drop -> re_perceive": 1})
    (obj,) = report["objects"]
    assert (obj["fate"], obj["bin"], obj["attempts"]) == ("placed", "box", 2)
    assert report["status"] == "success"


def test_retries_stop_at_their_bound_and_the_object_is_given_up(one_object):
    report = _run(one_object, "grasp.miss:1.0")
    (obj,) = report["objects"]
    assert obj["fate"] == "failed" and obj["bin"] is None
    assert obj["attempts"] == one_object.recovery.max_attempts_per_object == 4
    # Up the grasp.miss ladder: replan twice, back off once, then skip.
    assert report["recoveries"] == ENDING_RECOVERIES + Counter({
        "grasp.miss -> replan_excluding": 2, "grasp.miss -> back_off_retry": 1,
        "grasp.miss -> skip_object": 1})
    assert report["failures_by_kind"] == ENDING_FAILURES + Counter({"grasp.miss": 4})
    assert report["status"] == "success"  # the mission goes on and finishes


def test_an_aborted_mission_still_accounts_for_every_object(tmp_path):
    path = tmp_path / "two.yaml"
    path.write_text("world: {ids: [battery_box_1, glue_tube_1], seed: 2}\n"
                    "recovery: {max_failures: 1}\n")
    report = _run(load_mission(path), "grasp.miss@1")
    assert report["status"] == "failure"
    assert {o["id"] for o in report["objects"]} == {"battery_box_1", "glue_tube_1"}
    # The nearer glue tube is tried first; its injected miss is the one failure allowed.
    fates = {o["id"]: (o["fate"], o["attempts"]) for o in report["objects"]}
    assert fates == {"glue_tube_1": ("failed", 1), "battery_box_1": ("left", 0)}
    assert report["recoveries"] == {"grasp.miss -> abort": 1}
