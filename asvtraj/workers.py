"""Worker processes for what runs independently: the runs of a batch (:mod:`asvtraj.batch.compare`),
the two objectives of one plan, the Monte-Carlo trials of one plan (:mod:`asvtraj.pipeline`).

Workers are forked from a server process that has imported asvtraj once, so each starts in
milliseconds, not the second the imports take; where there is no fork server (Windows) they
are spawned. Never forked from the calling process itself: its threads and state stay there.
"""

from __future__ import annotations

import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor

PRELOAD = ["asvtraj.pipeline"]  # what the fork server imports before it forks workers
# Threads each worker's OpenMP runtime (Ipopt's MUMPS) may use. Workers run one per core, so
# more only contend (results/bench/settings.md).
WORKER_THREADS = "1"


def context(preload: list[str] | None = None) -> multiprocessing.context.BaseContext:
    """The start method for worker processes (see the module docstring). Workers inherit
    ``OMP_NUM_THREADS`` = :data:`WORKER_THREADS` unless the user set it (OpenMP reads it
    once, when a process loads it: this process's own runtime, if loaded, keeps its
    threads)."""
    os.environ.setdefault("OMP_NUM_THREADS", WORKER_THREADS)
    if "forkserver" not in multiprocessing.get_all_start_methods():
        return multiprocessing.get_context("spawn")
    ctx = multiprocessing.get_context("forkserver")
    ctx.set_forkserver_preload(preload or PRELOAD)
    return ctx


def pool(workers: int, preload: list[str] | None = None) -> ProcessPoolExecutor:
    """A pool of ``workers`` processes (see the module docstring)."""
    return ProcessPoolExecutor(max_workers=workers, mp_context=context(preload))


def start_early(preload: list[str] | None = None) -> None:
    """Start the fork server now, without waiting for it: its imports then run on another
    core while the caller does its own, and a :func:`pool` made later forks at once."""
    if "forkserver" in multiprocessing.get_all_start_methods():
        context(preload)  # sets the server's preload
        from multiprocessing import forkserver

        forkserver.ensure_running()


def cores() -> int:
    """How many processes this machine runs at once."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not on Linux
        return os.cpu_count() or 1
