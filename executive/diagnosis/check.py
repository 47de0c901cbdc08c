"""``diagnose check``: the diagnosis run blind on data whose effect is withheld, and scored.

Each case draws its effects' parameters uniformly from their priors, makes "real" trials with
them, and hands the diagnosis nothing but those trials, the sim and the candidate library. The
case's truth is only used afterwards, to score:

- **stage**: the first of ``gap_stages`` against ``STAGE_OF[effect]``, the stage where the
  effect first acts along the chain (for two effects, the earlier of theirs);
- **top-1**: the best candidate is the true effect (for two effects, the best is the true pair,
  less a member whose stage "where" does not name: that one is below detection); apart,
  whether the ranking's first candidate is a true effect, named or not;
- **magnitude error**: |fitted - true| / prior width, the worst parameter, when top-1 is right;
- **closure**: the held-out closure of the best model;
- **null false alarms**: null cases (real is the sim) where any gap stage is named;
- **out of library**: the stage named, and the case called unexplained or closed by under half.

A case is **detectable** when "where" names a gap at all; cases below that are counted apart,
never dropped silently (``undetectable``), and left out of the stage, top-1, magnitude and
closure scores.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .bank import Run, Simulator
from .candidates import Candidate, resolve_candidates
from .pipeline import diagnose

HALF = 0.5
SMALL_CASES = 9
REAL_SEED_BASE = 20_000
"""Real trials of case i of a suite run with ``--seed s`` are on seeds REAL_SEED_BASE +
100,000 s + 1000 i + t: away from the sim's, and fresh for every suite seed."""

STAGE_OF = {
    "depth_noise": "perceive", "camera_extrinsic_error": "perceive",
    "head_tilt_bias": "perceive", "lighting": "perceive", "joint_error": "perceive",
    "latency": "perceive", "arm_height_error": "perceive", "base_motion_error": "align",
    "wheel_slip": "align", "jaw_arc": "grasp", "jaw_delay": "grasp",
    "friction_scale": "grasp", "object_mass": "grasp", "grip_force": "verify",
    "pad_wear": "verify", "arm_sag": "verify",
}
"""Where each built-in effect first acts along the mission's chain: the stage a right
diagnosis names first. Sensing effects and head joints act on the first survey, and so does the
arm's height error, since the HSR's torso (and the head camera on it) rides on the arm lift;
base motion on the approach, which the close view measures; the jaws and the object's own
mass and friction on the grasp, where the closing jaws first push the object; grip force, pad
friction and the load's sag on the lift and hold, where the jaws first carry the load."""


@dataclass(frozen=True)
class Case:
    """One blind case: its kind and the effects that make its real data."""

    kind: str
    effects: tuple[str, ...] = ()


@dataclass
class Suite:
    """A check suite: the world it runs in and its cases."""

    name: str
    simulator: Simulator
    candidates: list[Candidate]
    cases: list[Case]
    stage_of: dict[str, str]
    real_trials: int = 10
    sim_trials: int = 20
    effect_classes: dict[str, type] = field(default_factory=dict)


def draw_params(cls: type, rng: np.random.Generator) -> dict[str, float]:
    """Return parameters drawn uniformly from the effect's prior."""
    return {name: round(float(rng.uniform(lo, hi)), 6) for name, (lo, hi) in cls.prior.items()}


def run_case(suite: Suite, index: int, case: Case, base, base_seeds, seed: int) -> dict:
    """Return the scored result of one case."""
    from ..world.reality import resolve_effect

    rng = np.random.default_rng([seed, index])
    truth = [(name, draw_params(resolve_effect(name), rng)) for name in case.effects]
    extras = tuple((name, tuple(params.items())) for name, params in truth)
    runs: list[Run] = [(extras, REAL_SEED_BASE + 100_000 * seed + 1000 * index + t)
                       for t in range(suite.real_trials)]
    started = time.perf_counter()
    real = suite.simulator.simulate(runs, f"case {index + 1}: real")
    simulated = time.perf_counter()
    stages = base[0].stages
    report = diagnose(real, base, stages, seed=seed, simulator=suite.simulator,
                      base=base, base_seeds=base_seeds, candidates=suite.candidates).report
    scored = score_case(suite, stages, case, truth, report)
    scored["seconds"] = {"real": round(simulated - started, 1),
                         "diagnose": round(time.perf_counter() - simulated, 1)}
    return scored


