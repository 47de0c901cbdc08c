"""Run independent, seeded tasks in order: in this process or on a local process pool.

Every heavy loop of the project is ``map_tasks(function, tasks)``, so the same code runs in one
process, on a pool, or on a cluster engine that maps the same picklable tasks.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import TypeVar

from rich.console import Console
from rich.progress import Progress

T = TypeVar("T")
R = TypeVar("R")


def map_tasks(function: Callable[[T], R], tasks: Sequence[T], workers: int = 1,
              progress: str | None = None, ray_address: str | None = None) -> list[R]:
    """Return ``[function(t) for t in tasks]``, in order, using ``workers`` processes, or on
    the Ray cluster at ``ray_address`` ("local" starts one on this machine).

    ``progress`` names a progress bar drawn on stderr while the tasks run; where stderr is
    not a terminal (a log file, CI), a line for each task done instead. Raises RayMissing
    when a cluster is asked for and ray is not installed.
    """
    results: list[R] = []
    console = Console(stderr=True)
    drawn = progress is not None and console.is_terminal
    with Progress(transient=True, disable=not drawn, console=console) as bar:
        job = bar.add_task(progress or "", total=len(tasks))
        started, done = time.monotonic(), 0

        def advance() -> None:
            nonlocal done
            bar.advance(job)
            done += 1
            if progress is not None and not drawn:
                print(f"{progress}: {done} of {len(tasks)} done, "
                      f"{time.monotonic() - started:.0f} s", file=sys.stderr, flush=True)

        if ray_address is not None:
            return _map_on_ray(function, tasks, ray_address, advance)
        if workers <= 1:
            for task in tasks:
                results.append(function(task))
                advance()
            return results
        with ProcessPoolExecutor(max_workers=workers, initializer=_one_thread) as pool:
            for result in pool.map(function, tasks):
                results.append(result)
                advance()
    return results


def _one_thread() -> None:
    """Keep each worker's torch to one thread: the workers share the cores between them."""
    import torch

    torch.set_num_threads(1)


class RayMissing(RuntimeError):
    """A Ray cluster was asked for but ray is not installed."""


def _map_on_ray(function: Callable[[T], R], tasks: Sequence[T], address: str,
                advance: Callable[[], None]) -> list[R]:
    try:
        import ray
    except ImportError:
        raise RayMissing("--ray needs ray: pip install 'executive[ray]'") from None
    started = not ray.is_initialized()
    if started:
        ray.init(address=None if address == "local" else address, log_to_driver=False,
                 include_dashboard=False)
    try:
        remote = ray.remote(function)
        pending = {remote.remote(t): n for n, t in enumerate(tasks)}
        results: dict[int, R] = {}
        while pending:
            done, _ = ray.wait(list(pending), num_returns=1)
            for ref in done:
                results[pending.pop(ref)] = ray.get(ref)
                advance()
        return [results[n] for n in range(len(tasks))]
    finally:
        if started:
            ray.shutdown()
