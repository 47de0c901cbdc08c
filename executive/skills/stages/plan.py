"""Plan grasp: the grasp policy's ranked grasps on the chosen object."""

from __future__ import annotations

from collections.abc import Sequence

from ...robot.observation import Observation
from ..control import GraspPose
from ..failures import SkillFailure
from ..grasping import GraspCandidate, GraspPlanner, NoGrasp
from ..perception import Detection


def plan_all(planner: GraspPlanner, detection: Detection, obs: Observation,
             exclude: Sequence[GraspPose] = ()) -> list[GraspCandidate]:
    """Return the planner's grasps, best first. Raises SkillFailure plan.no_grasp when it
    has none."""
    try:
        return planner.plan(detection, obs, exclude)
    except NoGrasp as err:
        raise SkillFailure("plan.no_grasp", str(err)) from None


def plan(planner: GraspPlanner, detection: Detection, obs: Observation,
         exclude: Sequence[GraspPose] = ()) -> GraspCandidate:
    """Return the planner's best grasp. Raises SkillFailure plan.no_grasp when it has none."""
    return plan_all(planner, detection, obs, exclude)[0]
