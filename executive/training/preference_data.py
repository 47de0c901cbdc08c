"""Grasp crops of preference tools, labelled by the scripted operator, one seeded scene per task.

Each scene sets one to three preference tools (``world.catalogue.preference``) down on a bare
floor at random, non-overlapping poses. For each tool a camera looks down at it from 0.85-1.05 m,
0-15 degrees from vertical (the HSR's head camera sees the floor from ~0.95 m, 14 degrees), and
renders an RGB-D frame with the ``hsr`` reality's sensor effects. Dex-Net MM's cross-entropy
policy plans on the frame inside the tool's mask (grown, as the planner samples around a
detection) and proposes its ranked grasps (up to ten, near-duplicates dropped); its height-offset
sampler adds ``uniform_per_object`` uniformly drawn antipodal grasps from the same mask, each
scored by the same GQ-CNN. Dex-Net MM's own picks crowd the head's firm edges, so the uniform
ones are what puts a fair share of grasps on the handle. Every grasp becomes its crop
(``skills.preference.crops``, 0.20 m wide at the grasp's depth) and the scripted operator's
verdict (``world.oracle.scripted_operator``): good, score and correction.

The arrays (N rows, one a grasp):

* ``crops`` (N, 4, 100, 100) float16: R, G, B in [0, 1], relative depth in [-1, 1];
* ``scene`` (N,) int64 world seed; ``instance`` (N,) int16 the tool's index in its scene;
  ``object`` (N,) str tool id; ``family`` (N,) str;
* ``grasp_px`` (N, 3) float32: u, v, jaw axis angle in the image (radians);
* ``grasp_world`` (N, 4) float32: x, y, z, jaw axis heading on the floor (radians);
* ``rank`` (N,) int16: the grasp's place in Dex-Net MM's ranking (0 best), -1 for a uniform
  grasp; ``quality`` (N,) float32: its GQ-CNN quality;
* ``good`` (N,) bool, ``score`` (N,) float32, ``correction`` (N, 3) float32 (dx, dy, dtheta,
  world frame): the scripted operator's labels;
* ``object_pose`` (N, 4) float32: the tool's true x, y, z, yaw (ground truth, for scoring only).

Scenes are independent and seeded: the same arguments give the same arrays, bit for bit.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..pool import map_tasks
from ..robot.camera import XTION
from ..skills.grasping.depth_frame import DepthFrame, fill_holes, image_grasps, sampling_region
from ..skills.grasping.dexnet import DexNetPlanner
from ..skills.grasping.policies import policy_named
from ..skills.preference.crops import CROP_SIZE, CROP_WIDTH_M, crop_width_px, grasp_crops
from ..world.catalogue.preference import FAMILIES, family_of, preference_variant
from ..world.catalogue.shapes import ObjectSpec
from ..world.oracle.heap import look_at
from ..world.oracle.scripted_operator import ScriptedOperator, ToolScene
from ..world.reality import load_reality, reality_path

SCENE_SEED_STRIDE = 100_000
"""Scene n of seed s is world seed s * SCENE_SEED_STRIDE + n."""
TOOLS_PER_SCENE = (1, 3)
PLACEMENT_HALF_M = 0.25
"""Tools are placed with their centres in a square of this half-side about the origin."""
PLACEMENT_GAP_M = 0.01
CAMERA_DISTANCE_M = (0.85, 1.05)
CAMERA_ELEVATION_DEG = (0.0, 15.0)
CAMERA_TARGET_JITTER_M = 0.02
MAX_TILT_DEG = 10.0
"""A tool that settles leaning more than this (on another) is left out of the data."""
MIN_MASK_PX = 50
UNIFORM_PER_OBJECT = 30
KEYS = ("crops", "scene", "instance", "object", "family", "grasp_px", "grasp_world", "rank",
        "quality", "good", "score", "correction", "object_pose")


@dataclass(frozen=True)
class CropTask:
    """One scene: its world seed and how its tools are drawn."""

    seed: int
    families: tuple[str, ...]
    variants_per_family: int | None
    variant_seed: int
    uniform_per_object: int


def tool_variant(family: str, variant: int, variant_seed: int = 0) -> ObjectSpec:
    """Return variant number ``variant`` of ``family`` in the pool of ``variant_seed``: the
    same three numbers give the same tool. Raises ValueError for an unknown family."""
    if family not in FAMILIES:
        raise ValueError(f"unknown tool family {family!r}; expected one of {FAMILIES}")
    rng = np.random.default_rng([variant_seed, FAMILIES.index(family), variant])
    return preference_variant(family, rng)


def draw_tools(task: CropTask, rng: np.random.Generator) -> list[ObjectSpec]:
    """Return the tools of one scene: one to three, each of a family drawn from the task's,
    either a fresh variant (no pool) or one of the pool's ``variants_per_family``."""
    tools = []
    for _ in range(int(rng.integers(TOOLS_PER_SCENE[0], TOOLS_PER_SCENE[1] + 1))):
        family = task.families[int(rng.integers(len(task.families)))]
        if task.variants_per_family is None:
            tools.append(preference_variant(family, rng))
        else:
            variant = int(rng.integers(task.variants_per_family))
            tools.append(tool_variant(family, variant, task.variant_seed))
    return tools


