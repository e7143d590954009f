"""How many threads the kernels' block drivers use (one answer per process, cached)."""

from __future__ import annotations

import functools
import os

__all__ = ["n_threads"]


@functools.lru_cache(maxsize=1)
def n_threads() -> int:
    """Threads to use: the CPUs this process may run on, at most ``NUMBA_NUM_THREADS``.

    Cached: ``os.sched_getaffinity``/``os.cpu_count`` cost microseconds a call, which a
    single-pose call would otherwise pay every time.
    """
    try:
        cpus = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        cpus = os.cpu_count() or 1
    from numba import config

    return max(1, min(cpus, int(getattr(config, "NUMBA_NUM_THREADS", cpus))))
