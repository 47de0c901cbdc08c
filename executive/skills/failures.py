"""Failures a skill detects from what the robot observes, named ``stage.kind``."""

from __future__ import annotations

FAILURE_KINDS = (
    "perceive.empty",          # no object on the floor in view
    "perceive.misclassify",    # the close-up view disagrees with the survey's class
    "camera.depth_hole",       # the frame is missing depth where the scene should be
    "plan.no_grasp",           # the planner has no grasp left on the object
    "control.ik_fail",         # the grasp pose is outside what the arm can reach
    "control.base_error",      # after the base move the object is not where it should be
    "grasp.miss",              # the jaws closed on nothing
    "grasp.collision",         # the hand was blocked on its way down
    "grasp.slip",              # the object slipped out during the lift-and-hold check
    "transport.drop",          # the jaws closed fully while carrying: the object fell
    "drop.outside_bin",        # after the release an object lies on the floor beside the bins
    "timeout",                 # a stage ran past its time budget (reported as STAGE.timeout)
)


class SkillFailure(Exception):
    """A skill could not do its job; ``kind`` is one of FAILURE_KINDS (or ``STAGE.timeout``)
    and the message says what was observed."""

    def __init__(self, kind: str, message: str) -> None:
        super().__init__(message)
        self.kind = kind
        self.message = message
