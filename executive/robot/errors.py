"""The errors a robot's commands raise, which skills and behaviours may catch."""

from __future__ import annotations


class MotionTimeout(RuntimeError):
    """A commanded motion did not reach its target in the time allowed."""


class DeadlineExceeded(RuntimeError):
    """The robot's clock passed the deadline set for the current stage."""
