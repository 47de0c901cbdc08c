"""The grasp experiment's protocol on one object, for each policy."""

import pytest

from executive.experiments.grasp_bench import GraspTrial, run_trial, trial_seed
from executive.skills.grasping.policies import POLICIES


@pytest.mark.parametrize("policy", ["dexnet_mm", "pca"])
def test_one_grasp_trial_lifts_the_cube_and_times_the_plans(policy):
    outcome = run_trial(GraspTrial(POLICIES[policy], 0, 0, trial_seed(0, 0, 0), ("hsr",)))
    assert outcome["object"] == "l1_cube" and outcome["level"] == 1
    assert outcome["result"] == "success"
    # Two plans: from the first view, and again from close after the base move.
    assert len(outcome["plan_ms"]) == 2
    assert outcome["grasp"]["planner"] == policy


def test_trial_seed_is_shared_by_the_policies_and_distinct_per_attempt():
    seeds = {trial_seed(0, i, a) for i in range(25) for a in range(5)}
    assert len(seeds) == 125


def test_the_seeded_bench_lifts_both_objects_and_summarises_its_own_trials(capsys):
    import json

    import numpy as np

    from executive.cli import main

    assert main(["bench", "grasp", "--policies", "pca", "--attempts", "1", "--objects", "0,18",
                 "--workers", "1", "--json", "--trials"]) == 0
    result = json.loads(capsys.readouterr().out)
    row, trials = result["policies"]["pca"], result["trials"]
    # Seed 0 repeats bit for bit: PCA lifts the cube (gripped 25 mm below its 50 mm top) and
    # the 8 mm rod (from the floor, 3 mm above its top).
    assert [(t["object"], t["result"]) for t in trials] == [("l1_cube", "success"),
                                                            ("l3_thin_rod", "success")]
    below_top_mm = [-1e3 * t["grasp_above_top_m"] for t in trials]
    assert below_top_mm == pytest.approx([25.11, -3.00], abs=0.05)
    assert (row["L1"], row["L3"], row["overall"]) == (1.0, 1.0, 1.0)
    assert "L2" not in row  # no level-2 object was tried
    assert row["failures"] == {}
    assert row["successes_per_object"] == {"l1_cube": 1, "l3_thin_rod": 1}
    # The summary's figures are its trials': two plans a trial (first view, close view).
    times = [ms for t in trials for ms in t["plan_ms"]]
    assert len(times) == 4
    assert row["plan_ms_p50"] == pytest.approx(np.median(times))
    assert row["grasp_below_top_mm_p50"] == pytest.approx(np.median(below_top_mm))


def test_the_bench_table_puts_the_papers_figure_beside_each_rate(monkeypatch, capsys):
    # The trials are scripted (their running is pinned above); the summary and table are real.
    import executive.experiments.grasp_bench as bench
    from executive.cli import main

    script = {("l1_cube", 0): "success", ("l1_cube", 1): "grasp.miss",
              ("l3_thin_rod", 0): "success", ("l3_thin_rod", 1): "success"}

    def scripted(run, trials, workers, progress=None):
        outcomes = []
        for trial in trials:
            spec = bench.BENCHMARK[trial.object_index]
            result = script[(spec.id, trial.attempt)]
            outcomes.append({"policy": trial.policy.name, "object": spec.id, "level": spec.level,
                             "attempt": trial.attempt, "result": result, "plan_ms": [2.0, 4.0],
                             "grasp": {}, "grasp_above_top_m": -0.006})
        return outcomes

    monkeypatch.setattr(bench, "map_tasks", scripted)
    monkeypatch.setenv("COLUMNS", "200")
    assert main(["bench", "grasp", "--policies", "pca", "--attempts", "2", "--objects",
                 "0,18"]) == 0
    line = next(line for line in capsys.readouterr().out.splitlines() if "pca" in line)
    cells = [cell.strip() for cell in line.split("│")[1:-1]]
    # Ours, with Fig. 6's PCA figure for the level in brackets; no level-2 object, no figure.
    assert cells == ["pca", "50% (87.5)", "-", "100% (48.6)", "75%", "3", "4", "6",
                     "grasp.miss 1"]
