"""Recognition under appearance shift: the shipped classifier, lighting-invariant features, the
model file's record, and the recognition bench's scoring."""

import json

import numpy as np
import pytest
import torch

from executive.cli import main
from executive.experiments.recognition import (
    CONDITIONS,
    EVAL_SEED_BASE,
    Condition,
    Sample,
    aggregate,
    confusion,
    recognition_bench,
    scene_seeds,
)
from executive.robot.site import CLASSES
from executive.skills.classify import (
    CLASSIFIER_PATH,
    FEATURE_VERSION,
    FEATURES,
    FEATURES_V1,
    AppearanceClassifier,
    ModelFileError,
    build_network,
    features,
    features_v1,
    floor_colour,
)
from executive.skills.perception import Detection
from executive.training.classifier import SCENE_SEED_STRIDE, fit, jitter_colour
from executive.world.catalogue.objects import MACHINE_SHOP

FLOOR_RGB = (182, 182, 174)


def _frame(colour: tuple[int, int, int], rng: np.random.Generator
           ) -> tuple[np.ndarray, Detection]:
    """Return a 120x160 frame of floor with a shaded object patch, and its detection."""
    rgb = np.empty((120, 160, 3), np.float64)
    rgb[:] = FLOOR_RGB
    rgb += rng.normal(0, 2, rgb.shape)
    mask = np.zeros((120, 160), bool)
    mask[40:80, 50:110] = True
    shade = np.linspace(0.85, 1.0, 60)[None, :, None]
    rgb[40:80, 50:110] = np.asarray(colour) * shade + rng.normal(0, 2, (40, 60, 3))
    xy = np.column_stack([np.repeat(np.linspace(0, 0.12, 60), 40),
                          np.tile(np.linspace(0, 0.08, 40), 60)])
    points = np.column_stack([xy, np.full(len(xy), 0.03)])
    detection = Detection(mask, points, points.mean(axis=0), 0.03, (50, 40, 110, 80))
    return np.clip(rgb, 0, 255).astype(np.uint8), detection


def _lit(rgb: np.ndarray, gain: float, cast: tuple[float, float, float]) -> np.ndarray:
    """Return ``rgb`` as the lighting effect would report it (gain times cast, clipped)."""
    return np.clip(rgb.astype(np.float32) * gain * np.asarray(cast, np.float32), 0,
                   255).astype(np.uint8)


@pytest.mark.parametrize("colour", [(120, 88, 52), (40, 40, 44), (60, 120, 200)])
def test_features_hold_under_a_change_of_gain_and_cast_of_the_whole_frame(colour):
    rgb, detection = _frame(colour, np.random.default_rng(0))
    before, before_v1 = features(detection, rgb), features_v1(detection, rgb)
    raw_change = 0.0
    for gain, cast in ((0.7, (1.0, 1.0, 1.0)), (1.25, (1.0, 1.0, 1.0)),
                       (0.9, (1.05, 1.0, 0.95))):
        lit = _lit(rgb, gain, cast)
        assert np.abs(features(detection, lit) - before).max() < 0.04, (gain, cast)
        raw_change = max(raw_change, np.abs(features_v1(detection, lit) - before_v1).max())
    # The raw-colour features of the first models do not hold: the test can tell.
    assert raw_change > 0.1


def test_the_floor_colour_is_read_from_a_ring_around_the_object_not_the_whole_frame():
    rgb, detection = _frame((60, 120, 200), np.random.default_rng(1))
    rgb[:, :20] = (250, 20, 20)  # something else, far from the object
    assert floor_colour(detection, rgb) == pytest.approx(FLOOR_RGB, abs=3)


def test_the_shipped_classifier_loads_with_its_record_and_labels_a_detection():
    classifier = AppearanceClassifier.load()
    assert classifier.feature_version == FEATURE_VERSION
    assert classifier.classes == CLASSES
    assert classifier.info["command"].startswith("executive train classifier --scenes")
    assert classifier.info["held_out_accuracy"] > 0.95
    rgb, detection = _frame((60, 120, 200), np.random.default_rng(2))
    labelled = classifier.label(detection, rgb)
    assert labelled.label in CLASSES
    assert len(labelled.posterior) == len(CLASSES)
    assert sum(labelled.posterior) == pytest.approx(1.0, abs=1e-4)
    assert labelled.confidence == pytest.approx(max(labelled.posterior), abs=1e-6)
    assert CLASSIFIER_PATH.stat().st_size < 2_000_000


def test_a_model_file_of_the_first_format_loads_as_feature_set_one(tmp_path):
    network = build_network(len(CLASSES), FEATURES_V1)
    path = tmp_path / "old.pt"
    torch.save({"state": network.state_dict(), "mean": [0.0] * FEATURES_V1,
                "scale": [1.0] * FEATURES_V1, "classes": list(CLASSES)}, path)
    old = AppearanceClassifier.load(path)
    assert (old.feature_version, old.info) == (1, {})
    rgb, detection = _frame((120, 88, 52), np.random.default_rng(3))
    assert old.label(detection, rgb).label in CLASSES


def test_a_model_file_of_an_unknown_feature_set_is_refused_naming_the_file(tmp_path):
    network = build_network(len(CLASSES), FEATURES)
    path = tmp_path / "future.pt"
    torch.save({"state": network.state_dict(), "mean": [0.0] * FEATURES,
                "scale": [1.0] * FEATURES, "classes": list(CLASSES), "features": 99}, path)
    with pytest.raises(ModelFileError, match="future.pt: .*feature set 99"):
        AppearanceClassifier.load(path)


