"""``executive label SCENE_OR_FRAME``: label a planner's proposed grasps on a local web page.

SCENE_OR_FRAME is one of

- ``seed:N``: a simulated scene of one to three machine-shop objects dropped on a bare floor,
  seen by the HSR's head camera (the Xtion's intrinsics, 0.97 m from the objects, 14 degrees
  from vertical, as the robot sees the floor with its lift down);
- a frame ``.npz`` as ``executive.skills.preference.labels.write_frame`` writes it, used as it
  is (its candidates are not planned again);
- a recorded depth ``.npy``, with ``--intrinsics`` and optionally ``--rgb`` and
  ``--camera-pose``, read as ``executive grasp plan`` reads it and planned on inside the objects
  perception finds there.

For a scene or a recorded frame, the policy's best ``--candidates`` grasps are planned and the
frame is written beside the label file (``seedN.npz``, ``STEM.npz``). The page is served on
127.0.0.1 only until Ctrl-C.
"""

from __future__ import annotations

import argparse
import getpass
import signal
import sys
import threading
import time
import webbrowser
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..configfile import output_file_problem, positive_int, seed
from ..skills.grasping.policies import LEARNED_POLICIES, POLICIES

if TYPE_CHECKING:
    from ..skills.grasping.depth_frame import DepthFrame
    from ..skills.grasping.recorded import RecordedFrame

EXIT_BAD_INPUT = 2
CAMERA_DISTANCE_M = 0.97
CAMERA_TILT_DEG = 14.0
MAX_OBJECTS = 3
SAME_GRASP_PX = 6.0
SAME_GRASP_RAD = np.deg2rad(15.0)


@dataclass(frozen=True)
class PlannedFrame:
    """A frame with the planner's candidates, ready for ``write_frame``."""

    rgb: np.ndarray
    depth: np.ndarray
    intrinsics: tuple[float, float, float, float]
    candidates: np.ndarray
    quality: np.ndarray
    camera_pose: np.ndarray
    objects: np.ndarray


class BadInput(Exception):
    """What the user gave cannot be labelled; ``problems`` says why, each naming what."""

    def __init__(self, problems: list[str]) -> None:
        self.problems = problems
        super().__init__("\n".join(problems))


def parse_scene(text: str) -> int | Path:
    """Return the seed of ``seed:N`` or the path given. Raises BadInput for a bad seed."""
    if not text.startswith("seed:"):
        return Path(text)
    try:
        return seed(text[len("seed:"):])
    except argparse.ArgumentTypeError as err:
        raise BadInput([f"SCENE_OR_FRAME: '{text}': {err}"]) from None


def distinct(candidates: np.ndarray, quality: np.ndarray, count: int) -> list[int]:
    """Return the indices of up to ``count`` candidates (K, 5 rows, best first), skipping any
    within SAME_GRASP_PX and SAME_GRASP_RAD of one already kept: the planner's last refit
    crowds near one grasp, and the operator would judge the same grasp over and over."""
    kept: list[int] = []
    for n in np.argsort(-quality, kind="stable"):
        turn = np.abs(np.angle(np.exp(2j * (candidates[kept, 2] - candidates[n, 2])))) / 2
        near = np.hypot(*(candidates[kept, :2] - candidates[n, :2]).T) < SAME_GRASP_PX
        if not np.any(near & (turn < SAME_GRASP_RAD)):
            kept.append(int(n))
        if len(kept) == count:
            break
    return kept


