"""Blocks of independent work on a small thread pool (NumPy and SciPy release the GIL in their
kernels, so blocks of vector work run side by side).

``THREADS`` is the number of cores used, at most 4 (beyond that the blocks are memory-bound);
the environment variable ``CRESTLINE_THREADS`` sets it (1: everything on the calling thread, as
the one-core benchmarks measure).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator
from concurrent.futures import ThreadPoolExecutor
from typing import TypeVar

__all__ = ["THREADS", "blocks", "map_blocks"]

T = TypeVar("T")


def _threads() -> int:
    env = os.environ.get("CRESTLINE_THREADS", "").strip()
    if env.isdigit():
        return max(1, int(env))
    return max(1, min(4, os.cpu_count() or 1))


THREADS = _threads()


def blocks(n: int, size: int) -> list[slice]:
    """Consecutive slices of at most ``size`` covering range(n)."""
    return [slice(s, min(n, s + size)) for s in range(0, n, size)]


def map_blocks(fn: Callable[[slice], T], slices: list[slice], threads: int | None = None) -> Iterator[T]:
    """fn(slice) for every slice, in order, on ``threads`` threads (default THREADS). The results
    arrive in order on the calling thread, which can report progress between them."""
    k = THREADS if threads is None else threads
    if k <= 1 or len(slices) <= 1:
        yield from map(fn, slices)
        return
    with ThreadPoolExecutor(min(k, len(slices))) as pool:
        yield from pool.map(fn, slices)