def test_fitting_the_same_data_with_the_same_seed_gives_the_same_model_file(tmp_path):
    rng = np.random.default_rng(0)
    y = rng.integers(0, len(CLASSES), 300)
    x = (rng.normal(0, 1, (300, FEATURES)) + y[:, None]).astype(np.float32)
    paths = [tmp_path / "a" / "model.pt", tmp_path / "b" / "model.pt"]  # torch.save writes
    for path in paths:                                                  # the name in the file
        model = fit(x, y, seed=3, epochs=30)
        model.info = {"command": "executive train classifier --scenes 2 --seed 3"}
        model.save(path)
    assert paths[0].read_bytes() == paths[1].read_bytes()
    again = AppearanceClassifier.load(paths[0])
    assert again.info == {"command": "executive train classifier --scenes 2 --seed 3"}


def test_colour_jitter_keeps_an_object_its_class_and_near_its_catalogue_colour():
    rng = np.random.default_rng(0)
    for spec in MACHINE_SHOP:
        jittered = jitter_colour(spec, rng)
        assert (jittered.id, jittered.cls, jittered.parts) == (spec.id, spec.cls, spec.parts)
        assert np.allclose(jittered.rgba[:3], spec.rgba[:3], rtol=0.07, atol=1e-9)


def test_the_bench_scenes_are_seeds_no_training_run_uses():
    seeds = scene_seeds(1000, 0)
    assert seeds[0] == EVAL_SEED_BASE > 99 * SCENE_SEED_STRIDE + 9_999
    assert len(set(seeds) | set(scene_seeds(1000, 1))) == 2000
    with pytest.raises(ValueError, match="scenes must be 1 to 1000"):
        scene_seeds(1001, 0)


def _samples() -> list[Sample]:
    def s(cond, view, truth, predicted, model="m"):
        return Sample(cond, model, view, truth, predicted)

    return [s("hsr", "survey", "tool", "tool"), s("hsr", "survey", "tube", "tube"),
            s("hsr", "survey", "scrap", "tube"), s("hsr", "close", "scrap", "scrap"),
            s("hsr", "close", "box", "scrap"), s("hsr", "survey", "tool", "tool", "other"),
            s("dim", "survey", "box", "box")]


def test_aggregation_counts_accuracy_per_view_and_the_confusion_per_condition_and_model():
    conditions = [Condition("hsr", goal=0.99), Condition("dim", {"gain": 0.5})]
    result = aggregate(_samples(), conditions, ["m", "other"])
    mine = result["hsr"]["classifiers"]["m"]
    assert mine["detections"] == 5
    assert mine["accuracy"] == pytest.approx(3 / 5)
    assert mine["survey_accuracy"] == pytest.approx(2 / 3)
    assert mine["close_accuracy"] == pytest.approx(1 / 2)
    assert mine["meets_goal"] is False
    assert mine["confusion"] == [[1, 0, 0, 0, 0], [0, 1, 0, 0, 0], [0, 0, 0, 0, 1],
                                 [0, 0, 0, 0, 0], [0, 1, 0, 0, 1]]
    assert sorted(mine["wrong"]) == [[0, "close", "box", "scrap"],
                                     [0, "survey", "scrap", "tube"]]
    assert result["hsr"]["classifiers"]["other"]["accuracy"] == 1.0
    assert result["hsr"]["classifiers"]["other"]["meets_goal"] is True
    dim = result["dim"]
    assert dim["lighting"] == {"gain": 0.5}
    assert dim["classifiers"]["m"]["confusion"][2][2] == 1
    assert dim["classifiers"]["other"] == {
        "detections": 0, "accuracy": None, "survey_accuracy": None, "close_accuracy": None,
        "meets_goal": False, "confusion": [[0] * 5 for _ in range(5)], "wrong": []}


def test_a_confusion_of_a_class_not_in_the_list_is_refused():
    with pytest.raises(ValueError, match="'bolt'"):
        confusion([Sample("hsr", "m", "survey", "bolt", "tool")])


def test_the_packaged_conditions_include_hsr_workshop_and_lighting_beyond_training():
    names = {c.name: c for c in CONDITIONS}
    assert names["hsr"].goal == names["workshop"].goal == 0.99
    gains = [c.lighting["gain"] for c in CONDITIONS if c.lighting]
    assert min(gains) < 0.6 and max(gains) > 1.4
    for condition in CONDITIONS:
        assert condition.make_reality() is not None


def test_one_scene_of_the_bench_scores_survey_and_close_detections_of_the_shipped_model():
    result = recognition_bench([("shipped", CLASSIFIER_PATH)], scenes=1, seed=0,
                               conditions=[CONDITIONS[0]], close_views=2)
    row = result["conditions"]["hsr"]["classifiers"]["shipped"]
    assert row["detections"] >= 6
    assert row["close_accuracy"] is not None and row["survey_accuracy"] is not None
    assert sum(map(sum, row["confusion"])) == row["detections"]
    assert row["accuracy"] >= 0.8
    about = result["classifiers"]["shipped"]
    assert about["overlaps_training"] is False
    assert 0 < about["label_ms_p50"] < 50.0  # ~2-3 ms on an idle core; the bench reports it


def test_bench_recognition_prints_json_and_refuses_an_unknown_condition(capsys):
    assert main(["bench", "recognition", "--conditions", "hsr,moonlight"]) == 2
    assert "unknown moonlight" in capsys.readouterr().err
    assert main(["bench", "recognition", "--scenes", "1", "--conditions", "workshop",
                 "--close-views", "1", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["scene_seeds"] == [EVAL_SEED_BASE, EVAL_SEED_BASE]
    assert list(result["conditions"]) == ["workshop"]
