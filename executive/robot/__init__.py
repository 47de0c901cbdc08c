"""The robot contract: everything skills and behaviours know of the robot.

- ``contract``: the ``RobotInterface`` protocol, observations in, commands out;
- ``observation``: camera frames, encoder readings, jaw width, wrist force;
- ``errors``: ``MotionTimeout``, ``DeadlineExceeded`` and ``HoldLost``;
- ``hsr``: the HSR's published figures and joint names;
- ``camera``: the pinhole model (Xtion Pro Live), deprojection and projection;
- ``site``: the map: workspace and class bins;
- ``tracker``: filterpy estimators of the base pose and of object positions.

Nothing here imports the simulator: ``world/`` implements the contract.
"""

from .contract import RobotInterface
from .errors import DeadlineExceeded, HoldLost, MotionTimeout
from .observation import Observation

__all__ = ["DeadlineExceeded", "HoldLost", "MotionTimeout", "Observation", "RobotInterface"]
