"""Human-guided grasp selection: an operator's grasp preference learned from a few labels.

``crops`` turns a grasp in an RGB-D frame into the 4 x 100 x 100 crop the preference models read.
"""

from .crops import grasp_crop

__all__ = ["grasp_crop"]