def score_case(suite: Suite, stages: Sequence[str], case: Case, truth: list[tuple[str, dict]],
               report: dict) -> dict:
    """Return what the diagnosis said about one case, scored against its truth."""
    named = report["gap_stages"]
    out = {"kind": case.kind, "effects": [{"effect": n, "params": p} for n, p in truth],
           "gap_stages": named, "detectable": bool(named), "unexplained": report["unexplained"],
           "best": report["best"], "closure_heldout": report.get("closure_heldout"),
           "ranked_first": report["ranking"][0]["effect"] if report["ranking"] else None,
           "gap_before": report["gap_before"], "gap_after": report["gap_after"]}
    if case.kind == "null":
        out["false_alarm"] = bool(named)
        return out
    expected = [suite.stage_of.get(n) for n, _ in truth]
    chain = [s for s in stages if s in expected]
    out["expected_stage"] = chain[0] if chain else None
    out["stage_right"] = bool(named) and named[0] == out["expected_stage"]
    best = report["best"]
    members = [] if best is None else ([best] if isinstance(best, dict) else best)
    out["best_effects"] = [m["effect"] for m in members]
    if case.kind == "outside":
        closure = report.get("closure_heldout")
        out["called_unexplained_or_low"] = bool(report["unexplained"] or best is None
                                                or not (closure or 0) >= HALF)
        return out
    # A member of a pair whose stage the data never show is below detection: the best is
    # then right to name the other alone.
    seen = [n for n, _ in truth if suite.stage_of.get(n) in named] if len(truth) > 1 \
        else [n for n, _ in truth]
    out["detected_effects"] = seen
    out["top1_right"] = bool(seen) and sorted(out["best_effects"]) == sorted(seen)
    out["ranked_first_right"] = out["ranked_first"] in seen
    if out["top1_right"]:
        errors = []
        for member in members:
            true = dict(truth)[member["effect"]]
            prior = suite.effect_classes[member["effect"]].prior
            errors += [abs(member["params"][k] - true[k]) / (hi - lo)
                       for k, (lo, hi) in prior.items() if hi > lo]
        out["magnitude_error"] = max(errors) if errors else 0.0
    return out


def run_suite(suite: Suite, seed: int = 0, limit: int | None = None,
              progress: Callable[[int, int, dict], None] | None = None) -> dict:
    """Return the suite's cases (the first ``limit`` of them) and scores; ``progress`` is
    told each case's result as it comes."""
    base, base_seeds = suite.simulator.plain(suite.sim_trials)
    chosen = suite.cases[:limit] if limit else suite.cases
    cases = []
    for index, case in enumerate(chosen):
        cases.append(run_case(suite, index, case, base, base_seeds, seed))
        if progress is not None:
            progress(index + 1, len(chosen), cases[-1])
    return {"suite": suite.name, "cases": cases, "of_cases": len(suite.cases),
            **scores(cases)}


def scores(cases: Sequence[dict]) -> dict:
    """Return the suite's scores (NaN where no case counts towards one)."""
    def rate(values: list[bool]) -> float:
        return float(np.mean(values)) if values else float("nan")

    def median(values: list[float]) -> float:
        return float(np.median(values)) if values else float("nan")

    seen = [c for c in cases if c["kind"] != "null" and c["detectable"]]
    library = [c for c in seen if c["kind"] != "outside"]
    return {
        "stage_accuracy": rate([c["stage_right"] for c in seen]),
        "top1_accuracy": rate([c["top1_right"] for c in library]),
        "ranked_first_accuracy": rate([c["ranked_first_right"] for c in library]),
        "median_magnitude_error": median([c["magnitude_error"] for c in library
                                          if "magnitude_error" in c]),
        "median_closure_heldout": median([c["closure_heldout"] for c in library
                                          if c["closure_heldout"] is not None
                                          and np.isfinite(c["closure_heldout"])]),
        "null_false_alarm_rate": rate([c["false_alarm"] for c in cases if c["kind"] == "null"]),
        "out_of_library": [{"effects": [e["effect"] for e in c["effects"]],
                            "stage_named": c["gap_stages"][0] if c["gap_stages"] else None,
                            "stage_right": c["stage_right"],
                            "called_unexplained_or_low": c["called_unexplained_or_low"]}
                           for c in cases if c["kind"] == "outside"],
        "out_of_library_rate": rate([c["stage_right"] and c["called_unexplained_or_low"]
                                     for c in cases if c["kind"] == "outside"
                                     and c["detectable"]]),
        "case_count": len(cases),
        "undetectable": sum(1 for c in cases if c["kind"] != "null" and not c["detectable"]),
    }


