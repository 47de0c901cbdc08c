"""`executive bench declutter`: Dex-Net MM's declutter protocol (Sect. V-B) and its figures.

Everything but the last test works on hand-made trial records and reports: the failure rules,
the aggregation into Tables II and III, the seed selection, the JSON keys and the plot. The last
runs one short real mission."""

import json
import math

import pytest

from executive.cli import main
from executive.experiments import declutter
from executive.experiments.declutter import (
    PAPER,
    PAPER_ATTEMPTS_PER_CLASS,
    PAPER_TABLE_II,
    DeclutterTask,
    aggregate,
    run_one,
    summarise_trial,
    trial_seeds,
)
from executive.experiments.declutter_failures import (
    HEIGHT_MARGIN_M,
    LATERAL_MARGIN_M,
    MODES,
    attempt_mode,
    classify_trial,
    outside_footprint,
)
from executive.experiments.declutter_plot import declutter_plot
from executive.faults import parse_fault
from executive.skills.stages.grasp import TIPS_BELOW_TCP_M

MISSION = "missions/machine_shop.yaml"


# -- hand-made trials -------------------------------------------------------------------------

def _rec(stage, index, attempt, obj, cls, kind=None, z=None, object_z=None, floor=False,
         bin_=None, faults=()):
    """One stage record as the runner logs it, with the benchmark's truth notes."""
    truth = {"object": obj, "class": cls} if obj else {}
    if object_z is not None:
        truth["object_z_m"] = list(object_z)
    record = {"type": "stage", "stage": stage, "object": index, "attempt": attempt,
              "faults": list(faults), "outcome": "failure" if kind else "success",
              "signals": {"floor_grasp": floor} if stage == "grasp" else {},
              "sim_s": 2.0, "compute_ms": 500.0, "t_s": 0.0, "truth": truth}
    if kind:
        record["failure"] = {"kind": kind, "message": "..."}
    else:
        record["outputs"] = {"z": z} if z is not None else ({"bin": bin_} if bin_ else {})
    return record


def _pick(index, attempt, obj, cls, z=0.02, object_z=(0.0, 0.04), grasp=None, verify=None,
          transport=None, bin_=None, drop=True):
    """The records of one pick-and-place attempt, up to the first failure."""
    records = [_rec("perceive", index, attempt, None, None),
               _rec("choose", index, attempt, obj, cls),
               _rec("plan", index, attempt, obj, cls, z=z, object_z=object_z),
               _rec("align", index, attempt, obj, cls, z=z, object_z=object_z),
               _rec("grasp", index, attempt, obj, cls, kind=grasp)]
    if grasp:
        return records
    records.append(_rec("verify", index, attempt, obj, cls, kind=verify))
    if verify:
        return records
    records.append(_rec("transport", index, attempt, obj, cls, kind=transport,
                        bin_=bin_ or cls))
    if transport or not drop:
        return records
    return records + [_rec("drop", index, attempt, obj, cls), _rec("return", index, attempt,
                                                                    None, None)]


def _obj(id_, cls, fate, bin_=None, attempts=1):
    return {"id": id_, "class": cls, "level": None, "fate": fate, "bin": bin_,
            "attempts": attempts}


def _report(seed, objects, attempts, failures_by_kind):
    placed = [o for o in objects if o["fate"] == "placed"]
    correct = [o for o in placed if o["bin"] == o["class"]]
    return {"mission": "m", "seed": seed, "status": "success", "objects": objects,
            "placed_correct": len(correct), "placed_wrong": len(placed) - len(correct),
            "attempts": attempts, "failures_by_kind": failures_by_kind, "sim_time_s": 600.0,
            "tick_overhead_ms": 0.1}


HIGH = 0.023 + TIPS_BELOW_TCP_M  # tips at 23 mm: 2 mm under a 25 mm top, inside the margin


