"""Run independent, seeded tasks in order: in this process or on a local process pool.

Every heavy loop of the project is ``map_tasks(function, tasks)``, so the same code runs in one
process, on a pool, or on a cluster engine that maps the same picklable tasks.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import TypeVar

from rich.progress import Progress

T = TypeVar("T")
R = TypeVar("R")


def map_tasks(function: Callable[[T], R], tasks: Sequence[T], workers: int = 1,
              progress: str | None = None) -> list[R]:
    """Return ``[function(t) for t in tasks]``, in order, using ``workers`` processes.

    ``progress`` names a progress bar drawn on stderr while the tasks run.
    """
    results: list[R] = []
    with Progress(transient=True, disable=progress is None) as bar:
        job = bar.add_task(progress or "", total=len(tasks))
        if workers <= 1:
            for task in tasks:
                results.append(function(task))
                bar.advance(job)
            return results
        with ProcessPoolExecutor(max_workers=workers) as pool:
            for result in pool.map(function, tasks):
                results.append(result)
                bar.advance(job)
    return results
