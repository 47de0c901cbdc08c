"""Reality effects: the parts of the real world the nominal simulation leaves out."""

from .base import Effect, ObjectPhysics
from .contact import FrictionScale, JawArc, ObjectMass
from .motion import ArmHeightError, BaseMotionError, JointError, Latency
from .sensing import CameraExtrinsicError, DepthNoise, Lighting

BUILTIN: dict[str, type[Effect]] = {
    e.name: e
    for e in (DepthNoise, CameraExtrinsicError, Lighting, BaseMotionError, ArmHeightError,
              JointError, Latency, JawArc, FrictionScale, ObjectMass)
}

__all__ = ["BUILTIN", "Effect", "ObjectPhysics", *(e.__name__ for e in BUILTIN.values())]
