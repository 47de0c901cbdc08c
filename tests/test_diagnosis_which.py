"""Which and how far, on the synthetic robot (statistics only, no physics): a planted effect is
recovered inside its interval, a null case stays quiet, the held-out half never feeds the fit,
an outside effect is called unexplained, two effects are found as a pair, and a candidate
written outside the package is fitted like a built-in one."""

import sys
import textwrap

import numpy as np
import pytest

from executive.cli import main
from executive.diagnosis import synthetic as sy
from executive.diagnosis.candidates import resolve_candidates
from executive.diagnosis.features import Reference, trial_features
from executive.diagnosis.pipeline import diagnose
from executive.diagnosis.which import Explainer, Sides, explain, split_trials

BASE_SEEDS = [1_000_000 + i for i in range(10)]
SIM = sy.SyntheticSimulator()
BASE = SIM.simulate([((), s) for s in BASE_SEEDS])
LIBRARY = resolve_candidates([sy.type_name(c) for c in sy.LIBRARY])


def real_trials(effects, n=10, seed=5000):
    extras = tuple((sy.type_name(cls), tuple(params.items())) for cls, params in effects)
    return SIM.simulate([(extras, seed + i) for i in range(n)])


def run(real, candidates=LIBRARY):
    return diagnose(real, BASE, sy.STAGES, simulator=SIM, base=BASE, base_seeds=BASE_SEEDS,
                    candidates=candidates).report


def test_a_planted_effect_is_recovered_with_its_magnitude_inside_the_interval():
    report = run(real_trials([(sy.SyntheticDrift, {"mm_per_leg": 12.0})]))
    assert report["gap_stages"][0] == "transport"
    assert report["best"]["effect"] == sy.type_name(sy.SyntheticDrift)
    lo, hi = report["best"]["interval"]["mm_per_leg"]
    assert lo <= 12.0 <= hi and hi - lo < 5.0
    assert report["closure_heldout"] > 0.8 and not report["unexplained"]
    assert report["gap_after"] < 0.2 * report["gap_before"]


def test_an_error_drawn_with_a_random_sign_is_fitted_from_the_spread_it_adds():
    report = run(real_trials([(sy.SyntheticArmBias, {"bias_mm": 8.0})], n=16))
    assert report["best"]["effect"] == sy.type_name(sy.SyntheticArmBias)
    assert abs(report["best"]["params"]["bias_mm"] - 8.0) < 1.5


def test_a_null_case_names_no_gap_and_fits_nothing():
    report = run(real_trials([], seed=7000))
    assert report["gap_stages"] == [] and report["best"] is None
    assert report["which"] == "not run: no gap to explain"


def test_the_gap_is_zero_on_average_when_the_model_is_right():
    gaps = []
    for k in range(12):
        real = real_trials([], seed=9000 + 100 * k)
        reference = Reference.of(trial_features(BASE, sy.STAGES))
        names, sim = reference.summaries(trial_features(BASE, sy.STAGES))
        _, r = reference.summaries(trial_features(real, sy.STAGES))
        cal, held = split_trials(len(real))
        columns = [names.index(n) for n in ("perceive:floor_tilt_deg", "grasp:sim_s",
                                            "transport:lane_fix_residual_mm[0]")]
        gaps.append(Explainer(Sides(names, sim, r[cal], r[held]), columns).gap())
    assert abs(np.median(gaps)) < 2.0