def quick_suite() -> Suite:
    """Return the quick suite: the synthetic robot (seconds, no physics), its eight effects as
    the library, each withheld once, one effect the sim has at another size, two pairs, an
    effect outside the library twice, and four null cases."""
    from . import synthetic as sy

    names = [sy.type_name(c) for c in sy.LIBRARY]
    depth = sy.type_name(sy.SyntheticDepthNoise)
    sim = sy.SyntheticSimulator([(depth, {"sigma_mm": 1.0})])
    glare = sy.type_name(sy.SyntheticGlare)
    cases = [Case("absent", (n,)) for n in names if n != depth]
    cases += [Case("magnitude", (depth,)),
              Case("pair", (sy.type_name(sy.SyntheticTilt), sy.type_name(sy.SyntheticDrift))),
              Case("pair", (sy.type_name(sy.SyntheticLighting),
                            sy.type_name(sy.SyntheticPadWear))),
              Case("outside", (glare,)), Case("outside", (glare,))]
    cases += [Case("null")] * 4
    classes = {sy.type_name(c): c for c in (*sy.LIBRARY, sy.SyntheticGlare)}
    stage_of = {sy.type_name(c): sy.STAGE_OF[c.name] for c in (*sy.LIBRARY, sy.SyntheticGlare)}
    return Suite("quick", sim, resolve_candidates(names), cases, stage_of,
                 effect_classes=classes)


EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
DEFAULT_MISSION = EXAMPLES / "missions" / "three_objects.yaml"
OUTSIDE_EFFECT = "specular_dropout:SpecularDropout"
"""An effect written outside the project (``examples/effects``), unknown to the library."""


def small_suite(workers: int = 1, mission: str | None = None) -> Suite:
    """Return the small suite: the default suite's world with six candidates (head tilt, pad
    wear, latency, object mass, arm height error, arm sag) and nine cases (each of the first
    four withheld, the arm height error at another size, head tilt with pad wear, the outside
    effect, two null cases: the default suite's first nine): whole missions in about half an
    hour on 2 cores."""
    suite = default_suite(workers, mission)
    suite.name = "small"
    suite.candidates = resolve_candidates(
        "head_tilt_bias,pad_wear,latency,object_mass,arm_height_error,arm_sag")
    suite.cases = suite.cases[:SMALL_CASES]
    return suite


def default_suite(workers: int = 1, mission: str | None = None) -> Suite:
    """Return the default suite: whole missions of ``three_objects`` in the ``hsr`` sim, every
    built-in effect as a candidate; cases over perception, motion, grasping and transport,
    effects the sim lacks and effects it has at another size, a pair, an effect outside the
    library (``examples/effects``, put on the path as a user would with PYTHONPATH) and null
    cases."""
    import sys

    from ..mission import load_mission
    from ..world.effects import BUILTIN
    from ..world.reality import reality_path, resolve_effect
    from .bank import MissionSimulator

    mission_path = str(mission or DEFAULT_MISSION)
    load_mission(mission_path)
    if str(EXAMPLES / "effects") not in sys.path:
        sys.path.insert(0, str(EXAMPLES / "effects"))
    realities = (str(reality_path("hsr")),)
    # Kinds interleaved, so that the first cases (the small suite's, and a --limit run's)
    # already span them; a case's real data depend on its place, so the small suite's are
    # the default suite's first nine and a bank cache serves both.
    cases = [Case("absent", ("head_tilt_bias",)), Case("absent", ("pad_wear",)), Case("null"),
             Case("outside", (OUTSIDE_EFFECT,)), Case("absent", ("latency",)),
             Case("absent", ("object_mass",)), Case("magnitude", ("arm_height_error",)),
             Case("pair", ("head_tilt_bias", "pad_wear")), Case("null"),
             Case("magnitude", ("depth_noise",)), Case("absent", ("lighting",)),
             Case("absent", ("wheel_slip",)), Case("absent", ("jaw_delay",)),
             Case("absent", ("grip_force",))]
    return Suite("default", MissionSimulator(mission_path, realities, workers),
                 resolve_candidates("all"), cases, {**STAGE_OF, OUTSIDE_EFFECT: "perceive"},
                 effect_classes={**BUILTIN, OUTSIDE_EFFECT: resolve_effect(OUTSIDE_EFFECT)})