def trial_a():
    """Seed 1: a height error then a placed tool; a slip then a placed tube; a box with no grasp;
    a scrap in the tube bin; a 3D print never chosen."""
    records = (_pick(1, 1, "wrench_1", "tool", z=HIGH, object_z=(0.0, 0.025),
                     grasp="grasp.miss")
               + _pick(1, 2, "wrench_1", "tool", z=0.015, object_z=(0.0, 0.025))
               + _pick(2, 1, "grease_tube_1", "tube", verify="grasp.slip")
               + _pick(2, 2, "grease_tube_1", "tube")
               + [_rec("perceive", 3, 1, None, None), _rec("choose", 3, 1, "fuse_box_1", "box"),
                  _rec("plan", 3, 1, "fuse_box_1", "box", kind="plan.no_grasp")]
               + _pick(4, 1, "sponge_1", "scrap", bin_="tube")
               + [_rec("perceive", 5, 1, None, None, kind="perceive.empty")])
    objects = [_obj("wrench_1", "tool", "placed", "tool", 2),
               _obj("grease_tube_1", "tube", "placed", "tube", 2),
               _obj("fuse_box_1", "box", "left", None, 0),
               _obj("sponge_1", "scrap", "placed", "tube", 1),
               _obj("gear_1", "3d_print", "left", None, 0)]
    report = _report(1, objects, 5, {"grasp.miss": 1, "grasp.slip": 1, "plan.no_grasp": 1,
                                     "perceive.empty": 1})
    return report, records


def trial_b():
    """Seed 2: a tool dropped on the way; a tube missed beside it then hitting it; a box
    released beside its bin; a misclassified scrap given up; a placed 3D print."""
    records = (_pick(1, 1, "hammer_1", "tool", transport="transport.drop")
               + _pick(2, 1, "glue_tube_1", "tube", z=0.02, object_z=(0.0, 0.05),
                       grasp="grasp.miss")
               + _pick(2, 2, "glue_tube_1", "tube", grasp="grasp.collision")
               + _pick(3, 1, "cardboard_box_1", "box")
               + [_rec("align", 4, a, "bolt_bin_1", "scrap", kind="perceive.misclassify")
                  for a in (1, 2, 3)]
               + _pick(5, 1, "gear_1", "3d_print"))
    objects = [_obj("hammer_1", "tool", "failed", None, 1),
               _obj("glue_tube_1", "tube", "failed", None, 2),
               _obj("cardboard_box_1", "box", "failed", None, 1),
               _obj("bolt_bin_1", "scrap", "left", None, 0),
               _obj("gear_1", "3d_print", "placed", "3d_print", 1)]
    report = _report(2, objects, 5, {"transport.drop": 1, "grasp.miss": 1,
                                     "grasp.collision": 1, "perceive.misclassify": 3})
    return report, records


def _classify(trial):
    report, records = trial
    return classify_trial(report["objects"], records)


@pytest.fixture(scope="module")
def result():
    runs = [summarise_trial(*trial_a(), trial=1, wall_s=10.0),
            summarise_trial(*trial_b(), trial=2, wall_s=30.0)]
    return aggregate(runs, "m")


# -- failure rules ----------------------------------------------------------------------------

def test_a_miss_with_the_planned_tips_within_the_margin_of_the_top_is_a_height_error():
    top = 0.025
    inside = top - HEIGHT_MARGIN_M - 0.002 + TIPS_BELOW_TCP_M
    near = top - HEIGHT_MARGIN_M + 0.002 + TIPS_BELOW_TCP_M
    assert attempt_mode("grasp.miss", near, (0.0, top))[0] == "height_error"
    assert attempt_mode("grasp.slip", near, (0.0, top))[0] == "height_error"
    assert attempt_mode("grasp.miss", inside, (0.0, top))[0] == "motion"
    assert attempt_mode("grasp.slip", inside, (0.0, top))[0] == "ungraspable"
    # A floor grasp's tips go down to the floor whatever was planned.
    assert attempt_mode("grasp.miss", near, (0.0, top), floor_grasp=True)[0] == "motion"
    # Tips planned well below the object's bottom (it rests on something) hit the floor first.
    assert attempt_mode("grasp.collision", 0.015, (0.03, 0.06))[0] == "height_error"
    assert attempt_mode("grasp.collision", 0.015, (0.0, 0.06))[0] == "ungraspable"


