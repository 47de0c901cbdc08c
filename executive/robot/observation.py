"""What the robot's sensors report: camera frames, encoder readings, jaw width, wrist force."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .camera import Intrinsics

JointReadings = dict[str, float]
"""Joint encoder readings by joint name (``hsr.JOINT_LIMITS``), metres or radians; the base
joints hold the base pose the robot believes."""
JawWidth = float
"""The jaw opening in metres, from the finger encoders."""
ContactForce = float
"""The push on the hand in newtons, from the wrist force-torque sensor."""


@dataclass(frozen=True)
class Observation:
    """An RGB-D frame as the sensor reports it, with the camera pose the robot believes."""

    rgb: np.ndarray
    depth_m: np.ndarray
    intrinsics: Intrinsics
    T_world_camera: np.ndarray
    time_s: float
