"""Grasp planners behind one interface: a detection and its frame in, ranked grasps out."""

from .planner import GraspCandidate, GraspPlanner, NoGrasp, filter_excluded, planner_named
from .pca import PcaPlanner

__all__ = ["GraspCandidate", "GraspPlanner", "NoGrasp", "PcaPlanner", "filter_excluded",
           "planner_named"]
