"""The rerun recording of a mission: what the robot saw and did, and the tree over time.

Entities (timeline ``sim``, simulated seconds):

- ``camera/rgb`` (JPEG), ``camera/depth`` (uint16 mm): each frame a stage looked at;
- ``camera/rgb/target``: the chosen object's box; ``camera/rgb/candidates``: planned grasp
  axes coloured by quality (green high, red low);
- ``world/grasp``: the executed grasp's jaw axis; ``world/estimate/base``: the tracker's base
  estimate with its 2-sigma extent;
- ``world/truth/objects``, ``world/truth/robot``: true object boxes and robot link positions
  (ground truth, for watching only);
- ``tree/<node>``: each node's status per tick (0 invalid, 1 running, 2 success, 3 failure),
  and ``tree/text``: the whole tree as text.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import cv2
import numpy as np
import py_trees
import rerun as rr

from ..geometry import apply
from ..robot.camera import project


@dataclass(frozen=True)
class StageView:
    """What the tree held when a stage ended: the survey, the target, the grasps."""

    scene: Any = None
    target: Any = None
    candidate: Any = None
    candidates: Any = None


STATUS_CODE = {py_trees.common.Status.INVALID: 0, py_trees.common.Status.RUNNING: 1,
               py_trees.common.Status.SUCCESS: 2, py_trees.common.Status.FAILURE: 3}


class RerunRecorder:
    """Writes a recording to a file as the mission runs (no viewer, no network)."""

    def __init__(self, path: str, mission: str) -> None:
        self.rec = rr.RecordingStream(f"executive/{mission}")
        self.rec.save(path)

    def close(self) -> None:
        """Flush and close the file."""
        self.rec.flush()
        self.rec.disconnect()

    def stage(self, entry: dict, world, robot, view: StageView) -> None:
        """Log what a finished stage saw and did."""
        if entry.get("type") != "stage":
            return
        self.rec.set_time("sim", duration=world.time_s)
        scene = view.scene
        if entry["outcome"] == "success" and scene is not None:
            if entry["stage"] == "perceive":
                self._frame(scene)
            elif entry["stage"] == "choose":
                self._target(view.target)
            elif entry["stage"] == "plan":
                self._candidates(scene, view.candidates)
        if entry["stage"] == "grasp":
            self._grasp(view.candidate)
        self._world(world, robot)
        self.rec.log("log/stages", rr.TextLog(
            f"object {entry.get('object')} {entry['stage']} #{entry.get('attempt')}: "
            f"{entry['outcome']}" + (f" ({entry['failure']['kind']})" if "failure" in entry
                                     else ""),
            level="WARN" if entry["outcome"] == "failure" else "INFO"))

    def _frame(self, scene) -> None:
        obs = scene.observation
        ok, jpeg = cv2.imencode(".jpg", cv2.cvtColor(obs.rgb, cv2.COLOR_RGB2BGR))
        if ok:
            self.rec.log("camera/rgb", rr.EncodedImage(contents=jpeg.tobytes(),
                                                       media_type="image/jpeg"))
        depth_mm = np.clip(obs.depth_m * 1000.0, 0, 65535).astype(np.uint16)
        self.rec.log("camera/depth", rr.DepthImage(depth_mm, meter=1000.0))

    def _target(self, target) -> None:
        if target is not None:
            self.rec.log("camera/rgb/target", rr.Boxes2D(array=[target.bbox_px],
                                                         array_format=rr.Box2DFormat.XYXY,
                                                         labels=[target.label or "?"]))

    def _candidates(self, scene, candidates) -> None:
        if candidates:
            self.rec.log("camera/rgb/candidates",
                         _candidate_strips(candidates, scene.observation))

    def _grasp(self, candidate) -> None:
        if candidate is None:
            return
        self.rec.log("world/grasp", rr.LineStrips3D([_jaw_axis(candidate)], colors=[0, 200, 255]))

    def _world(self, world, robot) -> None:
        truth = world.truth
        bodies = truth.bodies()
        boxes = [truth.object_aabb(b) for b in bodies]
        if boxes:
            self.rec.log("world/truth/objects", rr.Boxes3D(
                centers=[(lo + hi) / 2 for lo, hi in boxes],
                half_sizes=[(hi - lo) / 2 for lo, hi in boxes],
                colors=[(np.array(truth.spec(b).rgba[:3]) * 255).astype(np.uint8)
                        for b in bodies],
                labels=[truth.spec(b).id for b in bodies]))
        self.rec.log("world/truth/robot", rr.Points3D(truth.link_positions(), radii=0.02,
                                                      colors=[200, 200, 200]))
        x, y, _ = robot.base_pose()
        sigma = np.sqrt(np.clip(np.diag(robot.base_covariance())[:2], 0, None))
        self.rec.log("world/estimate/base", rr.Boxes3D(centers=[[x, y, 0.01]],
                                                       half_sizes=[[*(2 * sigma), 0.005]],
                                                       colors=[255, 160, 0]))

    def tree(self, tree: py_trees.trees.BehaviourTree, time_s: float) -> None:
        """Log every node's status after a tick, and the tree as text."""
        self.rec.set_time("sim", duration=time_s)
        for node in tree.root.iterate():
            self.rec.log(f"tree/{_entity(node.name)}", rr.Scalars([STATUS_CODE[node.status]]))
        self.rec.log("tree/text", rr.TextDocument(
            py_trees.display.unicode_tree(tree.root, show_status=True)))


def _entity(name: str) -> str:
    return "".join(c if c.isalnum() else "_" for c in name).strip("_")


def _jaw_axis(candidate) -> np.ndarray:
    pose, half = candidate.pose, candidate.width_m / 2
    axis = np.array([np.cos(pose.theta), np.sin(pose.theta), 0.0])
    return np.array([pose.position - half * axis, pose.position + half * axis])


def _candidate_strips(candidates, obs) -> rr.LineStrips2D:
    T_camera_world = np.linalg.inv(obs.T_world_camera)
    strips, colours = [], []
    for c in candidates:
        strips.append(project(apply(T_camera_world, _jaw_axis(c)), obs.intrinsics))
        colours.append([int(255 * (1 - c.quality)), int(255 * c.quality), 0])
    return rr.LineStrips2D(strips, colors=colours)
