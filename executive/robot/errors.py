"""The errors a robot's commands raise, which skills and behaviours may catch."""

from __future__ import annotations


class MotionTimeout(RuntimeError):
    """A commanded motion did not reach its target in the time allowed."""


class DeadlineExceeded(RuntimeError):
    """The robot's clock passed the deadline set for the current stage."""


class HoldLost(RuntimeError):
    """A base motion watching the jaws halted where it was: they closed under the width they
    were to stay above, so what they held has fallen."""