def _points_of(frame: DepthFrame, mask: np.ndarray, most: int = 4000) -> np.ndarray:
    """Return world points (N, 3) of up to ``most`` pixels of ``mask``, for the jaw opening."""
    v, u = np.nonzero(mask)
    step = max(1, len(u) // most)
    u, v = u[::step], v[::step]
    return frame.world_points(np.column_stack([u, v]).astype(float), frame.depth_m[v, u])


def plan_candidates(frame: DepthFrame, masks: list[np.ndarray], policy: str, count: int,
                    plan_seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return up to ``count`` grasps ``policy`` plans on the depth frame ``frame``, planned on
    each object mask in ``masks`` apart (on the whole frame when there are none) and shared
    out among the objects in turn, each object's best first (see ``distinct``): candidates
    (K, 5: u, v, angle, width_px, depth), best first, their quality and their object's index
    in ``masks``. Raises NoGrasp when no object has a grasp; ModelFileError when the policy's
    weights cannot be read."""
    from ..skills.grasping import NoGrasp
    from ..skills.grasping.depth_frame import image_grasps, sampling_region

    planner = POLICIES[policy].planner(plan_seed, None)
    per_object = []
    for n, mask in enumerate(masks or [None]):
        region = None if mask is None else sampling_region(mask)
        points = None if mask is None else _points_of(frame, mask)
        try:
            chosen = planner.plan_frame(frame, region, object_points=points, outline=mask)
        except NoGrasp:
            continue
        image = image_grasps(frame, [c.pose for c in chosen])
        width_px = np.array([c.width_m for c in chosen]) * frame.intrinsics.fx / image[:, 3]
        grasps = np.column_stack([image[:, :3], width_px, image[:, 3]])
        quality = np.array([c.quality for c in chosen])
        keep = distinct(grasps, quality, count)
        per_object.append((grasps[keep], quality[keep], n))
    if not per_object:
        raise NoGrasp("no antipodal pair of edges on any object")
    per_object.sort(key=lambda planned: -planned[1][0])
    rows: list[tuple[np.ndarray, float, int]] = []
    for rank in range(count):
        for grasps, quality, n in per_object:
            if rank < len(grasps) and len(rows) < count:
                rows.append((grasps[rank], float(quality[rank]), n))
    rows.sort(key=lambda row: -row[1])
    return (np.array([r[0] for r in rows]), np.array([r[1] for r in rows]),
            np.array([r[2] for r in rows], np.int64))


def simulated_frame(scene_seed: int, policy: str = "dexnet_mm", count: int = 8) -> PlannedFrame:
    """Return the frame of scene ``scene_seed`` (one to MAX_OBJECTS machine-shop objects dropped
    on a bare floor, seen by the head camera through a perfect sensor) with ``policy``'s
    ``count`` best grasps on the objects perception finds in it, as ``executive grasp plan``
    finds them on a recorded frame. Raises NoGrasp when the planner finds none."""
    import cv2

    from ..robot.camera import XTION
    from ..skills.grasping.depth_frame import DepthFrame, fill_holes
    from ..skills.grasping.recorded import RecordedFrame
    from ..world.catalogue.objects import MACHINE_SHOP
    from ..world.oracle.heap import Heap, camera_pose
    from ..world.reality import NOMINAL

    rng = np.random.default_rng(scene_seed)
    chosen = rng.choice(len(MACHINE_SHOP), int(rng.integers(1, MAX_OBJECTS + 1)), replace=False)
    with Heap([MACHINE_SHOP[int(n)] for n in chosen], rng, settle_s=1.5) as heap:
        T = camera_pose(rng, (CAMERA_TILT_DEG, CAMERA_TILT_DEG),
                        (CAMERA_DISTANCE_M, CAMERA_DISTANCE_M))
        depth, _ = heap.view(T, NOMINAL)
        rgb = heap.picture(T, XTION)
    frame = DepthFrame(fill_holes(depth), XTION, T)
    recorded = RecordedFrame(frame, cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR), None, rgb, depth, True)
    candidates, quality, objects = plan_candidates(frame, _objects_seen(recorded), policy,
                                                   count, scene_seed)
    k = (XTION.fx, XTION.fy, XTION.cx, XTION.cy)
    return PlannedFrame(rgb, depth.astype(np.float32), k, candidates, quality, T, objects)


def _objects_seen(recorded: RecordedFrame) -> list[np.ndarray]:
    """Return the masks of the objects perception finds on ``recorded`` (none when too few
    pixels have depth to find the support)."""
    from ..skills.frame_perception import perceive_frame

    try:
        seen = perceive_frame(recorded, None, np.random.default_rng(0))
    except ValueError:
        return []
    return [d.mask for d in seen.detections]


def recorded_frame(args: argparse.Namespace) -> PlannedFrame:
    """Return the recorded frame named by ``args`` (depth .npy, --intrinsics, --rgb,
    --camera-pose) with the policy's best grasps on the objects perception finds. Raises
    FrameError naming every bad file, BadInput without --intrinsics, NoGrasp."""
    import cv2

    from ..skills.grasping.recorded import read_frame

    if args.intrinsics is None:
        raise BadInput([f"--intrinsics: needed with the recorded depth '{args.scene}' "
                        "(FX,FY,CX,CY or an .intr file)"])
    recorded = read_frame(Path(args.scene), args.intrinsics,
                          Path(args.rgb) if args.rgb else None, None,
                          Path(args.camera_pose) if args.camera_pose else None)
    candidates, quality, objects = plan_candidates(recorded.frame, _objects_seen(recorded),
                                                   args.policy, args.candidates, 0)
    k = recorded.frame.intrinsics
    depth = recorded.depth_m if recorded.depth_m is not None else recorded.frame.depth_m
    rgb = recorded.rgb if recorded.rgb is not None else cv2.cvtColor(recorded.picture,
                                                                   cv2.COLOR_BGR2RGB)
    return PlannedFrame(rgb, depth.astype(np.float32), (k.fx, k.fy, k.cx, k.cy), candidates,
                        quality, recorded.frame.T_world_camera, objects)


def prepare_frame(args: argparse.Namespace) -> Path:
    """Return the frame .npz to label: the one given, or the one planned and written beside
    the label file. Raises BadInput, FrameError, FrameFileError, NoGrasp, ModelFileError."""
    from ..skills.preference.labels import read_frame, write_frame

    scene = parse_scene(args.scene)
    labels_dir = Path(args.labels).parent
    if isinstance(scene, int):
        planned = simulated_frame(scene, args.policy, args.candidates)
        out = labels_dir / f"seed{scene}.npz"
    elif not scene.exists():
        raise BadInput([f"SCENE_OR_FRAME: '{scene}': no such file (give seed:N, a frame .npz "
                        "or a recorded depth .npy)"])
    elif scene.suffix.lower() == ".npz":
        read_frame(scene)  # checked here, so that a bad frame is named before serving
        return scene
    elif scene.suffix.lower() == ".npy":
        planned = recorded_frame(args)
        out = labels_dir / f"{scene.stem}.npz"
    else:
        raise BadInput([f"SCENE_OR_FRAME: '{scene}': expected seed:N, a frame .npz or a "
                        "recorded depth .npy"])
    return write_frame(out, planned.rgb, planned.depth, planned.intrinsics, planned.candidates,
                       planned.quality, planned.camera_pose, objects=planned.objects)


def _report(problems: list[str]) -> int:
    for problem in problems:
        print(problem if ": " in problem else f"error: {problem}", file=sys.stderr)
    return EXIT_BAD_INPUT


def cmd_label(args: argparse.Namespace) -> int:
    """Prepare the frame, serve the labelling page until Ctrl-C; return 0 then, 1 when the
    planner finds no grasp, EXIT_BAD_INPUT (2) after printing every problem with the input
    (each naming its file and field) or the label file."""
    labels = Path(args.labels)
    try:
        return _label(args, labels)
    except KeyboardInterrupt:  # Ctrl-C before the page was served
        print("stopped before the page was served", file=sys.stderr)
        return 0


def _label(args: argparse.Namespace, labels: Path) -> int:
    from ..labelling import LabellingServer
    from ..skills.classify import ModelFileError
    from ..skills.grasping import NoGrasp
    from ..skills.grasping.recorded import FrameError
    from ..skills.preference.labels import FrameFileError, LabelFileError, read_frame, read_labels

    try:
        problem = output_file_problem(labels)
        if problem:
            raise BadInput([f"--labels: {problem}"])
        if labels.exists():
            read_labels(labels)  # a broken label file is named before any planning
        frame_path = prepare_frame(args)
        server = LabellingServer(read_frame(frame_path), frame_path, labels, args.operator,
                                 args.port)
    except (BadInput, FrameError, FrameFileError, LabelFileError, ModelFileError) as err:
        return _report(getattr(err, "problems", None) or [str(err)])
    except NoGrasp as err:
        print(f"no grasp: {err}", file=sys.stderr)
        return 1
    except OSError as err:
        return _report([f"--port {args.port}: cannot serve there ({err.strerror or err})"])
    _let_ctrl_c_stop()
    url = server.start()
    print(f"labelling {frame_path} into {labels}: open {url} (Ctrl-C stops)", flush=True)
    if args.open:
        webbrowser.open(url)
    try:
        while True:
            time.sleep(0.5)
    except KeyboardInterrupt:
        pass
    finally:
        server.stop()
    print(f"stopped: {len(server.saved)} labels on this frame in {labels}", flush=True)
    return 0


def _let_ctrl_c_stop() -> None:
    """Make Ctrl-C raise KeyboardInterrupt here even when this process was started with it
    ignored (a parent that ignores SIGINT passes that on); only the main thread can."""
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.default_int_handler)


def _port(text: str) -> int:
    """Return the port in ``text`` (0 to 65535; 0 takes a free one)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is no port number") from None
    if not 0 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"{value} is no port: give 0 to 65535 (0: a free one)")
    return value


def _operator() -> str:
    try:
        return getpass.getuser() or "operator"
    except (OSError, KeyError):
        return "operator"


def add_label_parser(commands: argparse._SubParsersAction) -> None:
    """Add ``label`` to the top-level parser."""
    label = commands.add_parser("label", help="label proposed grasps on a local web page",
                                description="Label a planner's proposed grasps on a local "
                                "web page, served on 127.0.0.1 only until Ctrl-C.")
    label.add_argument("scene", metavar="SCENE_OR_FRAME",
                       help="seed:N (a simulated scene), a frame .npz, or a recorded depth .npy")
    label.add_argument("--labels", default="labels.jsonl",
                       help="label file to append to (default: labels.jsonl); the frame is "
                            "written beside it")
    label.add_argument("--port", type=_port, default=0, help="port on 127.0.0.1 (0: a free one)")
    label.add_argument("--policy", default="dexnet_mm", choices=LEARNED_POLICIES)
    label.add_argument("--candidates", type=positive_int, default=8,
                       help="how many of the planner's best grasps to show (8)")
    label.add_argument("--operator", default=_operator(), help="who labels (default: the user)")
    label.add_argument("--intrinsics", default=None, metavar="FX,FY,CX,CY|FILE.intr",
                       help="with a recorded depth .npy")
    label.add_argument("--rgb", default=None, help="with a recorded depth .npy")
    label.add_argument("--camera-pose", default=None, help="with a recorded depth .npy")
    shown = label.add_mutually_exclusive_group()
    shown.add_argument("--open", dest="open", action="store_true", default=True,
                       help="open the page in a browser (the default)")
    shown.add_argument("--no-browser", dest="open", action="store_false",
                       help="only print the page's address")
    label.set_defaults(handler=cmd_label)
