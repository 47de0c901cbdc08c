"""Fault injection in the real simulator: each fault is detected as the right failure, the
recovery table's transition is taken, retries stop at their bound, and every object is
accounted for in the report."""

import textwrap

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


@pytest.mark.parametrize("fault, transition", [
    ("grasp.miss@1", "grasp.miss -> replan_excluding"),
    ("grasp.slip@1", "grasp.slip -> replan_excluding"),
    ("perceive.empty@1", "perceive.empty -> re_perceive"),
    ("camera.depth_hole@1", "camera.depth_hole -> re_perceive"),
    ("perceive.misclassify@1", "perceive.misclassify -> re_perceive"),
    ("control.ik_fail@1", "control.ik_fail -> realign_base"),
    ("control.base_error@1", "control.base_error -> realign_base"),
    ("grasp.timeout@1", "grasp.timeout -> back_off_retry"),
])
def test_a_fault_is_detected_recovered_and_the_object_still_placed(one_object, fault,
                                                                  transition):
    report = _run(one_object, fault)
    kind = transition.split(" ->")[0]
    assert report["failures_by_kind"].get(kind, 0) >= 1
    assert report["recoveries"].get(transition, 0) >= 1
    (obj,) = report["objects"]
    assert obj["fate"] == "placed" and obj["bin"] == "box"
    assert report["status"] == "success"


def test_a_drop_in_transport_is_detected_and_the_object_accounted_for(one_object):
    report = _run(one_object, "transport.drop@1")
    # The injected drop, and any real one from wherever the object fell, look again.
    assert report["recoveries"].get("transport.drop -> re_perceive", 0) >= 1
    assert report["failures_by_kind"]["transport.drop"] == report["recoveries"][
        "transport.drop -> re_perceive"]
    (obj,) = report["objects"]
    assert obj["fate"] in ("placed", "failed") and obj["attempts"] >= 1


def test_retries_stop_at_their_bound_and_the_object_is_given_up(one_object):
    report = _run(one_object, "grasp.miss:1.0")
    (obj,) = report["objects"]
    assert obj["fate"] == "failed"
    assert obj["attempts"] <= one_object.recovery.max_attempts_per_object
    assert report["recoveries"]["grasp.miss -> skip_object"] == 1
    assert report["status"] == "success"  # the mission goes on and finishes


def test_an_aborted_mission_still_accounts_for_every_object(tmp_path):
    path = tmp_path / "two.yaml"
    path.write_text("world: {ids: [battery_box_1, glue_tube_1], seed: 2}\n"
                    "recovery: {max_failures: 1}\n")
    report = _run(load_mission(path), "grasp.miss@1")
    assert report["status"] == "failure"
    assert {o["id"] for o in report["objects"]} == {"battery_box_1", "glue_tube_1"}
    assert sorted(o["fate"] for o in report["objects"]) == ["failed", "left"]
