"""The data side of human-guided grasp selection: the preference tools, the scripted operator,
the grasp crop and the crop dataset."""

import math

import numpy as np
import pytest

from executive.skills.preference import grasp_crop
from executive.skills.preference.crops import DEPTH_SCALE_M, crop_width_px, rotate_crop
from executive.training.preference_data import generate_crops, load_crops
from executive.world.catalogue.objects import PREFERENCE, by_id
from executive.world.catalogue.preference import (
    FAMILIES,
    family_of,
    handle_of,
    preference_variant,
)
from executive.world.oracle.heap import look_at
from executive.world.oracle.scripted_operator import (
    MIN_GOOD_SCORE,
    ObjectPose,
    ScriptedOperator,
    ToolScene,
)
from executive.world.reality import Reality

PAYLOAD_KG = 1.2
THROW_M = 0.135

# -- the tool set ----------------------------------------------------------------------------


def test_the_set_has_one_tool_per_family_found_by_id():
    assert [family_of(s) for s in PREFERENCE] == list(FAMILIES)
    assert all(by_id(s.id) is s for s in PREFERENCE)
    assert all(s.cls == "tool" for s in PREFERENCE)


@pytest.mark.parametrize("family", FAMILIES)
def test_tools_are_one_colour_light_and_have_a_graspable_handle(family):
    rng = np.random.default_rng(7)
    for spec in (by_id(f"pref_{family}"), *(preference_variant(family, rng) for _ in range(5))):
        assert 1 <= len(spec.parts) <= 16
        assert spec.mass_kg <= PAYLOAD_KG
        handle = handle_of(spec)
        assert 2 * handle.radius < THROW_M and handle.length_m > 0.08
        lo, hi = spec.bounds()
        for point in (handle.start, handle.end):
            assert all(lo[i] - 1e-9 <= point[i] <= hi[i] + 1e-9 for i in range(3))
        # The handle's free end is the tool's far -x end; its head end meets the head.
        assert handle.end[0] == pytest.approx(lo[0])


def test_handle_and_head_share_their_colour_in_the_render():
    spec = by_id("pref_hammer")
    with ToolScene([spec], [(0.0, 0.0, 0.0)], np.random.default_rng(0)) as scene:
        body = scene.bodies[0]
        pose = scene.pose(body)
        view = scene.rgbd(look_at(np.array([0.0, 0.0, 0.9]), np.zeros(3)), Reality([]))
    on = view.segmentation == body
    colours = view.rgb[on].astype(float)
    # Shading differs between faces, hue does not: every lit pixel is a scale of one colour.
    chroma = colours / np.maximum(colours.sum(axis=1, keepdims=True), 1.0)
    assert on.sum() > 500 and np.ptp(chroma, axis=0).max() < 0.02
    assert abs(pose.yaw) < 1e-3


def test_variants_differ_with_the_seed_and_repeat_with_it():
    a = preference_variant("ladle", np.random.default_rng(1))
    b = preference_variant("ladle", np.random.default_rng(1))
    c = preference_variant("ladle", np.random.default_rng(2))
    assert a == b
    assert a.id != c.id and a.parts != c.parts and a.rgba != c.rgba
    with pytest.raises(ValueError, match="unknown tool family"):
        preference_variant("saw", np.random.default_rng(0))


# -- the scripted operator -------------------------------------------------------------------


def _handle_world(spec, pose):
    h = handle_of(spec)
    start, end = pose.to_world(np.array([h.start, h.end]))
    return start, end, math.atan2(*(end - start)[::-1])


@pytest.mark.parametrize("family", FAMILIES)
def test_operator_judges_handle_head_and_parallel_grasps(family):
    spec = by_id(f"pref_{family}")
    pose = ObjectPose(0.3, -0.2, 0.0, 0.7)
    start, end, heading = _handle_world(spec, pose)
    middle = (start + end) / 2
    across = heading + math.pi / 2
    head = pose.to_world(np.array([[spec.bounds()[1][0] - 0.01, 0.0]]))[0]
    grasps = np.array([[*middle, 0.01, across],          # across the handle's middle
                       [*middle, 0.01, across + math.pi],  # the same, jaws swapped
                       [*head, 0.01, across],            # on the head
                       [*middle, 0.01, heading],         # along the handle
                       [*(start + 0.05 * (end - start)), 0.01, across]])  # near its end
    judged = ScriptedOperator().judge(grasps, spec, pose)
    assert judged.good.tolist() == [True, True, False, False, False]
    assert judged.score[0] == pytest.approx(1.0) and judged.score[1] == pytest.approx(1.0)
    assert judged.score[2] == 0.0 and judged.score[3] == pytest.approx(0.0, abs=1e-12)
    assert 0 < judged.score[4] < 1
    assert np.all(judged.correction[:2] == 0.0)


@pytest.mark.parametrize("family", FAMILIES)
def test_a_correction_moves_a_bad_grasp_onto_the_handle(family):
    spec = by_id(f"pref_{family}")
    pose = ObjectPose(-0.1, 0.4, 0.0, -2.5)
    rng = np.random.default_rng(3)
    operator = ScriptedOperator()
    head = pose.to_world(np.array([[spec.bounds()[1][0] - 0.01, 0.0]]))[0]
    grasps = np.column_stack([np.tile(head, (20, 1)) + rng.normal(0, 0.01, (20, 2)),
                              np.full(20, 0.01), rng.uniform(-math.pi, math.pi, 20)])
    judged = operator.judge(grasps, spec, pose)
    assert not judged.good.any()
    c = judged.correction
    assert np.all((c[:, 2] > -math.pi / 2) & (c[:, 2] <= math.pi / 2))
    moved = grasps + np.column_stack([c[:, :2], np.zeros(20), c[:, 2]])
    after = operator.judge(moved, spec, pose)
    assert after.good.all() and np.all(after.score >= MIN_GOOD_SCORE - 1e-9)
    assert np.allclose(after.correction, 0.0)


