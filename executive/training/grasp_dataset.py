"""Labelled grasp data for the GQ-CNN, one seeded heap per task.

Each task drops 3-10 objects from 15 cm, renders ``views`` depth images from random cameras
(the policy's elevation range, 0.75-1.25 m away, Xtion intrinsics and the ``hsr`` reality's
depth noise), samples grasps with the policy's sampler and labels each by its robust success
rate on the true geometry (``world.oracle.grasp_truth``). Grasps are sampled near objects, as the
planner samples inside a detection's mask. A grasp becomes its 32 x 32 crop, its depth
and its label. Tasks are independent: ``generate`` maps them over a process pool or a Ray
cluster and writes one ``.npz`` shard per scene.
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from ..pool import map_tasks
from ..robot.camera import XTION
from ..skills.grasping.depth_frame import DepthFrame, fill_holes, image_grasps, sampling_region
from ..skills.grasping.gqcnn import crops
from ..skills.grasping.policies import PolicySpec
from ..skills.stages.grasp import FLOOR_GRASP_TCP_M
from ..world.oracle.grasp_truth import robust_quality
from ..world.oracle.heap import Heap, camera_pose, heap_objects
from ..world.reality import load_reality, reality_path


@dataclass(frozen=True)
class SceneTask:
    """One heap: its seed, the policy whose data it makes, where its shard goes."""

    seed: int
    policy: PolicySpec
    out: str


def scene_grasps(task: SceneTask) -> dict:
    """Generate, label and write one scene's grasps; return its counts and timing."""
    start = time.perf_counter()
    cfg = task.policy.data
    rng = np.random.default_rng(task.seed)
    reality = load_reality(reality_path("hsr"))
    reality.reset(task.seed)
    sampler = task.policy.sampler()
    rows = {"crops": [], "depth": [], "label": [], "grasp": [], "image": [], "view": []}
    with Heap(heap_objects(int(rng.integers(cfg.objects[0], cfg.objects[1] + 1)), rng),
              rng) as heap:
        com = {b: heap.position(b) for b in heap.bodies}
        mass = {b: heap.mass(b) for b in heap.bodies}
        for view in range(cfg.views):
            T = camera_pose(rng, cfg.elevation_deg, cfg.distance_m)
            depth, on_object = heap.view(T, reality)
            frame = DepthFrame(fill_holes(depth), XTION, T)
            grasps = sampler.sample(frame, cfg.grasps_per_view, rng, sampling_region(on_object))
            if not grasps:
                continue
            array = np.array([[g.x, g.y, g.z, g.theta] for g in grasps])
            labels = robust_quality(heap, array, com, mass, rng, cfg.perturb_m,
                                    cfg.perturbations, floor_grasp_tcp_m=FLOOR_GRASP_TCP_M)
            image = image_grasps(frame, grasps)
            rows["crops"].append(crops(frame.depth_m, image).astype(np.float16))
            rows["depth"].append(image[:, 3].astype(np.float32))
            rows["label"].append(labels.astype(np.float32))
            rows["grasp"].append(array.astype(np.float32))
            rows["image"].append(image.astype(np.float32))
            rows["view"].append(np.full(len(grasps), view, np.int16))
    data = {k: np.concatenate(v) if v else np.zeros((0,)) for k, v in rows.items()}
    path = Path(task.out) / f"scene_{task.seed:06d}.npz"
    np.savez_compressed(path, **data)
    labels = data["label"]
    return {"seed": task.seed, "grasps": int(len(labels)),
            "positive": int(np.sum(labels >= 0.5)), "seconds": time.perf_counter() - start}


def generate(policy: PolicySpec, scenes: int, out: Path, seed: int = 0, workers: int = 1,
             ray_address: str | None = None, views: int | None = None,
             grasps_per_view: int | None = None) -> dict:
    """Write ``scenes`` shards of ``policy``'s data under ``out`` and a ``dataset.json``
    describing them; return that description (grasps, positives, labelled grasps a second per
    core). Raises ValueError for a policy without training data."""
    if policy.data is None:
        raise ValueError(f"policy '{policy.name}' learns nothing: it has no training data")
    if views is not None:
        policy = policy.with_data(views=views)
    if grasps_per_view is not None:
        policy = policy.with_data(grasps_per_view=grasps_per_view)
    config = policy.data
    out.mkdir(parents=True, exist_ok=True)
    tasks = [SceneTask(seed * 100_000 + n, policy, str(out)) for n in range(scenes)]
    start = time.perf_counter()
    results = map_tasks(scene_grasps, tasks, workers, progress=f"{policy.name} scenes",
                        ray_address=ray_address)
    wall = time.perf_counter() - start
    grasps = sum(r["grasps"] for r in results)
    busy = sum(r["seconds"] for r in results)
    summary = {"policy": policy.name, "config": asdict(config), "scenes": scenes, "seed": seed,
               "grasps": grasps, "positive": sum(r["positive"] for r in results),
               "wall_s": wall, "grasps_per_s_per_core": grasps / max(busy, 1e-9),
               "shards": sorted(f"scene_{t.seed:06d}.npz" for t in tasks)}
    (out / "dataset.json").write_text(json.dumps(summary, indent=2))
    return summary


def load(directory: Path) -> dict[str, np.ndarray]:
    """Return every shard under ``directory`` joined: crops, depth, label, grasp, image, and
    the scene seed of each row. Raises FileNotFoundError when there is none."""
    shards = sorted(directory.glob("scene_*.npz"))
    if not shards:
        raise FileNotFoundError(f"{directory}: no scene_*.npz shards (make them with "
                                "`executive grasp dataset`)")
    parts: dict[str, list[np.ndarray]] = {}
    for shard in shards:
        with np.load(shard) as data:
            if len(data["label"]) == 0:
                continue
            for key in ("crops", "depth", "label", "grasp", "image"):
                parts.setdefault(key, []).append(data[key])
            seed = int(shard.stem.split("_")[1])
            parts.setdefault("scene", []).append(np.full(len(data["label"]), seed))
    return {k: np.concatenate(v) for k, v in parts.items()}