def test_a_miss_beside_the_object_is_motion_and_one_over_it_is_ungraspable():
    footprint = (1.0, 0.0, 1.04, 0.02)
    beside = outside_footprint((1.05, 0.01), footprint)
    assert beside == pytest.approx(0.01)
    assert outside_footprint((1.02, 0.01), footprint) == 0.0
    assert attempt_mode("grasp.miss", outside_m=beside)[0] == "motion"
    assert attempt_mode("grasp.miss", outside_m=LATERAL_MARGIN_M / 2)[0] == "ungraspable"
    assert attempt_mode("grasp.miss")[0] == "motion"  # without the truth of positions
    records = _pick(1, 1, "spacer_1", "3d_print", z=0.011, object_z=(0.0, 0.01),
                    grasp="grasp.miss")
    records[2]["truth"]["object_xy_m"] = records[3]["truth"]["object_xy_m"] = list(footprint)
    records[4]["truth"]["tcp_xy_m"] = [1.021, 0.009]
    records[4]["signals"]["floor_grasp"] = True
    grasp = classify_trial([_obj("spacer_1", "3d_print", "failed")], records)["grasps"][0]
    assert (grasp["mode"], grasp["outside_footprint_mm"]) == ("ungraspable", 0.0)


def test_failure_kinds_map_to_their_modes():
    assert attempt_mode("plan.no_grasp") == ("planning", "plan.no_grasp")
    assert attempt_mode("control.ik_fail")[0] == "motion"
    assert attempt_mode("transport.timeout")[0] == "motion"
    assert attempt_mode("transport.drop")[0] == "dropped_in_transport"
    assert attempt_mode("perceive.misclassify")[0] == "misclassified"
    assert attempt_mode("perceive.empty")[0] is None


def test_every_object_not_in_its_bin_gets_exactly_one_documented_mode():
    for report, records in (trial_a(), trial_b()):
        fates = classify_trial(report["objects"], records)["objects"]
        wrong = [o for o in fates if o["mode"] is not None]
        assert len(wrong) == len(report["objects"]) - report["placed_correct"]
        assert all(o["mode"] in MODES for o in wrong)
    a = {o["id"]: o["mode"] for o in _classify(trial_a())["objects"]}
    assert a == {"wrench_1": None, "grease_tube_1": None, "fuse_box_1": "planning",
                 "sponge_1": "misclassified", "gear_1": "left_unseen"}
    b = {o["id"]: o["mode"] for o in _classify(trial_b())["objects"]}
    assert b == {"hammer_1": "dropped_in_transport", "glue_tube_1": "skipped",
                 "cardboard_box_1": "released_outside_bin", "bolt_bin_1": "misclassified",
                 "gear_1": None}


def test_a_grasp_counts_as_successful_only_once_held_through_the_lift_check():
    grasps = _classify(trial_a())["grasps"]
    assert [(g["object"], g["success"], g["kind"], g["mode"]) for g in grasps] == [
        ("wrench_1", False, "grasp.miss", "height_error"), ("wrench_1", True, None, None),
        ("grease_tube_1", False, "grasp.slip", "ungraspable"),
        ("grease_tube_1", True, None, None), ("sponge_1", True, None, None)]
    assert grasps[0]["planned_tips_minus_top_mm"] == pytest.approx(-2.0)


def test_an_injected_failure_is_named_so():
    records = _pick(1, 1, "wrench_1", "tool", grasp="grasp.miss")
    records[4]["faults"] = ["grasp.miss"]
    assert classify_trial([_obj("wrench_1", "tool", "failed")], records)[
        "grasps"][0]["why"].endswith("(injected)")


# -- aggregation ------------------------------------------------------------------------------

def test_the_counts_sum_over_trials(result):
    assert (result["placed_correct"], result["objects"], result["attempts"]) == (3, 10, 10)
    assert result["placed_wrong"] == 1
    assert result["trials"] == 2 and result["seeds"] == [1, 2]
    assert result["mean_placed_correct"] == 1.5 and result["min_placed_correct"] == 1
    assert result["median_wall_s"] == 20.0