def test_poisoning_the_held_out_half_does_not_move_the_fit():
    real = real_trials([(sy.SyntheticTilt, {"bias_deg": 1.0})])
    reference = Reference.of(trial_features(BASE, sy.STAGES))
    names, sim = reference.summaries(trial_features(BASE, sy.STAGES))
    _, r = reference.summaries(trial_features(real, sy.STAGES))
    cal, held = split_trials(len(real))
    from executive.diagnosis.bank import build_bank
    from executive.diagnosis.pipeline import bank_points

    banks = [build_bank(SIM, c, BASE_SEEDS, bank_points(c)) for c in LIBRARY[:3]]
    summaries = [reference.summaries(trial_features(b.trials, sy.STAGES))[1] for b in banks]
    clean = explain(Sides(names, sim, r[cal], r[held]), banks, summaries)
    poisoned = r[held] + np.random.default_rng(1).normal(0, 50, r[held].shape)
    dirty = explain(Sides(names, sim, r[cal], poisoned), banks, summaries)
    assert clean["gap_summaries"] == dirty["gap_summaries"]
    def fits(report):  # the ranking's order is by held-out closure, so compare by effect
        return {e["effect"]: (e["params"], e["interval"]) for e in report["ranking"]}

    assert fits(clean) == fits(dirty)
    assert clean["gap_before"] != dirty["gap_before"]  # the held-out half is what is scored


def test_an_effect_outside_the_library_is_called_unexplained_at_its_stage():
    report = run(real_trials([(sy.SyntheticGlare, {"strength": 0.6})]))
    assert report["gap_stages"][0] == "perceive"
    assert report["unexplained"] and report["best"] is None
    assert "perceive" in report["residual_stages"]


def test_two_effects_at_once_are_found_as_a_pair_with_shapley_shares():
    report = run(real_trials([(sy.SyntheticTilt, {"bias_deg": 1.5}),
                              (sy.SyntheticDrift, {"mm_per_leg": 15.0})]))
    assert isinstance(report["best"], list)
    assert {m["effect"] for m in report["best"]} == {sy.type_name(sy.SyntheticTilt),
                                                     sy.type_name(sy.SyntheticDrift)}
    shares = [m["shapley_closure"] for m in report["best"]]
    assert sum(shares) == pytest.approx(report["closure_heldout"], abs=1e-9)
    assert all(share > 0 for share in shares)


def test_a_candidate_written_outside_the_package_is_fitted(tmp_path, monkeypatch):
    (tmp_path / "lab_effects.py").write_text(textwrap.dedent("""
        from executive.diagnosis.synthetic import SyntheticEffect

        class SlowGrip(SyntheticEffect):
            name = "slow_grip"
            prior = {"extra_s": (0.0, 2.0)}

            def on_stage(self, stage, values, rng):
                if stage == "grasp":
                    values["sim_s"] += self.params["extra_s"]
                return values
        """))
    monkeypatch.syspath_prepend(str(tmp_path))
    outside = resolve_candidates(["lab_effects:SlowGrip"])
    real = SIM.simulate([((("lab_effects:SlowGrip", (("extra_s", 1.2),)),), 5000 + i)
                         for i in range(10)])
    report = run(real, candidates=LIBRARY + outside)
    assert report["best"]["effect"] == "lab_effects:SlowGrip"
    assert abs(report["best"]["params"]["extra_s"] - 1.2) < 0.3
    sys.modules.pop("lab_effects", None)


def test_an_unknown_candidate_or_one_that_does_not_import_exits_2_naming_it(tmp_path, capsys,
                                                                           monkeypatch):
    (tmp_path / "broken_lab.py").write_text("raise RuntimeError('no calibration file')\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    assert main(["diagnose", "--real", str(tmp_path), "--sim", str(tmp_path),
                 "--candidates", "head_tilt,broken_lab:Glare"]) == 2
    err = capsys.readouterr().err
    assert "--candidates: unknown effect 'head_tilt'; did you mean 'head_tilt_bias'?" in err
    assert "--candidates: importing module 'broken_lab' failed: RuntimeError" in err


def test_the_quick_check_suite_scores_the_method_blind(capsys):
    assert main(["diagnose", "check", "--suite", "quick", "--json"]) == 0
    import json

    result = json.loads(capsys.readouterr().out)
    assert result["stage_accuracy"] == 1.0
    assert result["null_false_alarm_rate"] == 0.0
    assert result["top1_accuracy"] >= 0.8
    assert result["median_magnitude_error"] <= 0.1
    assert result["median_closure_heldout"] >= 0.8
    assert result["out_of_library_rate"] == 1.0
    assert result["undetectable"] == sum(not c["detectable"] for c in result["cases"]
                                         if c["kind"] != "null")
