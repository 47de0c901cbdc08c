"""Where: a planted stage gap is found at its stage, a planted signal shift at its stage, and
sim against sim stays quiet; trials, not records, are what the tests permute."""

from pathlib import Path

import numpy as np
import pytest

from executive.diagnosis.where import calibration, compare, holm, newcombe_interval
from executive.record.log_reader import TrialRecord

STAGES = ["perceive", "grasp", "verify"]


def synthetic_trials(n, seed, grasp_rate=0.85, tilt_shift=0.0, trial_spread=0.05):
    """Trials of a three-stage mission: each has a per-trial tilt offset (records of one trial
    are correlated, as a calibration error makes them), several attempts, and grasp success
    drawn at ``grasp_rate``."""
    rng = np.random.default_rng(seed)
    trials = []
    for t in range(n):
        offset = trial_spread * rng.standard_normal()
        records = []
        for _ in range(int(rng.integers(6, 10))):
            records.append({"stage": "perceive", "outcome": "success", "sim_s": 2.0,
                            "signals": {"floor_tilt_deg": 0.1 + tilt_shift + offset
                                        + 0.02 * rng.standard_normal(),
                                        "floor_rgb_mean": [180 + rng.normal(), 180.0, 170.0]}})
            held = rng.random() < grasp_rate
            records.append({"stage": "grasp", "outcome": "success" if held else "failure",
                            "failure": None if held else {"kind": "grasp.miss"}, "sim_s": 9.0,
                            "signals": {"close_width_mm": 20 + 3 * rng.standard_normal()
                                        if held else 0.5}})
            if held:
                records.append({"stage": "verify", "outcome": "success", "sim_s": 8.0,
                                "signals": {"hold_width_mm": 20 + 3 * rng.standard_normal()}})
        trials.append(TrialRecord(Path(f"t{t}.jsonl"), {}, STAGES, records))
    return trials


def test_a_planted_drop_in_grasp_success_is_found_at_the_grasp_stage():
    real = synthetic_trials(12, 1, grasp_rate=0.5)
    sim = synthetic_trials(12, 2)
    result = compare(real, sim, STAGES, permutations=199)
    assert result["gap_stages"][0] == "grasp"
    grasp = result["stages"]["grasp"]
    assert grasp["real_rate"] < grasp["sim_rate"]
    lo, hi = grasp["ci"]
    assert lo < grasp["real_rate"] - grasp["sim_rate"] < hi < 0


def test_a_planted_signal_shift_is_found_at_its_stage():
    real = synthetic_trials(12, 3, tilt_shift=0.3)
    sim = synthetic_trials(12, 4)
    result = compare(real, sim, STAGES, permutations=199)
    assert result["gap_stages"][0] == "perceive"
    tilt = result["stages"]["perceive"]["signals"]["floor_tilt_deg"]
    assert tilt["p_adjusted"] < 0.05


def test_sim_against_sim_names_no_gap():
    result = compare(synthetic_trials(12, 5), synthetic_trials(12, 6), STAGES, permutations=199)
    assert result["gap_stages"] == []


def test_false_alarms_on_sim_against_sim_stay_at_the_level():
    assert calibration(synthetic_trials(24, 7), STAGES, splits=20, permutations=99) <= 0.1


def test_holm_adjusts_step_down_and_keeps_order():
    assert holm([0.01, 0.04, 0.03]) == pytest.approx([0.03, 0.06, 0.06])


def test_newcombe_interval_holds_the_difference_and_narrows_with_data():
    small = newcombe_interval(5, 10, 8, 10)
    large = newcombe_interval(50, 100, 80, 100)
    assert small[0] < -0.3 < small[1]
    assert large[1] - large[0] < small[1] - small[0]


def write_logs(folder, trials, mission="synthetic"):
    """Write ``trials`` as schema-2 logs into ``folder``; return it."""
    import json

    from executive.record.trial_log import SCHEMA
    folder.mkdir(parents=True, exist_ok=True)
    for i, trial in enumerate(trials, start=1):
        header = {"schema": SCHEMA, "type": "header", "mission": mission, "stages": STAGES}
        lines = [header] + [{"type": "stage", **r} for r in trial.records]
        (folder / f"trial_{i:04d}.jsonl").write_text(
            "\n".join(json.dumps(line) for line in lines) + "\n")
    return folder


