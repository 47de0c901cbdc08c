"""``executive grasp ...``: make grasp data, train the GQ-CNN, plan on a recorded frame."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from rich.console import Console
from rich.table import Table

from ..configfile import output_file_problem, output_folder_problem, positive_int, seed
from ..skills.grasping.policies import LEARNED_POLICIES, POLICIES

EXIT_BAD_INPUT = 2


def bad_input(err: Exception) -> int:
    """Print what is wrong with a recorded frame (every problem of a ``FrameError``) or a
    model file; return EXIT_BAD_INPUT."""
    for problem in getattr(err, "problems", None) or [f"error: {err}"]:
        print(problem, file=sys.stderr)
    return EXIT_BAD_INPUT


def cmd_dataset(args: argparse.Namespace) -> int:
    """Generate labelled grasps; print the dataset's description."""
    from ..pool import RayMissing
    from ..training.grasp_dataset import generate

    problem = output_folder_problem(args.out)
    if problem:
        print(f"error: --out: {problem}", file=sys.stderr)
        return EXIT_BAD_INPUT
    try:
        summary = generate(POLICIES[args.policy], args.scenes, Path(args.out), seed=args.seed,
                           workers=args.workers, ray_address=args.ray, views=args.views,
                           grasps_per_view=args.grasps_per_view)
    except RayMissing as err:
        print(f"error: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    summary.pop("shards")
    print(json.dumps(summary, indent=2))
    return 0


def cmd_train(args: argparse.Namespace) -> int:
    """Fit the GQ-CNN on a dataset and write it; print its held-out figures."""
    from ..training.gqcnn import train_gqcnn

    policy = POLICIES[args.policy]
    problem = output_file_problem(args.out) if args.out else None
    if problem:
        print(f"error: --out: {problem}", file=sys.stderr)
        return EXIT_BAD_INPUT
    try:
        model = train_gqcnn(Path(args.data), policy, epochs=args.epochs, seed=args.seed)
    except FileNotFoundError as err:
        print(f"error: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    out = Path(args.out) if args.out else policy.model_path
    data = args.data if not Path(args.data).is_absolute() else "DATA"
    model.info["command"] = (f"executive grasp train --data {data} --policy {args.policy} "
                             f"--epochs {args.epochs} --seed {args.seed}")
    made = model.info.get("data", {})
    model.info["data_command"] = (f"executive grasp dataset --policy {made.get('policy')} "
                                  f"--scenes {made.get('scenes')} --seed {made.get('seed')} "
                                  f"--out {data}")
    model.save(out)
    print(json.dumps({"out": str(out), **model.info}, indent=2))
    return 0


def cmd_agreement(args: argparse.Namespace) -> int:
    """Compare ray-cast labels with physical grasp trials; print the agreement."""
    from ..experiments.label_agreement import label_agreement

    result = label_agreement(args.heaps, args.grasps, args.workers)
    rows = result.pop("rows")
    if args.json:
        print(json.dumps({**result, "rows": rows} if args.rows else result, indent=2))
        return 0
    table = Table(title=f"Ray-cast labels against physical trials, {result['grasps']} grasps "
                  f"on {args.heaps} held-out heaps")
    table.add_column("figure")
    table.add_column("value", justify="right")
    for key in ("physical_success", "agreement", "robust_agreement"):
        table.add_row(key, f"{result[key]:.1%}")
    for key in ("true_positive", "false_positive", "false_negative", "true_negative"):
        table.add_row(key, str(result[key]))
    for key, count in result["confusion"].items():
        table.add_row(key, str(count))
    Console().print(table)
    return 0


IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff")
"""What ``grasp plan --out`` can write the picture as."""


def cmd_plan(args: argparse.Namespace) -> int:
    """Plan a grasp on a recorded frame; print it and the next candidates, draw them.

    Without --mask, plans inside the objects perception finds on the frame's support surface
    (``frame_perception.perceive_frame``), or on the whole frame when it finds none. Returns 0,
    1 when no grasp is found, or EXIT_BAD_INPUT (2) after printing every problem with the files.
    """
    import numpy as np

    from ..skills.classify import ModelFileError
    from ..skills.frame_perception import check_support, perceive_frame
    from ..skills.grasping import NoGrasp
    from ..skills.grasping.depth_frame import sampling_region
    from ..skills.grasping.recorded import FrameError, describe, draw, read_frame

    if args.out and Path(args.out).suffix.lower() not in IMAGE_SUFFIXES:
        print(f"error: --out: '{args.out}' is no image file name: give one ending in "
              f"{', '.join(IMAGE_SUFFIXES)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    try:
        recorded = read_frame(Path(args.depth), args.intrinsics,
                              Path(args.rgb) if args.rgb else None,
                              Path(args.mask) if args.mask else None,
                              Path(args.camera_pose) if args.camera_pose else None)
        planner = POLICIES[args.policy].planner(args.seed,
                                                Path(args.model) if args.model else None)
    except (FrameError, ModelFileError) as err:
        return bad_input(err)
    outline, planned_on = recorded.region, "mask"
    if outline is None:
        try:
            seen = perceive_frame(recorded, None, np.random.default_rng(args.seed))
        except ValueError:  # under three pixels with depth: nothing to segment
            seen = None
        pose_warnings = () if seen is None else seen.pose_warnings
        if seen is not None and seen.detections:
            outline = np.any([d.mask for d in seen.detections], axis=0)
            planned_on = f"{len(seen.detections)} detected objects"
        else:
            planned_on = "the whole frame: perception found no object"
            print("note: perception found no object on the support: planning on the whole "
                  "frame", file=sys.stderr)
    else:
        pose_warnings = tuple(check_support(recorded, np.random.default_rng(args.seed)))
    for warning in pose_warnings:
        print(f"warning: {args.camera_pose}: {warning}", file=sys.stderr)
    region = None if outline is None else sampling_region(outline)
    try:
        candidates = planner.plan_frame(recorded.frame, region, outline=outline)[: args.top]
    except NoGrasp as err:
        print(f"no grasp: {err}", file=sys.stderr)
        return 1
    rows = describe(recorded.frame, candidates)
    if args.out:
        import cv2

        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        if not cv2.imwrite(args.out, draw(recorded.picture, recorded.frame, candidates)):
            print(f"error: --out: could not write '{args.out}'", file=sys.stderr)
            return EXIT_BAD_INPUT
    if args.json:
        print(json.dumps({"policy": args.policy, "planned_on": planned_on, "chosen": rows[0],
                          "next": rows[1:]}, indent=2))
        return 0
    table = Table(title=f"{args.policy} on {planned_on}: chosen grasp first")
    for column in ("rank", "pixel", "point (m)", "angle (deg)", "depth (m)", "quality"):
        table.add_column(column, justify="right")
    for n, r in enumerate(rows):
        table.add_row(str(n), f"{r['pixel'][0]:.0f}, {r['pixel'][1]:.0f}",
                      ", ".join(f"{v:.3f}" for v in r["point_m"]),
                      f"{r['theta_rad'] * 57.2958:.0f}", f"{r['depth_m']:.3f}",
                      f"{r['quality']:.2f}")
    Console().print(table)
    return 0


def add_grasp_parsers(commands: argparse._SubParsersAction) -> None:
    """Add ``grasp`` and its subcommands to the top-level parser."""
    grasp = commands.add_parser("grasp", help="grasp data, the GQ-CNN and planning on frames")
    verbs = grasp.add_subparsers(dest="verb", required=True)

    dataset = verbs.add_parser("dataset", help="labelled grasps on simulated heaps")
    dataset.add_argument("--policy", default="dexnet_mm", choices=LEARNED_POLICIES)
    dataset.add_argument("--scenes", type=positive_int, default=120)
    dataset.add_argument("--views", type=positive_int, default=None,
                         help="camera poses a scene (10)")
    dataset.add_argument("--grasps-per-view", type=positive_int, default=None, help="(260)")
    dataset.add_argument("--out", required=True)
    dataset.add_argument("--seed", type=seed, default=0)
    dataset.add_argument("--workers", type=positive_int, default=2)
    dataset.add_argument("--ray", metavar="ADDRESS", default=None,
                         help="run on a Ray cluster ('local' starts one here)")
    dataset.set_defaults(handler=cmd_dataset)

    train = verbs.add_parser("train", help="fit the GQ-CNN on a dataset")
    train.add_argument("--data", required=True)
    train.add_argument("--policy", default="dexnet_mm", choices=LEARNED_POLICIES)
    train.add_argument("--epochs", type=positive_int, default=8)
    train.add_argument("--seed", type=seed, default=0)
    train.add_argument("--out", default=None, help="default: the committed model's path")
    train.set_defaults(handler=cmd_train)

    agreement = verbs.add_parser("agreement",
                                 help="ray-cast labels against physical grasp trials")
    agreement.add_argument("--heaps", type=positive_int, default=12)
    agreement.add_argument("--grasps", type=positive_int, default=8, help="grasps tried a heap")
    agreement.add_argument("--workers", type=positive_int, default=2)
    agreement.add_argument("--json", action="store_true")
    agreement.add_argument("--rows", action="store_true", help="with --json: every grasp")
    agreement.set_defaults(handler=cmd_agreement)

    plan = verbs.add_parser("plan", help="plan a grasp on a recorded depth frame")
    plan.add_argument("--depth", required=True, help="depth image in metres (.npy)")
    plan.add_argument("--rgb", default=None)
    plan.add_argument("--mask", default=None,
                      help="object mask (non-zero on the object; default: the objects "
                           "perception finds)")
    plan.add_argument("--intrinsics", required=True, metavar="FX,FY,CX,CY|FILE.intr")
    plan.add_argument("--camera-pose", default=None,
                      help="T_world_camera: 4 x 4 in .json or .npy, or gqcnn's .tf (default: a "
                           "world levelled on the fitted support plane)")
    plan.add_argument("--policy", default="dexnet_mm", choices=LEARNED_POLICIES)
    plan.add_argument("--model", default=None, help="weights (default: the committed ones)")
    plan.add_argument("--top", type=positive_int, default=5, help="candidates to print")
    plan.add_argument("--seed", type=seed, default=0)
    plan.add_argument("--json", action="store_true")
    plan.add_argument("--out", default=None, help="picture with the grasps drawn (.png)")
    plan.set_defaults(handler=cmd_plan)