def test_grasp_success_per_class_is_successes_over_attempts_with_its_standard_error(result):
    tool, tube = result["per_class"]["tool"], result["per_class"]["tube"]
    assert (tool["attempts"], tool["successful_grasps"]) == (3, 2)
    assert tool["success_rate"] == pytest.approx(2 / 3)
    assert tool["se"] == pytest.approx(math.sqrt(2 / 3 * 1 / 3 / 3))
    assert tool["ci95"] == pytest.approx(1.96 * tool["se"])
    assert (tube["attempts"], tube["successful_grasps"]) == (4, 1)
    assert tube["se"] == pytest.approx(math.sqrt(0.25 * 0.75 / 4))
    assert result["per_class"]["box"]["success_rate"] == 1.0
    assert result["per_class"]["box"]["se"] == 0.0
    assert result["grasp_success"]["attempts"] == 10
    assert result["grasp_success"]["successful_grasps"] == 6


def test_bins_count_true_and_false_positives_summed_over_trials(result):
    assert result["bins"]["tube"] == {"tp": 1, "fp": 1}
    assert result["bins"]["tool"] == {"tp": 1, "fp": 0}
    assert result["bins"]["3d_print"] == {"tp": 1, "fp": 0}
    assert result["bins"]["scrap"] == {"tp": 0, "fp": 0}
    assert sum(b["tp"] for b in result["bins"].values()) == result["placed_correct"]


def test_table_iii_is_robot_seconds_per_placed_object_over_all_trials(result):
    # 2.5 s a record; 4 objects in a bin (one of them the wrong one) and 5 returns home.
    assert result["table_iii_s"]["ours_per_placed_object"]["return"] == pytest.approx(
        5 * 2.5 / 4)
    assert result["table_iii_s"]["paper"]["execution"] == 19.7
    assert result["stage_times_s"]["grasp"] == pytest.approx(2.5)


def test_failures_are_counted_per_mode_and_listed_per_trial_and_object(result):
    f = result["failures"]
    assert f["grasp_attempts"] == {"height_error": 1, "motion": 1, "ungraspable": 2}
    assert f["objects"] == {"planning": 1, "misclassified": 2, "left_unseen": 1,
                            "dropped_in_transport": 1, "released_outside_bin": 1,
                            "skipped": 1}
    assert sum(f["objects"].values()) == result["objects"] - result["placed_correct"]
    assert {(o["trial"], o["seed"], o["id"]) for o in f["not_placed_right"]} >= {
        (1, 1, "gear_1"), (2, 2, "glue_tube_1")}
    assert f["by_kind"]["perceive.misclassify"] == 3
    assert f["events"]["misclassified"] == 3


def test_the_paper_figures_reproduce_its_table_ii():
    for cls, row in PAPER_TABLE_II.items():
        n = PAPER_ATTEMPTS_PER_CLASS[cls]
        p = 24 / n
        assert round(p, 3) == row["success_rate"]
        # The printed +- is a 95 % half-width: 1.96 standard errors.
        assert round(1.96 * math.sqrt(p * (1 - p) / n), 3) == pytest.approx(row["plus_minus"])
    assert (PAPER["placed_correct"], PAPER["objects"], PAPER["attempts"]) == (117, 120, 135)
    assert sum(b["tp"] for b in PAPER["bins"].values()) == 117


# -- the command ------------------------------------------------------------------------------

@pytest.fixture
def fake_trials(monkeypatch):
    """Replace the simulation: every trial is trial_a or trial_b by parity of its seed."""
    seen = []

    def fake(task):
        seen.append(task.seed)
        report, records = trial_a() if task.seed % 2 else trial_b()
        return summarise_trial({**report, "seed": task.seed}, records, task.trial, 1.0)

    monkeypatch.setattr(declutter, "run_one", fake)
    return seen


def test_trials_and_a_first_seed_choose_consecutive_seeds(fake_trials, capsys):
    assert main(["bench", "declutter", MISSION, "--trials", "3", "--seed", "5",
                 "--workers", "1", "--json"]) == 0
    assert fake_trials == [5, 6, 7]
    assert [r["trial"] for r in json.loads(capsys.readouterr().out)["runs"]] == [1, 2, 3]


