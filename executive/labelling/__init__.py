"""The operator-in-the-loop labelling page: a local web page on which a person judges a planner's
proposed grasps on one frame, each judgement appended to a label file
(``executive.skills.preference.labels``)."""

from .server import LabellingServer, RequestError

__all__ = ["LabellingServer", "RequestError"]
