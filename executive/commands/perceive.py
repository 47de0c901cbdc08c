"""``executive perceive``: the mission's perception on a recorded frame from any RGB-D camera."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
from rich.console import Console
from rich.table import Table

from ..configfile import seed
from .grasp import EXIT_BAD_INPUT, IMAGE_SUFFIXES, bad_input


def cmd_perceive(args: argparse.Namespace) -> int:
    """Segment and classify a recorded frame; print every instance and the target, draw them.

    Returns 0, or EXIT_BAD_INPUT (2) after printing every problem with the files (each naming
    its file and field), a bad model file or an --out that is no image name.
    """
    from ..skills.classify import AppearanceClassifier, ModelFileError
    from ..skills.frame_perception import describe, draw, perceive_frame
    from ..skills.grasping.recorded import FrameError, read_frame

    if args.out and Path(args.out).suffix.lower() not in IMAGE_SUFFIXES:
        print(f"error: --out: '{args.out}' is no image file name: give one ending in "
              f"{', '.join(IMAGE_SUFFIXES)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    pose = Path(args.camera_pose) if args.camera_pose else None
    try:
        recorded = read_frame(Path(args.depth), args.intrinsics, Path(args.rgb), None, pose)
        classifier = AppearanceClassifier.load(Path(args.model)) if args.model \
            else AppearanceClassifier.load()
    except (FrameError, ModelFileError) as err:
        return bad_input(err)
    try:
        seen = perceive_frame(recorded, classifier, np.random.default_rng(args.seed))
    except ValueError:
        print(f"{args.depth}: fewer than three pixels keep their depth once filtered: no "
              "support plane to fit", file=sys.stderr)
        return EXIT_BAD_INPUT
    for warning in seen.pose_warnings:
        print(f"warning: {pose}: {warning}", file=sys.stderr)
    for warning in seen.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    result = describe(seen)
    result["world_frame"] = "camera pose" if recorded.pose_given else "levelled on the support"
    if args.out:
        import cv2

        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        if not cv2.imwrite(args.out, draw(recorded.picture, seen, recorded)):
            print(f"error: --out: could not write '{args.out}'", file=sys.stderr)
            return EXIT_BAD_INPUT
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    Console().print(_table(result))
    return 0


def _table(result: dict) -> Table:
    """Return the instances as the command prints them, the target marked."""
    support = result["support"]
    table = Table(title=f"{len(result['instances'])} instances; support plane at z = "
                  f"{support['height_m']:.3f} m beneath the camera ({result['world_frame']}), "
                  f"tilt {support['tilt_deg']:.1f} deg, {support['share']:.0%} of the points")
    for column in ("#", "box (px)", "area (px)", "class", "conf.", "distance (m)",
                   "target"):
        table.add_column(column, justify="right")
    for n, row in enumerate(result["instances"]):
        table.add_row(str(n), ",".join(str(v) for v in row["box_px"]), str(row["area_px"]),
                      str(row["class"]), f"{row['confidence']:.2f}", f"{row['distance_m']:.3f}",
                      "<- target" if n == result["target"] else "")
    return table


def add_perceive_parser(commands: argparse._SubParsersAction) -> None:
    """Add ``perceive`` to the top-level parser."""
    perceive = commands.add_parser(
        "perceive", help="the mission's perception on a recorded RGB-D frame",
        description="Segment and classify the objects on the support surface of a recorded "
                    "frame from any RGB-D camera, as the mission does, and name the target "
                    "the mission would choose (the nearest the camera).")
    perceive.add_argument("--rgb", required=True, help="colour image (the depth's size, or "
                          "the same aspect at another size)")
    perceive.add_argument("--depth", required=True,
                          help="depth in metres (.npy, H x W or H x W x 1)")
    perceive.add_argument("--intrinsics", required=True, metavar="FX,FY,CX,CY|FILE.intr",
                          help="of the depth image: four numbers or gqcnn's .intr file")
    perceive.add_argument("--camera-pose", default=None, metavar="FILE",
                          help="T_world_camera: 4 x 4 in .json or .npy, or gqcnn's .tf "
                               "(default: a world levelled on the fitted support plane)")
    perceive.add_argument("--model", default=None,
                          help="classifier weights (default: the committed ones)")
    perceive.add_argument("--seed", type=seed, default=0, help="for the plane fit (0)")
    perceive.add_argument("--json", action="store_true")
    perceive.add_argument("--out", default=None, metavar="PICTURE.png",
                          help="picture with the instances drawn")
    perceive.set_defaults(handler=cmd_perceive)
