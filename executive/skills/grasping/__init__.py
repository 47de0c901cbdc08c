"""Grasp planners behind one interface: a detection and its frame in, ranked grasps out."""

from .pca import PcaPlanner
from .planner import GraspCandidate, GraspPlanner, NoGrasp, filter_excluded, planner_named

__all__ = ["GraspCandidate", "GraspPlanner", "NoGrasp", "PcaPlanner", "filter_excluded",
           "planner_named"]