def _footprint(spec: ObjectSpec, x: float, y: float, yaw: float) -> np.ndarray:
    """Return the four floor corners (4, 2) of a tool's plan bounding box at (x, y, yaw)."""
    lo, hi = spec.bounds()
    corners = np.array([[lo[0], lo[1]], [hi[0], lo[1]], [hi[0], hi[1]], [lo[0], hi[1]]])
    c, s = math.cos(yaw), math.sin(yaw)
    return corners @ np.array([[c, s], [-s, c]]) + (x, y)


def _apart(a: np.ndarray, b: np.ndarray, gap: float) -> bool:
    """Return True when two convex floor polygons are at least ``gap`` apart along some
    edge normal of either (separating axes)."""
    for poly in (a, b):
        edges = np.roll(poly, -1, axis=0) - poly
        for normal in np.column_stack([-edges[:, 1], edges[:, 0]]):
            normal = normal / np.linalg.norm(normal)
            pa, pb = a @ normal, b @ normal
            if pa.min() - pb.max() >= gap or pb.min() - pa.max() >= gap:
                return True
    return False


def place_tools(specs: Sequence[ObjectSpec], rng: np.random.Generator,
                tries: int = 50) -> tuple[list[ObjectSpec], list[tuple[float, float, float]]]:
    """Return the tools that found room and their floor poses (x, y, yaw): uniform in the
    placement square, any yaw, footprints PLACEMENT_GAP_M apart; a tool that finds no room in
    ``tries`` draws is left out."""
    kept: list[ObjectSpec] = []
    poses: list[tuple[float, float, float]] = []
    prints: list[np.ndarray] = []
    for spec in specs:
        for _ in range(tries):
            x, y = rng.uniform(-PLACEMENT_HALF_M, PLACEMENT_HALF_M, 2)
            yaw = float(rng.uniform(-math.pi, math.pi))
            footprint = _footprint(spec, x, y, yaw)
            if all(_apart(footprint, other, PLACEMENT_GAP_M) for other in prints):
                kept.append(spec)
                poses.append((float(x), float(y), yaw))
                prints.append(footprint)
                break
    return kept, poses


def camera_over(rng: np.random.Generator, target_xy: Sequence[float]) -> np.ndarray:
    """Return T_world_camera of a camera looking down at ``target_xy`` (jittered), from
    CAMERA_DISTANCE_M away and CAMERA_ELEVATION_DEG from vertical, from any side."""
    elevation = math.radians(rng.uniform(*CAMERA_ELEVATION_DEG))
    azimuth = rng.uniform(-math.pi, math.pi)
    distance = rng.uniform(*CAMERA_DISTANCE_M)
    target = np.array([*np.add(target_xy, rng.uniform(-1, 1, 2) * CAMERA_TARGET_JITTER_M), 0.0])
    eye = target + distance * np.array([math.sin(elevation) * math.cos(azimuth),
                                        math.sin(elevation) * math.sin(azimuth),
                                        math.cos(elevation)])
    return look_at(eye, target)


