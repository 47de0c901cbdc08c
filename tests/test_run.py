"""Running missions end to end in the simulator: determinism, records, the command line."""

import json
import textwrap

import pytest
from rerun.chunk import RrdReader

from executive.cli import main
from executive.mission import load_mission
from executive.record.trial_log import SCHEMA
from executive.runner import RunOptions, run_mission

TWO_OBJECTS = """
world: {ids: [glue_tube_1, connector_box_1], seed: 5}
"""
TIMING_KEYS = ("stage_times_s", "table_iii_s", "tick_overhead_ms", "ticks")


@pytest.fixture(scope="module")
def mission_path(tmp_path_factory):
    path = tmp_path_factory.mktemp("missions") / "two.yaml"
    path.write_text(textwrap.dedent(TWO_OBJECTS))
    return path


@pytest.fixture(scope="module")
def recorded(mission_path, tmp_path_factory):
    out = tmp_path_factory.mktemp("out")
    run = run_mission(load_mission(mission_path),
                      RunOptions(log_path=str(out / "log.jsonl"), rerun_path=str(out / "m.rrd")))
    return run, out


def _outcome(report):
    return {k: v for k, v in report.items() if k not in TIMING_KEYS}


def test_both_objects_go_to_the_bins_of_their_classes(recorded):
    report = recorded[0].report
    assert report["placed_correct"] == 2 and report["status"] == "success"
    assert {o["bin"] for o in report["objects"]} == {"tube", "box"}
    # Seed 5 repeats exactly: each at its first grasp, the class settled by the survey and
    # the close view; the empty floor ends the run.
    assert [o["attempts"] for o in report["objects"]] == [1, 1] and report["attempts"] == 2
    assert report["failures_by_kind"] == {"perceive.empty": 2}


def test_the_same_mission_and_seed_give_the_same_outcome(recorded, mission_path):
    again = run_mission(load_mission(mission_path)).report
    assert _outcome(again) == _outcome(recorded[0].report)


def test_the_tree_costs_under_a_millisecond_a_tick(recorded):
    assert recorded[0].report["tick_overhead_ms"] < 1.0


def test_the_trial_log_has_a_versioned_header_and_a_record_per_stage_attempt(recorded):
    lines = [json.loads(line) for line in (recorded[1] / "log.jsonl").read_text().splitlines()]
    assert lines[0]["schema"] == SCHEMA and lines[0]["type"] == "header"
    stages = [r for r in lines if r.get("type") == "stage"]
    assert {r["stage"] for r in stages} >= {"perceive", "choose", "plan", "align", "grasp",
                                            "verify", "transport", "drop", "return"}
    for record in stages:
        assert {"stage", "attempt", "outcome", "sim_s", "compute_ms", "truth"} <= set(record)
    grasp = next(r for r in stages if r["stage"] == "grasp")
    assert grasp["truth"]["object"] == "connector_box_1"  # seed 5 clears the box first
    assert "object" not in grasp.get("outputs", {})  # truth stays under 'truth'


def test_the_rerun_recording_holds_camera_grasps_world_and_tree(recorded):
    chunks = list(RrdReader(recorded[1] / "m.rrd").stream())
    entities = {str(c.entity_path) for c in chunks}
    for entity in ("/camera/rgb", "/camera/depth", "/camera/rgb/target",
                   "/camera/rgb/candidates", "/world/grasp", "/world/truth/objects",
                   "/world/estimate/base", "/tree/perceive", "/tree/recover", "/tree/text"):
        assert entity in entities, entity
    assert any("sim" in c.timeline_names for c in chunks)


def test_run_prints_a_summary_and_writes_the_report(mission_path, tmp_path, capsys):
    report_path = tmp_path / "report.json"
    assert main(["run", str(mission_path), "--report", str(report_path)]) == 0
    out = capsys.readouterr().out
    assert "2/2 in the right bin" in out
    report = json.loads(report_path.read_text())
    assert {o["id"] for o in report["objects"]} == {"glue_tube_1", "connector_box_1"}
    for key in ("placed_correct", "placed_wrong", "attempts", "failures_by_kind",
                "recoveries", "stage_times_s"):
        assert key in report


def test_show_tree_redraws_the_tree_with_statuses(mission_path, capsys):
    assert main(["run", str(mission_path), "--show-tree"]) == 0
    out = capsys.readouterr().out
    assert out.count("declutter") > 10 and "[✓]" in out


def test_the_tree_command_draws_text_and_dot(mission_path, capsys):
    assert main(["tree", str(mission_path)]) == 0
    assert "align graspable cylinder" in capsys.readouterr().out
    assert main(["tree", str(mission_path), "--format", "dot"]) == 0
    assert capsys.readouterr().out.startswith("digraph")


@pytest.mark.skipif(__import__("shutil").which("dot") is None,
                    reason="Graphviz's dot is not installed (.ci/run installs it)")
def test_the_tree_command_renders_svg_with_graphviz(mission_path, tmp_path, capsys):
    out = tmp_path / "tree.svg"
    assert main(["tree", str(mission_path), "--format", "svg", "--out", str(out)]) == 0
    assert out.read_text().lstrip().startswith("<?xml")


@pytest.mark.parametrize("controller", ["ik", "ik_tuned"])
def test_a_whole_body_controller_also_clears_the_workspace(controller, tmp_path):
    path = tmp_path / "wb.yaml"
    path.write_text("world: {ids: [battery_box_1], seed: 3}\n"
                    f"robot: {{controller: {controller}}}\n")
    report = run_mission(load_mission(path)).report
    (obj,) = report["objects"]
    assert obj["fate"] == "placed" and obj["bin"] == "box"


def _one_object_mission(tmp_path, policy):
    path = tmp_path / f"{policy}.yaml"
    path.write_text("world: {ids: [pvc_pipe_1], seed: 3}\n"
                    f"grasp: {{policy: {policy}}}\n")
    return run_mission(load_mission(path), RunOptions(log_path=str(tmp_path / "log.jsonl")))


def test_dex_net_mm_clears_the_workspace(tmp_path):
    (obj,) = _one_object_mission(tmp_path, "dexnet_mm").report["objects"]
    assert obj["fate"] == "placed" and obj["bin"] == "tube"


def test_the_dex_net_4_baseline_plans_the_mission_grasps(tmp_path):
    run = _one_object_mission(tmp_path, "dexnet4")
    # Seed 3: its first grasp carries the pipe home.
    assert run.report["status"] == "success" and run.report["attempts"] == 1
    assert run.report["failures_by_kind"] == {"perceive.empty": 2}
    (obj,) = run.report["objects"]
    assert (obj["fate"], obj["bin"]) == ("placed", "tube")
    log = (tmp_path / "log.jsonl").read_text()
    assert '"planner": "dexnet4"' in log and '"planner": "pca"' not in log