def test_the_default_is_the_papers_twelve_trials_from_seed_one(fake_trials, capsys):
    assert main(["bench", "declutter", MISSION, "--workers", "1", "--json"]) == 0
    assert fake_trials == list(range(1, 13))
    assert trial_seeds(2, 101) == [101, 102]


def test_explicit_seeds_still_work(fake_trials, capsys):
    assert main(["bench", "declutter", MISSION, "--seeds", "1,3,7", "--workers", "1",
                 "--json"]) == 0
    assert fake_trials == [1, 3, 7]


@pytest.mark.parametrize("flags", [["--seeds", "1-3", "--trials", "3"],
                                   ["--trials", "3", "--seeds", "1-3"],
                                   ["--seed", "4", "--seeds", "1"]])
def test_seeds_and_trials_exclude_each_other(flags, fake_trials, capsys):
    assert main(["bench", "declutter", MISSION, *flags]) == 2
    err = capsys.readouterr().err
    assert "not allowed with argument" in err and "Traceback" not in err
    assert fake_trials == []


def test_trials_past_the_last_seed_are_refused(fake_trials, capsys):
    assert main(["bench", "declutter", MISSION, "--trials", "3", "--seed", "4294967295"]) == 2
    assert "--trials" in capsys.readouterr().err and fake_trials == []


def test_the_json_has_the_papers_figures_beside_ours(fake_trials, capsys):
    assert main(["bench", "declutter", MISSION, "--trials", "2", "--workers", "1",
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("placed_correct", "objects", "attempts", "per_class", "bins", "table_iii_s",
                "stage_times_s", "failures", "runs", "paper", "mean_placed_correct",
                "min_placed_correct", "median_wall_s", "median_tick_overhead_ms"):
        assert key in out, key
    assert set(out["per_class"]["tool"]) >= {"attempts", "successful_grasps", "success_rate",
                                            "se"}
    assert set(out["table_iii_s"]["ours_per_placed_object"]) == set(PAPER["table_iii_s"])
    assert out["paper"]["per_class"]["3d_print"]["success_rate"] == 0.774


def test_the_terminal_shows_tables_ii_and_iii_and_the_failure_modes(fake_trials, capsys):
    assert main(["bench", "declutter", MISSION, "--trials", "2", "--workers", "1"]) == 0
    out = capsys.readouterr().out
    assert "Table II" in out and "Table III" in out and "left_unseen" in out
    assert "96.0 % ± 3.9" in out  # the paper's tool row, as a standard error


def test_the_plot_is_written(fake_trials, tmp_path, capsys):
    out = tmp_path / "decl.png"
    assert main(["bench", "declutter", MISSION, "--trials", "2", "--workers", "1", "--json",
                 "--plot", str(out)]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    result = aggregate([summarise_trial(*trial_a())], "m")
    assert declutter_plot(result, tmp_path / "one.png").stat().st_size > 1000


def test_a_bad_plot_path_is_refused_before_any_trial(fake_trials, tmp_path, capsys):
    assert main(["bench", "declutter", MISSION, "--plot", str(tmp_path / "no" / "x.png")]) == 2
    assert main(["bench", "declutter", MISSION, "--plot", str(tmp_path / "x.unknown")]) == 2
    assert capsys.readouterr().err.count("--plot") == 2 and fake_trials == []


# -- one real trial ---------------------------------------------------------------------------

def test_a_real_trial_records_the_true_heights_and_scores_a_failed_grasp(tmp_path):
    mission = tmp_path / "one.yaml"
    mission.write_text("world: {ids: [glue_tube_1], seed: 5}\n")
    run = run_one(DeclutterTask(str(mission), 5, (parse_fault("grasp.miss@1"),)))
    first, second = run["grasps"]
    assert (first["success"], first["kind"], second["success"]) == (False, "grasp.miss", True)
    assert first["why"].endswith("(injected)") and first["mode"] in MODES
    # The truth of heights and positions was noted.
    assert first["planned_tips_minus_top_mm"] is not None
    assert second["outside_footprint_mm"] == 0.0  # a held grasp closes over the object
    assert run["object_fates"][0]["mode"] is None and run["placed_correct"] == 1
    assert aggregate([run])["failures"]["grasp_attempts"] == {first["mode"]: 1}