def scene_crops(task: CropTask) -> dict[str, np.ndarray]:
    """Return one scene's rows (the module's arrays; crops still float32) and, under
    ``seconds``, how long it took. A tool that settles tilted, is hardly seen or offers no
    antipodal grasp adds no rows."""
    start = time.perf_counter()
    rng = np.random.default_rng(task.seed)
    reality = load_reality(reality_path("hsr"))
    reality.reset(task.seed)
    spec = policy_named("dexnet_mm")
    assert spec.sampler is not None
    planner = DexNetPlanner(spec.name, spec.sampler(), spec.model_path)
    operator = ScriptedOperator()
    rows: dict[str, list[np.ndarray]] = {k: [] for k in KEYS}
    tools, placements = place_tools(draw_tools(task, rng), rng)
    with ToolScene(tools, placements, rng) as scene:
        for instance, body in enumerate(scene.bodies):
            tool = scene.spec_of[body]
            pose = scene.pose(body)
            if scene.tilt_deg(body) > MAX_TILT_DEG:
                continue
            T = camera_over(rng, (pose.x, pose.y))
            view = scene.rgbd(T, reality)
            mask = view.segmentation == body
            if mask.sum() < MIN_MASK_PX:
                continue
            frame = DepthFrame(fill_holes(view.depth_m), XTION, T)
            region = sampling_region(mask)
            ranked = planner.policy.plan(frame, rng, region, mask)
            sampler = planner.policy.sampler
            uniform = sampler.sample(frame, task.uniform_per_object, rng, region, mask) \
                if task.uniform_per_object > 0 else []
            grasps = ranked.grasps + uniform
            if not grasps:
                continue
            quality = np.concatenate([ranked.quality, planner.policy.score(frame, uniform,
                                                                           region)])
            rank = np.concatenate([np.arange(len(ranked.grasps)), np.full(len(uniform), -1)])
            image = image_grasps(frame, grasps)
            u, v = image[:, 0], image[:, 1]
            inside = (u >= 0) & (u < XTION.width) & (v >= 0) & (v < XTION.height) \
                & (image[:, 3] > 0)
            if not inside.any():
                continue
            image = image[inside]
            world = np.array([[g.x, g.y, g.z, g.theta] for g in grasps])[inside]
            widths = [crop_width_px(XTION.fx, d, CROP_WIDTH_M) for d in image[:, 3]]
            judged = operator.judge(world, tool, pose)
            n = len(world)
            rows["crops"].append(grasp_crops(view.rgb, frame.depth_m, image[:, :3], widths,
                                             CROP_SIZE))
            rows["scene"].append(np.full(n, task.seed, np.int64))
            rows["instance"].append(np.full(n, instance, np.int16))
            rows["object"].append(np.full(n, tool.id))
            rows["family"].append(np.full(n, family_of(tool)))
            rows["grasp_px"].append(image[:, :3].astype(np.float32))
            rows["grasp_world"].append(world.astype(np.float32))
            rows["rank"].append(rank[inside].astype(np.int16))
            rows["quality"].append(quality[inside].astype(np.float32))
            rows["good"].append(judged.good)
            rows["score"].append(judged.score.astype(np.float32))
            rows["correction"].append(judged.correction.astype(np.float32))
            rows["object_pose"].append(np.tile(np.array([pose.x, pose.y, pose.z, pose.yaw],
                                                        np.float32), (n, 1)))
    data = _joined(rows, np.float32)
    data["seconds"] = np.array(time.perf_counter() - start)
    return data


