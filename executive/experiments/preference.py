"""``executive bench preference``: how well a few labels teach the operator's grasp preference.

Protocol (docs/preference_model.md, "The benchmark"):

- Three disjoint sets of preference tools and poses: the VAE's training crops (fresh tool
  variants, world seeds of bench seed 1; ``executive train preference``), the label pool
  (``variants_per_family`` tools per family from variant pool ``LABEL_POOL``, world seeds of
  ``2 + 10 S``) and the test set (pool ``TEST_POOL``, seeds ``3 + 10 S``). The scripted operator
  labels every grasp (``world.oracle.scripted_operator``); no test tool or pose is ever seen
  by the VAE or in a label.
- For every label-set size (10, 20, 30, 60), ``draws`` random label sets from the pool; each
  fits the three GPs, which are scored on every test grasp: classification accuracy; the
  score's median relative error |pred - true| / true over the test grasps the operator calls
  good (where the true score is at least 0.18), and its mean absolute error over all; the
  correction's median error (mm, degrees) against leaving the grasp where it is.
- ``preferred_pick_rate``: per test tool, among Dex-Net MM's own ranked candidates, whether
  the grasp picked first is one the operator calls good: ``human_guided`` (the highest
  preference) against Dex-Net MM (its rank 0); ``best_score_pick_rate`` the same for the
  candidate of highest operator score. ``corrected_pick_rate``: Dex-Net MM's first grasp moved
  by the predicted correction to the nearest candidate.
- Baselines in the same run, on the same draws: the GP on raw pixels (crops averaged to
  4 x 10 x 10), on PCA features (24 components of 4 x 25 x 25 crops, fitted on the label
  pool's crops), and the VAE-ic latents against the plain VAE's.
- First object: ``demonstrations`` scenes of two to five tools, the operator's first pick in
  each, teach ``ObjectChooser`` (each object described by the tool-kind recogniser and its
  distance); agreement is scored on ``choice_tests`` other scenes, for ``choice_draws`` sets
  of demonstrations drawn from a pool of ``demonstration_pool`` scenes.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import cv2
import numpy as np
from sklearn.decomposition import PCA

from ..pool import map_tasks
from ..skills.preference.gp import (
    CorrectionGP,
    GoodBadGP,
    ScoreGP,
    corrected_grasp,
    most_uncertain,
    nearest_candidate,
)
from ..skills.preference.model import to_grasp_frame
from ..skills.preference.selection import ObjectChooser
from ..skills.preference.tool_kinds import TOOL_KINDS_PATH, ToolKinds, describe
from ..skills.preference.vae import VAE_PATH, TrainedVAE
from ..training.preference_data import generate_crops, load_crops
from ..training.tool_kinds import SURVEY_FROM_XY, survey_tools
from ..world.oracle.scripted_operator import MIN_GOOD_SCORE, ScriptedOperator

VAE_IC_PATH = VAE_PATH.with_name("preference_vae_ic.pt")
LABEL_SIZES = (10, 20, 30, 60)
ACTIVE_START = 4
"""Labels drawn at random before ``active_draw`` starts asking about the least sure grasp."""
LABEL_POOL, TEST_POOL = 2, 3
"""The variant pools (``tool_variant``'s ``variant_seed``) of the label and test tools."""
ANGLE_SCALE_M = 0.02
"""A radian of jaw angle counts as 2 cm when a corrected grasp looks for the nearest candidate."""
THESIS = {"accuracy_at_30": 0.90, "accuracy_at_60": 0.95, "latent_dim": 20,
          "table_5_1": {"vae": 0.864, "vae_ic": [0.712, 0.798]},
          "score_median_relative_error_at_60": 0.20}
GOALS = {"accuracy_at_30": 0.90, "accuracy_at_60": 0.95, "score_median_relative_error": 0.20,
         "preferred_pick_rate": 0.80, "pick_rate_over_dexnet": 2.0,
         "first_object_agreement": 0.90}


@dataclass(frozen=True)
class BenchSettings:
    """What ``preference_bench`` runs (see the module docstring)."""

    seed: int = 0
    label_scenes: int = 15
    test_scenes: int = 20
    variants_per_family: int = 2
    draws: int = 10
    sizes: tuple[int, ...] = LABEL_SIZES
    demonstrations: int = 20
    choice_tests: int = 50
    demonstration_pool: int = 60
    choice_draws: int = 10
    workers: int = 1
    kernel: str = "rbf"


# -- data ------------------------------------------------------------------------------------


def bench_sets(settings: BenchSettings, cache: Path | None = None
               ) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Return the label pool and the test set (``generate_crops`` arrays), read from ``cache``
    when it holds them for these settings and written there otherwise."""
    out = []
    for name, scenes, pool in (("labels", settings.label_scenes, LABEL_POOL),
                               ("test", settings.test_scenes, TEST_POOL)):
        seed = pool + 10 * settings.seed
        path = None if cache is None else cache / (
            f"{name}_s{seed}_n{scenes}_v{settings.variants_per_family}.npz")
        if path is not None and path.exists():
            out.append(load_crops(path))
            continue
        out.append(generate_crops(scenes, seed, variants_per_family=settings.variants_per_family,
                                  variant_seed=pool, workers=settings.workers,
                                  progress=f"preference {name} scenes", out=path))
    return out[0], out[1]


def _downsample(crops: np.ndarray, size: int) -> np.ndarray:
    """Return crops (N, 4, 100, 100) averaged to (N, 4 * size * size)."""
    out = np.empty((len(crops), 4, size, size), np.float32)
    for n, crop in enumerate(crops):
        for c in range(4):
            out[n, c] = cv2.resize(crop[c].astype(np.float32), (size, size),
                                   interpolation=cv2.INTER_AREA)
    return out.reshape(len(crops), -1)


def _standardised(train: np.ndarray, *others: np.ndarray) -> list[np.ndarray]:
    mean, std = train.mean(axis=0), train.std(axis=0) + 1e-6
    return [(a - mean) / std for a in (train, *others)]


def feature_sets(pool: dict, test: dict, vaes: dict[str, TrainedVAE]
                 ) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Return, per representation, the label pool's and the test set's features: each VAE's
    standardised latents, raw pixels (4 x 10 x 10, standardised on the pool) and PCA (24
    components of 4 x 25 x 25 crops, fitted on the pool)."""
    sets = {name: (vae.standardise(vae.encode(pool["crops"])),
                   vae.standardise(vae.encode(test["crops"]))) for name, vae in vaes.items()}
    a, b = _standardised(_downsample(pool["crops"], 10), _downsample(test["crops"], 10))
    sets["raw_pixels"] = (a, b)
    coarse_pool, coarse_test = _downsample(pool["crops"], 25), _downsample(test["crops"], 25)
    pca = PCA(24, random_state=0).fit(coarse_pool)
    sets["pca"] = tuple(_standardised(pca.transform(coarse_pool), pca.transform(coarse_test)))
    return sets


# -- scoring ---------------------------------------------------------------------------------


def _draw(rng: np.random.Generator, pool: dict, n: int) -> np.ndarray:
    """Return ``n`` pool indices with at least one good and one bad grasp among them. Raises
    ValueError when the pool cannot give such a set."""
    good = np.asarray(pool["good"])
    if not 2 <= n <= len(good) or good.all() or not good.any():
        raise ValueError(f"cannot draw {n} labels of both kinds from a pool of {len(good)} "
                         f"({int(good.sum())} good)")
    while True:
        picked = rng.choice(len(good), n, replace=False)
        if good[picked].any() and not good[picked].all():
            return picked


def active_draw(rng: np.random.Generator, x_pool: np.ndarray, pool: dict, n: int,
                kernel: str, start: int = ACTIVE_START) -> np.ndarray:
    """Return ``n`` pool indices in the order an operator would label them if each time asked
    about the grasp the classifier is least sure of: ``start`` drawn at random (both verdicts
    among them), then one at a time the most uncertain under the GP fitted to those before.
    Every prefix is itself a label set. Raises ValueError as ``_draw`` does."""
    picked = list(_draw(rng, pool, min(start, n)))
    good = np.asarray(pool["good"])
    while len(picked) < n:
        classifier = GoodBadGP(kernel).fit(x_pool[picked], good[picked])
        picked.append(most_uncertain(classifier, x_pool, np.array(picked)))
    return np.array(picked)


def _objects(data: dict) -> list[np.ndarray]:
    """Return, per tool, the row indices of Dex-Net MM's ranked candidates, rank 0 first."""
    keys = data["scene"].astype(np.int64) * 100 + data["instance"].astype(np.int64)
    out = []
    for key in np.unique(keys):
        rows = np.nonzero((keys == key) & (data["rank"] >= 0))[0]
        if len(rows):
            out.append(rows[np.argsort(data["rank"][rows])])
    return out


def _grasp_frame_corrections(data: dict) -> np.ndarray:
    return to_grasp_frame(data["correction"], data["grasp_world"][:, 3].astype(np.float64))


def score_draw(x_pool: np.ndarray, x_test: np.ndarray, pool: dict, test: dict,
               picked: np.ndarray, kernel: str, objects: list[np.ndarray]) -> dict:
    """Return one label set's figures on the test set (see the module docstring)."""
    start = time.perf_counter()
    classifier = GoodBadGP(kernel).fit(x_pool[picked], pool["good"][picked])
    prob = classifier.prob_good(x_test)
    fit_predict_s = time.perf_counter() - start
    scorer = ScoreGP(kernel).fit(x_pool[picked], pool["score"][picked])
    score = scorer.predict(x_test)
    corrector = CorrectionGP(kernel).fit(x_pool[picked],
                                         _grasp_frame_corrections(pool)[picked])
    true_good, true_score = np.asarray(test["good"]), np.asarray(test["score"], np.float64)
    on = true_good & (true_score > 0)
    local = corrector.predict(x_test)
    g = test["grasp_world"][:, [0, 1, 3]].astype(np.float64)
    predicted = corrected_grasp(g, local) - g
    truth = test["correction"].astype(np.float64)
    xy_err = np.hypot(*(predicted[:, :2] - truth[:, :2]).T)
    th_err = np.abs((predicted[:, 2] - truth[:, 2] + np.pi / 2) % np.pi - np.pi / 2)
    bad = ~true_good
    preference = (prob + score) / 2
    picks = {"human_guided": [], "dexnet_mm": [], "corrected": [], "best_human": [],
             "best_dexnet": [], "reachable": []}
    for rows in objects:
        mine = rows[int(np.argmax(preference[rows]))]
        target = corrected_grasp(g[rows[0]], local[rows[0]])[0]
        moved = rows[nearest_candidate(target, g[rows], ANGLE_SCALE_M)]
        best = true_score[rows].max()
        picks["human_guided"].append(true_good[mine])
        picks["dexnet_mm"].append(true_good[rows[0]])
        picks["corrected"].append(true_good[moved])
        picks["best_human"].append(true_score[mine] >= best)
        picks["best_dexnet"].append(true_score[rows[0]] >= best)
        picks["reachable"].append(true_good[rows].any())
    return {"accuracy": float(((prob > 0.5) == true_good).mean()),
            "score_median_relative_error": float(np.median(np.abs(score[on] - true_score[on])
                                                           / true_score[on])),
            "score_mae": float(np.mean(np.abs(score - true_score))),
            "correction_xy_mm": float(1000 * np.median(xy_err[bad])),
            "correction_theta_deg": float(np.degrees(np.median(th_err[bad]))),
            "fit_predict_s": fit_predict_s,
            **{f"pick_{k}": float(np.mean(v)) for k, v in picks.items()}}


def _summary(rows: list[dict], key: str) -> dict:
    values = np.array([r[key] for r in rows])
    return {"mean": float(values.mean()), "min": float(values.min()),
            "max": float(values.max())}


def _scored(x_pool: np.ndarray, x_test: np.ndarray, pool: dict, test: dict,
            label_sets: list[np.ndarray], kernel: str, objects: list[np.ndarray]) -> dict:
    """Return each ``score_draw`` figure summarised (mean, min, max) over ``label_sets``."""
    rows = [score_draw(x_pool, x_test, pool, test, picked, kernel, objects)
            for picked in label_sets]
    return {k: _summary(rows, k) for k in rows[0]}


def grasp_figures(sets: dict, pool: dict, test: dict, settings: BenchSettings) -> dict:
    """Return every representation's figures by label-set size: each size drawn
    ``settings.draws`` times (the same draws for every representation)."""
    objects = _objects(test)
    out: dict[str, dict] = {name: {} for name in sets}
    for size in settings.sizes:
        rng = np.random.default_rng([settings.seed, size])
        draws = [_draw(rng, pool, size) for _ in range(settings.draws)]
        for name, (x_pool, x_test) in sets.items():
            out[name][str(size)] = _scored(x_pool, x_test, pool, test, draws, settings.kernel,
                                           objects)
    return out


def active_figures(x_pool: np.ndarray, x_test: np.ndarray, pool: dict, test: dict,
                   settings: BenchSettings) -> dict:
    """Return the VAE's figures by label-set size with the labels chosen by uncertainty
    (``active_draw``): ``settings.draws`` label sequences, each scored at every size."""
    objects, largest = _objects(test), max(settings.sizes)
    rng = np.random.default_rng([settings.seed, 1, largest])
    sequences = [active_draw(rng, x_pool, pool, largest, settings.kernel)
                 for _ in range(settings.draws)]
    return {str(size): _scored(x_pool, x_test, pool, test,
                               [order[:size] for order in sequences], settings.kernel, objects)
            for size in settings.sizes}


# -- first object ----------------------------------------------------------------------------


def choice_scene(seed: int) -> tuple[list[np.ndarray], int] | None:
    """Return one first-object scene's observed tools (each its surface points, (N, 3)) and
    the operator's pick among them, or None when fewer than two tools are seen. Two to five
    tools of random families (fresh variants) lie on the floor; one survey frame from where
    the robot stands shows them (``training.tool_kinds.survey_tools``)."""
    seen = survey_tools(seed)
    if len(seen) < 2:
        return None
    pick = ScriptedOperator().first_choice([(t.spec, t.pose) for t in seen], SURVEY_FROM_XY)
    return [t.points for t in seen], pick


def first_object_figures(settings: BenchSettings, kinds_path: Path = TOOL_KINDS_PATH) -> dict:
    """Return the first-object agreement: ``ObjectChooser`` taught by ``demonstrations``
    scenes drawn ``choice_draws`` times from ``demonstration_pool`` scenes, each time scored on
    the same ``choice_tests`` other scenes (world seeds 7_000_000 + 10_000 S + n, tests first),
    every object described by the tool-kind recogniser at ``kinds_path``. The mean and the
    worst draw are given; the utilities are the first draw's. Raises ModelFileError when the
    recogniser's file cannot be read."""
    recogniser = ToolKinds.load(kinds_path)
    base = 7_000_000 + 10_000 * settings.seed
    needed = settings.choice_tests + settings.demonstration_pool
    seeds = list(range(base, base + needed + needed // 5))  # spares: some scenes show one tool
    scenes = [s for s in map_tasks(choice_scene, seeds, settings.workers,
                                   progress="first-object scenes") if s is not None][:needed]
    described = [(describe(points, SURVEY_FROM_XY, recogniser), pick)
                 for points, pick in scenes]
    tests, pool = described[:settings.choice_tests], described[settings.choice_tests:]
    rng = np.random.default_rng(settings.seed)
    draws, first = [], None
    for _ in range(settings.choice_draws):
        teach = rng.choice(len(pool), settings.demonstrations, replace=False)
        chooser = ObjectChooser().fit([(pool[i][0].rows, pool[i][1]) for i in teach])
        choices = [(chooser.choose(d.rows, d.confidence), picked) for d, picked in tests]
        unasked = [c.index == picked for c, picked in choices if not c.ask_operator]
        draws.append({"agreement": float(np.mean([c.index == p for c, p in choices])),
                      "ask_rate": float(np.mean([c.ask_operator for c, _ in choices])),
                      "agreement_when_not_asking": float(np.mean(unasked)) if unasked
                      else None})
        if first is None:
            first = chooser
    kinds = len(recogniser.kinds)
    utility = first.utility(np.eye(kinds + 1))
    agreement = [d["agreement"] for d in draws]
    unasked = [d["agreement_when_not_asking"] for d in draws
               if d["agreement_when_not_asking"] is not None]
    return {"demonstrations": settings.demonstrations, "test_scenes": len(tests),
            "draws": len(draws), "demonstration_pool": len(pool),
            "agreement": float(np.mean(agreement)), "agreement_min": float(np.min(agreement)),
            "chance": float(np.mean([1.0 / len(d.rows) for d, _ in tests])),
            "ask_rate": float(np.mean([d["ask_rate"] for d in draws])),
            "agreement_when_not_asking": float(np.mean(unasked)) if unasked else None,
            "per_draw": draws,
            "kind_utility": {k: round(float(u), 3)
                             for k, u in zip(recogniser.kinds, utility[:kinds], strict=True)},
            "utility_per_metre": round(float(utility[kinds]), 3),
            "recogniser": {"held_out_accuracy": recogniser.info.get("held_out_accuracy"),
                           "command": recogniser.info.get("command")}}


# -- the whole bench -------------------------------------------------------------------------


def gp_timing(x: np.ndarray, pool: dict, kernel: str, n: int = 60, repeats: int = 5) -> dict:
    """Return the median seconds to fit the classifier alone, and all three GPs, on ``n``
    labels and predict 260 grasps."""
    rng = np.random.default_rng(0)
    classifier, every = [], []
    for _ in range(repeats):
        picked = _draw(rng, pool, n)
        start = time.perf_counter()
        GoodBadGP(kernel).fit(x[picked], pool["good"][picked]).prob_good(x[:260])
        classifier.append(time.perf_counter() - start)
        ScoreGP(kernel).fit(x[picked], pool["score"][picked]).predict(x[:260])
        CorrectionGP(kernel).fit(x[picked], _grasp_frame_corrections(pool)[picked]
                                 ).predict(x[:260])
        every.append(time.perf_counter() - start)
    return {"labels": n, "predicted": 260, "classifier_median_s": float(np.median(classifier)),
            "median_s": float(np.median(every))}


def _family(data: dict, family: str) -> dict:
    keep = data["family"] == family
    return {k: v[keep] for k, v in data.items()}


def _headline(figures: dict) -> dict:
    def by_size(key: str) -> dict:
        return {size: {"mean": row[key]["mean"], "min": row[key]["min"]}
                for size, row in figures.items()}
    return {"accuracy_by_labels": by_size("accuracy"),
            "score_error": {"median_relative": by_size("score_median_relative_error"),
                            "mae": by_size("score_mae")},
            "correction_error": {"xy_mm": by_size("correction_xy_mm"),
                                 "theta_deg": by_size("correction_theta_deg")}}


def preference_bench(settings: BenchSettings, vae_path: Path = VAE_PATH,
                     vae_ic_path: Path | None = VAE_IC_PATH, cache: Path | None = None) -> dict:
    """Run the benchmark (module docstring) and return its figures as plain numbers. Raises
    ModelFileError when a VAE cannot be read."""
    start = time.perf_counter()
    vaes = {"vae": TrainedVAE.load(vae_path)}
    if vae_ic_path is not None and Path(vae_ic_path).exists():
        vaes["vae_ic"] = TrainedVAE.load(vae_ic_path)
    pool, test = bench_sets(settings, cache)
    sets = feature_sets(pool, test, vaes)
    figures = grasp_figures(sets, pool, test, settings)
    main = figures["vae"]
    # The thesis's own setting: labels and test grasps on one kind of tool (held-out scoops).
    scoop_pool, scoop_test = _family(pool, "scoop"), _family(test, "scoop")
    scoop_sets = {"vae": (sets["vae"][0][pool["family"] == "scoop"],
                          sets["vae"][1][test["family"] == "scoop"])}
    scoops = grasp_figures(scoop_sets, scoop_pool, scoop_test, settings)["vae"]
    active = active_figures(*sets["vae"], pool, test, settings)
    picks = {size: {"human_guided": row["pick_human_guided"], "dexnet_mm":
                    row["pick_dexnet_mm"]["mean"], "corrected": row["pick_corrected"],
                    "best_score_human_guided": row["pick_best_human"],
                    "best_score_dexnet_mm": row["pick_best_dexnet"]["mean"],
                    "reachable": row["pick_reachable"]["mean"]} for size, row in main.items()}
    result = {
        "settings": asdict(settings),
        "data": {"label_pool_grasps": int(len(pool["good"])),
                 "label_pool_tools": len(set(pool["object"].tolist())),
                 "test_grasps": int(len(test["good"])),
                 "test_tools": len(_objects(test)),
                 "test_good_share": float(np.mean(test["good"])),
                 "score_error_on": f"test grasps the operator calls good (true score >= "
                                   f"{MIN_GOOD_SCORE:.2f})"},
        **_headline(main),
        "preferred_pick_rate": picks,
        "baselines": {name: _headline(rows) for name, rows in figures.items() if name != "vae"},
        "active_labels": {**_headline(active),
                          "preferred_pick_rate": {size: row["pick_human_guided"]
                                                  for size, row in active.items()}},
        "scoops_only": {"test_grasps": int(len(scoop_test["good"])),
                        "label_pool_grasps": int(len(scoop_pool["good"])),
                        **_headline(scoops)},
        "gp_fit_predict": gp_timing(sets["vae"][0], pool, settings.kernel),
        "first_object_agreement": first_object_figures(settings),
        "vae": {name: {k: vae.info.get(k) for k in ("command", "crops", "train_s",
                                                     "held_out", "settings")}
                for name, vae in vaes.items()},
        "thesis": THESIS, "goals": GOALS,
    }
    result["wall_s"] = round(time.perf_counter() - start, 1)
    return result


def goals_met(result: dict) -> dict[str, bool | None]:
    """Return whether each goal of GOALS is met by a ``preference_bench`` result (None when
    the figure was not measured)."""
    acc = result["accuracy_by_labels"]
    picks = result["preferred_pick_rate"].get("60") or {}
    rel = result["score_error"]["median_relative"].get("60")
    hg = picks.get("human_guided", {}).get("mean")
    dn = picks.get("dexnet_mm")
    beats = {name: (acc.get("30", {}).get("mean", 0) >
                    b["accuracy_by_labels"].get("30", {}).get("mean", math.inf))
             for name, b in result["baselines"].items() if name in ("raw_pixels", "pca")}
    return {"accuracy_at_30": acc["30"]["mean"] >= GOALS["accuracy_at_30"] if "30" in acc
            else None,
            "accuracy_at_60": acc["60"]["mean"] >= GOALS["accuracy_at_60"] if "60" in acc
            else None,
            "score_median_relative_error": None if rel is None
            else rel["mean"] < GOALS["score_median_relative_error"],
            "preferred_pick_rate": None if hg is None else hg >= GOALS["preferred_pick_rate"],
            "pick_rate_over_dexnet": None if hg is None or not dn
            else hg >= GOALS["pick_rate_over_dexnet"] * dn,
            "first_object_agreement": result["first_object_agreement"]["agreement"]
            >= GOALS["first_object_agreement"],
            "beats_raw_pixels_and_pca_at_30": all(beats.values()) if beats else None}
