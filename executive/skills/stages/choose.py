"""Choose: the object to clear next, the one nearest the robot."""

from __future__ import annotations

from ...robot.contract import RobotInterface
from ..perception import Detection, nearest
from .perceive import Scene


def choose_nearest(scene: Scene, robot: RobotInterface) -> Detection:
    """Return the detection nearest the robot's base."""
    choice = nearest(list(scene.detections), robot.base_pose()[:2])
    assert choice is not None  # look() never returns an empty scene
    return choice
