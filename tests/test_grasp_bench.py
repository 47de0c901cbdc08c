"""The grasp experiment's protocol on one object, for each policy."""

import numpy as np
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


def test_the_seeded_bench_lifts_the_cube_and_plans_nothing_on_the_ring(capsys):
    import json

    import numpy as np

    from executive.cli import main

    assert main(["bench", "grasp", "--policies", "pca", "--attempts", "1", "--objects", "0,14",
                 "--workers", "1", "--json", "--per-trial"]) == 0
    result = json.loads(capsys.readouterr().out)
    row, trials = result["policies"]["pca"], result["trials"]
    # Seed 0 repeats bit for bit: PCA lifts the cube (gripped 25 mm below its 50 mm top); the
    # 150 mm ring is wider than the jaws' throw every way, so a centroid grasp has no room.
    assert [(t["object"], t["result"]) for t in trials] == [("l1_cube", "success"),
                                                            ("l2_ring", "plan.no_grasp")]
    assert -1e3 * trials[0]["grasp_above_top_m"] == pytest.approx(25.11, abs=0.05)
    assert "grasp" not in trials[1]
    assert (row["L1"], row["L2"], row["overall"]) == (1.0, 0.0, 0.5)
    assert "L3" not in row  # no level-3 object was tried
    assert row["failures"] == {"plan.no_grasp": 1}
    assert row["successes_per_object"] == {"l1_cube": 1, "l2_ring": 0}
    assert row["failures_per_object"] == {"l2_ring": {"plan.no_grasp": 1}}
    # The summary's figures are its trials': the cube planned twice (first view, close view),
    # the ring once.
    times = [ms for t in trials for ms in t["plan_ms"]]
    assert [len(t["plan_ms"]) for t in trials] == [2, 1]
    assert row["plan_ms_p50"] == pytest.approx(np.median(times))
    assert row["grasp_below_top_mm_p50"] == pytest.approx(25.11, abs=0.05)


def test_the_bench_draws_each_object_with_the_grasps_chosen_first(tmp_path, capsys):
    import cv2

    from executive.cli import main
    from executive.experiments.grasp_picture import TILE

    out = tmp_path / "pictures" / "grasps.png"
    assert main(["bench", "grasp", "--policies", "pca,dexnet_mm", "--attempts", "1",
                 "--objects", "16", "--workers", "1", "--picture", str(out)]) == 0
    image = cv2.imread(str(out))
    # One banner for level 2, then one row: the mallet under each policy's first grasp.
    assert image.shape[1] == 2 * TILE.width
    tiles = image[-TILE.height:]
    floor = np.median(tiles.reshape(-1, 3), axis=0)
    red = (tiles[..., 2] > 150) & (tiles[..., 1] < 90) & (tiles[..., 0] < 90)
    assert red[:, :TILE.width].sum() > 500 and red[:, TILE.width:].sum() > 500  # the mallet
    green = (tiles[..., 1] > 150) & (tiles[..., 0] < 100) & (tiles[..., 2] < 100)
    assert green[:, TILE.width:].sum() > 50  # Dex-Net MM's grasp held: drawn green
    assert floor.tolist() != [255, 255, 255]


def test_the_bench_table_puts_the_papers_figure_beside_each_rate(monkeypatch, capsys):
    # The trials are scripted (their running is pinned above); the summary and table are real.
    import executive.experiments.grasp_bench as bench
    from executive.cli import main

    script = {("l1_cube", 0): "success", ("l1_cube", 1): "grasp.miss",
              ("l3_random_000", 0): "success", ("l3_random_000", 1): "success"}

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


def test_planning_is_timed_alone_on_the_close_up_frame_of_each_object(capsys):
    import json

    from executive.cli import main

    assert main(["bench", "plan", "--policies", "dexnet_mm", "--objects", "0", "--repeats",
                 "2", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["frames"] == 1 and result["skipped"] == []
    row = result["policies"]["dexnet_mm"]
    assert 0 < row["plan_ms_p50"] <= row["plan_ms_p95"] < 10_000


def test_bench_plan_names_every_bad_argument_at_once(capsys):
    from executive.cli import main

    assert main(["bench", "plan", "--policies", "nope", "--objects", "99"]) == 2
    err = capsys.readouterr().err
    assert "--policies: unknown nope" in err and "--objects: no benchmark object 99" in err
