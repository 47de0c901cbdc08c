"""The blackboard keys the stages pass data through, in one place (namespace /declutter)."""

from collections.abc import Iterable

import py_trees
from py_trees.common import Access

NAMESPACE = "/declutter"

SCENE = "scene"              # Scene from the last survey
TARGET = "target"            # the chosen Detection
CANDIDATE = "candidate"      # the GraspCandidate to execute
CANDIDATES = "candidates"    # every candidate the planner ranked, best first
FAILURE = "failure"          # (kind, message, stage) of the last failed stage, or None
EXCLUDED = "excluded"        # grasps that failed on the current object
SKIPPED = "skipped"          # positions of objects given up on
ATTEMPT = "attempt"          # attempt number on the current object, from 1
OBJECT = "object"            # index of the current object, from 1
FINISHED = "finished"        # True once the workspace is clear
ABORTED = "aborted"          # True once the mission is stopped
HELD_WIDTH = "held_width"    # jaw width while holding the object

ALL = (SCENE, TARGET, CANDIDATE, CANDIDATES, FAILURE, EXCLUDED, SKIPPED, ATTEMPT, OBJECT,
       FINISHED, ABORTED, HELD_WIDTH)


def publish(client: py_trees.blackboard.Client, ledger) -> None:
    """Write the recovery machine's per-object bookkeeping (a ``recovery.ObjectLedger``) to
    the blackboard: the one place OBJECT, ATTEMPT, TARGET, EXCLUDED and SKIPPED are set."""
    client.set(OBJECT, ledger.object)
    client.set(ATTEMPT, ledger.attempt)
    client.set(TARGET, ledger.target)
    client.set(EXCLUDED, ledger.excluded)
    client.set(SKIPPED, ledger.skipped)


def attach(behaviour: py_trees.behaviour.Behaviour, access: Access = Access.WRITE,
           names: Iterable[str] = ALL) -> py_trees.blackboard.Client:
    """Return a blackboard client for ``behaviour`` with ``names`` registered for ``access``."""
    client = behaviour.attach_blackboard_client(name=behaviour.name, namespace=NAMESPACE)
    for key in names:
        client.register_key(key, access=access)
    return client