def test_first_choice_follows_the_family_order_then_distance():
    operator = ScriptedOperator(family_order=("hammer", "scoop"))
    tools = [(by_id("pref_scoop"), ObjectPose(0.5, 0.0, 0.0, 0.0)),
             (by_id("pref_hammer"), ObjectPose(1.0, 0.0, 0.0, 0.0)),
             (by_id("pref_hammer"), ObjectPose(0.8, 0.1, 0.0, 0.0)),
             (by_id("pref_ladle"), ObjectPose(0.1, 0.0, 0.0, 0.0))]
    assert operator.first_choice(tools) == 2
    assert operator.order(tools) == [2, 1, 0, 3]
    with pytest.raises(ValueError):
        operator.first_choice([])


# -- the crop --------------------------------------------------------------------------------


def _bar_image(angle: float, length_px: float = 160.0, half_width_px: float = 4.0):
    """A 240 x 320 frame with a white bar at ``angle`` through (200, 120), 2 cm above a floor
    1 m away."""
    v, u = np.mgrid[0:240, 0:320].astype(float)
    du, dv = u - 200, v - 120
    along = du * math.cos(angle) + dv * math.sin(angle)
    across = -du * math.sin(angle) + dv * math.cos(angle)
    bar = (np.abs(along) <= length_px / 2) & (np.abs(across) <= half_width_px)
    rgb = np.zeros((240, 320, 3), np.uint8)
    rgb[bar] = 255
    depth = np.where(bar, 0.98, 1.0).astype(np.float32)
    return rgb, depth


def test_the_crop_turns_the_jaw_axis_horizontal():
    angle = 0.6
    rgb, depth = _bar_image(angle)
    # Jaws across the bar: the bar must run down the crop's columns.
    across = grasp_crop(rgb, depth, (200.0, 120.0), angle + math.pi / 2, 100.0)
    assert across.shape == (4, 100, 100) and across.dtype == np.float32
    assert across[0, 10:90, 49:51].mean() > 0.95 and across[0, 49:51, 10:40].mean() < 0.05
    # Jaws along the bar: it runs along the rows.
    along = grasp_crop(rgb, depth, (200.0, 120.0), angle, 100.0)
    assert along[0, 49:51, 10:90].mean() > 0.95 and along[0, 10:40, 49:51].mean() < 0.05
    # Depth is relative to the bar's top under the centre, over DEPTH_SCALE_M.
    assert along[3, 50, 50] == pytest.approx(0.0, abs=1e-6)
    assert along[3, 5, 50] == pytest.approx(0.02 / DEPTH_SCALE_M, abs=1e-4)
    # A quarter turn of the crop gives the other crop.
    assert np.allclose(rotate_crop(along, 1)[0, 10:90, 49:51], 1.0, atol=0.05)
    assert rotate_crop(along, 4).tolist() == along.tolist()


def test_the_crop_pads_at_the_border_and_refuses_bad_input():
    rgb, depth = _bar_image(0.0)
    crop = grasp_crop(rgb, depth, (1.0, 1.0), 0.3, 150.0)
    assert crop.shape == (4, 100, 100) and np.isfinite(crop).all()
    assert crop_width_px(537.49, 0.95, 0.20) == pytest.approx(113.16, abs=0.01)
    with pytest.raises(ValueError):
        grasp_crop(rgb.astype(np.float32), depth, (10.0, 10.0), 0.0, 100.0)
    with pytest.raises(ValueError):
        grasp_crop(rgb, np.zeros_like(depth), (10.0, 10.0), 0.0, 100.0)
    with pytest.raises(ValueError):
        crop_width_px(537.49, 0.0)


# -- the dataset -----------------------------------------------------------------------------


def test_a_tiny_dataset_has_the_documented_arrays_and_repeats_with_its_seed(tmp_path):
    out = tmp_path / "crops.npz"
    data = generate_crops(2, 4, uniform_per_object=6, progress=None, out=out)
    n = len(data["good"])
    assert n > 0
    shapes = {"crops": ((n, 4, 100, 100), np.float16), "scene": ((n,), np.int64),
              "grasp_px": ((n, 3), np.float32), "grasp_world": ((n, 4), np.float32),
              "good": ((n,), np.bool_), "score": ((n,), np.float32),
              "correction": ((n, 3), np.float32), "rank": ((n,), np.int16)}
    for key, (shape, dtype) in shapes.items():
        assert data[key].shape == shape and data[key].dtype == dtype, key
    assert data["object"].shape == data["family"].shape == (n,)
    assert data["object"].dtype.kind == data["family"].dtype.kind == "U"
    assert set(data["family"]) <= set(FAMILIES)
    assert np.all((data["score"] >= 0) & (data["score"] <= 1))
    assert np.all(data["score"][data["good"]] >= MIN_GOOD_SCORE - 1e-6)
    assert np.all(data["correction"][data["good"]] == 0)
    assert np.all(np.abs(data["crops"][:, 3]) <= 1) and np.all(data["crops"][:, :3] >= 0)
    assert set(np.unique(data["scene"])) <= {400_000, 400_001}
    again = load_crops(out)
    assert again.keys() == data.keys()
    repeat = generate_crops(2, 4, uniform_per_object=6, progress=None)
    for key in data:
        assert np.array_equal(repeat[key], again[key]), key
