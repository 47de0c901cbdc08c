"""Grasp planners behind one interface: a detection and its frame in, ranked grasps out."""

from .pca import PcaPlanner
from .planner import GraspCandidate, GraspPlanner, NoGrasp, filter_excluded
from .policies import POLICIES, PolicySpec, policy_named

__all__ = ["POLICIES", "GraspCandidate", "GraspPlanner", "NoGrasp", "PcaPlanner", "PolicySpec",
           "filter_excluded", "policy_named"]