def test_diagnose_names_the_gap_stage_and_writes_the_report(tmp_path, capsys):
    import json

    from executive.cli import main
    real = write_logs(tmp_path / "real", synthetic_trials(12, 11, grasp_rate=0.5))
    sim = write_logs(tmp_path / "sim", synthetic_trials(12, 12))
    assert main(["diagnose", "--real", str(real), "--sim", str(sim), "--out",
                 str(tmp_path / "report"), "--json"]) == 0
    report = json.loads((tmp_path / "report" / "report.json").read_text())
    assert report["gap_stages"][0] == "grasp"
    assert json.loads(capsys.readouterr().out)["gap_stages"] == report["gap_stages"]


def test_diagnose_ignores_a_truth_folder_beside_the_logs(tmp_path):
    from executive.cli import main
    real = write_logs(tmp_path / "real", synthetic_trials(8, 13, grasp_rate=0.5))
    sim = write_logs(tmp_path / "sim", synthetic_trials(8, 14))
    args = ["diagnose", "--real", str(real), "--sim", str(sim), "--json", "--out"]
    assert main([*args, str(tmp_path / "a")]) == 0
    (real / "truth").mkdir()
    (real / "truth" / "trial_0001.json").write_text('{"seed": 3}')
    assert main([*args, str(tmp_path / "b")]) == 0
    assert ((tmp_path / "a" / "report.json").read_bytes()
            == (tmp_path / "b" / "report.json").read_bytes())


def test_diagnose_exits_2_naming_the_corrupt_line(tmp_path, capsys):
    from executive.cli import main
    real = write_logs(tmp_path / "real", synthetic_trials(3, 15))
    bad = real / "trial_0002.jsonl"
    bad.write_text(bad.read_text() + "{cut sho\n")
    sim = write_logs(tmp_path / "sim", synthetic_trials(3, 16))
    assert main(["diagnose", "--real", str(real), "--sim", str(sim)]) == 2
    err = capsys.readouterr().err
    lines = bad.read_text().count("\n")
    assert f"{bad}:{lines}: corrupt JSON" in err and "Traceback" not in err
    assert main(["diagnose", "--real", str(real), "--sim", str(sim), "--skip-bad",
                 "--json"]) == 0


def test_diagnose_exits_2_on_an_empty_folder_and_a_mission_that_does_not_match(tmp_path,
                                                                               capsys):
    from executive.cli import main
    sim = write_logs(tmp_path / "sim", synthetic_trials(3, 17))
    (tmp_path / "empty").mkdir()
    assert main(["diagnose", "--real", str(tmp_path / "empty"), "--sim", str(sim)]) == 2
    assert "holds no trial log" in capsys.readouterr().err
    assert main(["diagnose", "--real", str(sim), "--sim", str(sim), "--mission",
                 "missions/machine_shop.yaml"]) == 2
    assert "is not the mission 'machine_shop'" in capsys.readouterr().err


def test_diagnose_exits_2_when_the_logs_put_down_other_objects_than_the_mission(tmp_path,
                                                                                capsys):
    from executive.cli import main
    mission = tmp_path / "one_box.yaml"
    mission.write_text("name: one_box\nworld: {ids: [battery_box_1]}\n")
    logs = write_logs(tmp_path / "logs", synthetic_trials(2, 18), mission="one_box")
    assert main(["diagnose", "--real", str(logs), "--sim", str(logs), "--mission",
                 str(mission)]) == 2
    assert "objects: the log has no count of objects, but" in capsys.readouterr().err


def test_a_log_error_survives_pickling():
    import pickle

    from executive.record.log_reader import LogError, LogProblem
    error = LogError([LogProblem(Path("a.jsonl"), 3, "stage", "bad")])
    assert str(pickle.loads(pickle.dumps(error))) == "a.jsonl:3: stage: bad"


def test_the_batched_permutation_tests_give_the_loops_p_values():
    from executive.diagnosis import where

    rng = np.random.default_rng(3)
    values = ([rng.normal(0.3, 1, rng.integers(1, 6)) for _ in range(7)],
              [rng.normal(0.0, 1, rng.integers(1, 6)) for _ in range(9)])
    counts = tuple([(int(a), int(rng.integers(0, a + 1))) for a in rng.integers(1, 6, n)]
                   for n in (7, 9))
    for statistic, sides in ((where._energy, values), (where._rate_gap, counts)):
        batched = where.trial_permutation_p(statistic, *sides, np.random.default_rng(1), 499)
        looped = where.trial_permutation_p(lambda a, b, f=statistic: f(a, b), *sides,
                                           np.random.default_rng(1), 499)
        assert batched[0] == looped[0] and batched[1] == pytest.approx(looped[1])
