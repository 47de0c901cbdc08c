"""Sensing: the head camera, the joint encoders, the localiser's fixes and the wrist sensor, each
as the real sensor would report it."""

from __future__ import annotations

import numpy as np
import pybullet as p

from ..robot.camera import Intrinsics
from .camera import Frame, render
from .effects import HeadState
from .faults import WorldFaults
from .hsr_model import HEAD_TILT_AXIS
from .reality import Reality
from .robot import Robot

T_LINK_OPTICAL = np.array([[0, 0, 1, 0], [-1, 0, 0, 0], [0, -1, 0, 0], [0, 0, 0, 1.0]])
"""The camera link has x forward and z up; the optical frame has z forward and y down."""


class Sensing:
    """What the robot's sensors read. Mixed into World, which sets the attributes below."""

    client: int
    intrinsics: Intrinsics
    reality: Reality
    robot: Robot
    objects: dict
    time_s: float
    faults: WorldFaults
    _noise_rng: np.random.Generator
    _joint_offsets: dict[str, float]
    _wrist_tare: float

    def camera_transform_model(self) -> np.ndarray:
        """Return T_world_camera (optical frame) as the robot's kinematics put it."""
        return self.robot.link_transform("head_rgbd_sensor_link") @ T_LINK_OPTICAL

    def camera_transform_true(self) -> np.ndarray:
        """Return T_world_camera (optical frame) where the camera really is: the kinematics'
        pose after the reality's camera effects."""
        head = HeadState(self.robot.positions(("head_pan", "head_tilt", "torso_lift")),
                         self.robot.link_transform("head_tilt_link"), np.array(HEAD_TILT_AXIS))
        return self.reality.camera_pose(self.camera_transform_model(), head)

    def capture(self) -> Frame:
        """Render the head camera as the real sensor would report it.

        The frame's ``T_world_camera`` is where the kinematics put the camera; the picture is
        rendered from where the camera really is (after extrinsic error), with the reality's
        image effects applied.
        """
        T_model = self.camera_transform_model()
        T_true = self.camera_transform_true()
        light = self.reality.light_direction(np.array([0.4, -0.3, 1.0]))
        frame = self.faults.on_capture(self, self.render_frame)(T_true, tuple(light))
        depth = self.reality.depth(frame.depth_m, self.intrinsics)
        depth = self.faults.on_depth(self, depth)
        rgb = self.reality.rgb(frame.rgb)
        return Frame(rgb, depth, frame.segmentation, self.intrinsics, T_model, self.time_s)

    def render_frame(self, T_world_camera: np.ndarray,
                     light: tuple[float, float, float]) -> Frame:
        """Return the frame rendered from ``T_world_camera`` (no sensor effects), now."""
        return render(self.client, self.intrinsics, T_world_camera, self.time_s, light)

    def render_without_objects(self, T_world_camera: np.ndarray,
                               light: tuple[float, float, float]) -> Frame:
        """Return the frame rendered from ``T_world_camera`` with every object out of sight
        (moved far below the floor for the render, then put back)."""
        poses = {b: p.getBasePositionAndOrientation(b, physicsClientId=self.client)
                 for b in self.objects}
        for body, (position, orientation) in poses.items():
            p.resetBasePositionAndOrientation(body, (position[0], position[1], -50.0),
                                              orientation, physicsClientId=self.client)
        frame = render(self.client, self.intrinsics, T_world_camera, self.time_s, light)
        for body, (position, orientation) in poses.items():
            p.resetBasePositionAndOrientation(body, position, orientation,
                                              physicsClientId=self.client)
        return frame

    def localisation_fix(self, sigma_xy_m: float, sigma_yaw_rad: float) -> np.ndarray:
        """Return a laser localiser's fix of the base pose: the truth plus its noise."""
        noise = self._noise_rng.standard_normal(3) * (sigma_xy_m, sigma_xy_m, sigma_yaw_rad)
        return self.robot.base_pose() + noise

    def measured_joints(self) -> dict[str, float]:
        """Return the joint encoders' readings: true positions less the unseen settling error."""
        q = self.robot.positions()
        return {j: v - self._joint_offsets.get(j, 0.0) for j, v in q.items()}

    def measured_gripper_width(self) -> float:
        """Return the jaw opening the finger encoders report."""
        q = self.measured_joints()
        return q["finger_l"] + q["finger_r"]

    def contact_force(self) -> float:
        """Return the push on the hand the wrist sensor feels, relative to its last tare
        (taken at the start of a guarded motion)."""
        return self.robot.wrist_force() - self._wrist_tare
