"""The grasp experiment's protocol on one object, for each policy."""

import pytest

from executive.experiments.grasp_bench import GraspTrial, run_trial, trial_seed


@pytest.mark.parametrize("policy", ["dexnet_mm", "pca"])
def test_one_grasp_trial_lifts_the_cube_and_times_the_plans(policy):
    outcome = run_trial(GraspTrial(policy, 0, 0, trial_seed(0, 0, 0), "hsr"))
    assert outcome["object"] == "l1_cube" and outcome["level"] == 1
    assert outcome["result"] == "success"
    # Two plans: from the first view, and again from close after the base move.
    assert len(outcome["plan_ms"]) == 2
    assert outcome["grasp"]["planner"] == policy


def test_trial_seed_is_shared_by_the_policies_and_distinct_per_attempt():
    seeds = {trial_seed(0, i, a) for i in range(25) for a in range(5)}
    assert len(seeds) == 125