def _empty(key: str, crop_dtype: type) -> np.ndarray:
    shapes = {"crops": (0, 4, CROP_SIZE, CROP_SIZE), "grasp_px": (0, 3),
              "grasp_world": (0, 4), "correction": (0, 3), "object_pose": (0, 4)}
    dtypes = {"crops": crop_dtype, "scene": np.int64, "instance": np.int16, "object": "<U1",
              "family": "<U1", "rank": np.int16, "good": bool}
    return np.zeros(shapes.get(key, (0,)), dtypes.get(key, np.float32))


def _joined(rows: dict[str, list[np.ndarray]], crop_dtype: type) -> dict[str, np.ndarray]:
    return {k: np.concatenate(rows[k]) if rows[k] else _empty(k, crop_dtype) for k in KEYS}


def generate_crops(n_scenes: int, seed: int, families: Sequence[str] | None = None,
                   variants_per_family: int | None = None, variant_seed: int = 0,
                   uniform_per_object: int = UNIFORM_PER_OBJECT, workers: int = 1,
                   progress: str | None = "preference scenes",
                   out: Path | None = None) -> dict[str, np.ndarray]:
    """Return the crop dataset of ``n_scenes`` scenes of ``seed`` (the module's arrays, crops
    as float16), and write it to ``out`` (an uncompressed ``.npz``) when given.

    ``families`` limits the tools to some of ``FAMILIES`` (default: all). Without
    ``variants_per_family`` every tool is a fresh variant drawn from its scene's seed; with it,
    each tool is one of that many variants per family from the pool of ``variant_seed``
    (``tool_variant``), so that a benchmark can hold out a pool. ``workers`` processes map the
    scenes; ``progress`` names a progress bar (None: none). Raises ValueError for an unknown
    family, fewer than one scene or a negative uniform count.
    """
    chosen = tuple(families) if families is not None else FAMILIES
    unknown = [f for f in chosen if f not in FAMILIES]
    if unknown or not chosen:
        raise ValueError(f"unknown tool families {unknown}; expected some of {FAMILIES}")
    if n_scenes < 1 or uniform_per_object < 0:
        raise ValueError("n_scenes must be at least 1 and uniform_per_object non-negative")
    tasks = [CropTask(seed * SCENE_SEED_STRIDE + n, chosen, variants_per_family, variant_seed,
                      uniform_per_object) for n in range(n_scenes)]
    results = map_tasks(scene_crops, tasks, workers, progress=progress)
    rows = {k: [r[k] for r in results if len(r[k])] for k in KEYS}
    rows["crops"] = [c.astype(np.float16) for c in rows["crops"]]
    data = _joined(rows, np.float16)
    if out is not None:
        out.parent.mkdir(parents=True, exist_ok=True)
        np.savez(out, **data)
    return data


def load_crops(path: Path) -> dict[str, np.ndarray]:
    """Return the arrays of a crop dataset written by ``generate_crops``. Raises
    FileNotFoundError for a missing file and ValueError for one that lacks an array."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"{path}: no crop dataset (make one with generate_crops)")
    with np.load(path, allow_pickle=False) as stored:
        missing = [k for k in KEYS if k not in stored.files]
        if missing:
            raise ValueError(f"{path}: not a crop dataset, it lacks {missing}")
        return {k: stored[k] for k in KEYS}


def crop_summary(data: dict[str, np.ndarray]) -> dict:
    """Return a dataset's counts: crops, scenes, tools, and the share of grasps the operator
    calls good overall, among Dex-Net MM's ranked ones, among the uniform ones, and by family."""
    good, ranked = data["good"], data["rank"] >= 0

    def share(mask: np.ndarray) -> float | None:
        return float(good[mask].mean()) if mask.any() else None

    tools = {(int(s), int(i)) for s, i in zip(data["scene"], data["instance"], strict=True)}
    return {"crops": int(len(good)), "scenes": int(len(np.unique(data["scene"]))),
            "tools": len(tools), "good_share": share(np.ones(len(good), bool)),
            "good_share_dexnet": share(ranked), "good_share_uniform": share(~ranked),
            "good_share_by_family": {str(f): share(data["family"] == f)
                                     for f in np.unique(data["family"])},
            "score_mean_good": float(data["score"][good].mean()) if good.any() else None}
