"""The grasp experiment's protocol on one object, for each policy."""

import pytest

from executive.experiments.grasp_bench import GraspTrial, run_trial, trial_seed
from executive.skills.grasping.policies import POLICIES


@pytest.mark.parametrize("policy", ["dexnet_mm", "pca"])
def test_one_grasp_trial_lifts_the_cube_and_times_the_plans(policy):
    outcome = run_trial(GraspTrial(POLICIES[policy], 0, 0, trial_seed(0, 0, 0), "hsr"))
    assert outcome["object"] == "l1_cube" and outcome["level"] == 1
    assert outcome["result"] == "success"
    # Two plans: from the first view, and again from close after the base move.
    assert len(outcome["plan_ms"]) == 2
    assert outcome["grasp"]["planner"] == policy


def test_trial_seed_is_shared_by_the_policies_and_distinct_per_attempt():
    seeds = {trial_seed(0, i, a) for i in range(25) for a in range(5)}
    assert len(seeds) == 125


def test_bench_summary_gives_rates_by_level_timing_and_failures_beside_the_paper(capsys):
    import json

    from executive.cli import main

    assert main(["bench", "grasp", "--policies", "pca", "--attempts", "1", "--objects", "0,18",
                 "--workers", "1", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    row = result["policies"]["pca"]
    assert set(row) >= {"L1", "L3", "overall", "plan_ms_p50", "plan_ms_p95", "failures",
                        "grasp_below_top_mm_p50"}
    assert "L2" not in row  # no level-2 object was tried
    assert row["overall"] == (row["L1"] + row["L3"]) / 2
    assert sum(row["failures"].values()) == round(2 * (1 - row["overall"]))
    assert result["paper_fig6"]["dexnet_mm"] == {"L1": 1.0, "L2": 1.0, "L3": 0.857}
