"""Reality effects: the parts of the real world the nominal simulation leaves out."""

from .base import (
    COMMANDS,
    BaseStep,
    Effect,
    GripperCommand,
    HeadState,
    JointCommand,
    ObjectPhysics,
)
from .contact import FrictionScale, JawArc, ObjectMass
from .gripper import GripForce, JawDelay, PadWear
from .motion import ArmHeightError, ArmSag, BaseMotionError, JointError, Latency, WheelSlip
from .sensing import CameraExtrinsicError, DepthNoise, HeadTiltBias, Lighting

BUILTIN: dict[str, type[Effect]] = {
    e.name: e
    for e in (DepthNoise, CameraExtrinsicError, HeadTiltBias, Lighting, BaseMotionError,
              WheelSlip, ArmHeightError, ArmSag, JointError, Latency, JawArc, JawDelay,
              GripForce, PadWear, FrictionScale, ObjectMass)
}

__all__ = ["BUILTIN", "COMMANDS", "BaseStep", "Effect", "GripperCommand", "HeadState",
           "JointCommand", "ObjectPhysics", *(e.__name__ for e in BUILTIN.values())]
