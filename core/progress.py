"""Cooperative progress and cancellation for long core calls.

The caller (the extension's background jobs, a script) installs a hook for the calls it makes;
hot loops call :func:`checkpoint` with their completed fraction. With no hook installed,
``checkpoint`` does nothing (one context-variable read). The hook returns True to cancel: the
running call then raises :class:`Cancelled`, and because core functions never write their
inputs, nothing is left half-done.

    with reporting(lambda f: print(f"{f:.0%}") or False):
        extract_feature_lines(V, F)

Hooks are per context (per thread), so a job on a worker thread reports only its own calls.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from contextvars import ContextVar

from .errors import CrestlineError

__all__ = ["Cancelled", "checkpoint", "reporting", "stage"]

Hook = Callable[[float], bool | None]

#: (hook, start, end): the hook and the part [start, end] of the whole the current call fills
_current: ContextVar[tuple[Hook, float, float] | None] = ContextVar("crestline_progress", default=None)


class Cancelled(CrestlineError):
    """The progress hook asked the running call to stop."""


@contextmanager
def reporting(hook: Hook) -> Iterator[None]:
    """Report the progress of the calls made inside this block to ``hook(fraction)``."""
    token = _current.set((hook, 0.0, 1.0))
    try:
        yield
    finally:
        _current.reset(token)


@contextmanager
def stage(start: float, end: float) -> Iterator[None]:
    """The calls inside fill the part [start, end] of the current call's progress."""
    cur = _current.get()
    if cur is None:
        yield
        return
    hook, a, b = cur
    token = _current.set((hook, a + (b - a) * start, a + (b - a) * end))
    try:
        yield
    finally:
        _current.reset(token)


def checkpoint(fraction: float = 0.0) -> None:
    """Report that ``fraction`` (0..1) of the current stage is done; raise Cancelled if asked."""
    cur = _current.get()
    if cur is None:
        return
    hook, a, b = cur
    if hook(a + (b - a) * min(max(fraction, 0.0), 1.0)):
        raise Cancelled("cancelled: nothing was changed")
