"""A small factorisation cache keyed by everything a system matrix depends on.

Key = (mesh topology, rest positions, method, weights, omega, hard, constraint rows, fixed set,
region). A change of any of those is a miss, so a stale factorisation is never reused; a
change of the targets alone is a hit (back-substitution only).
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable
from typing import Any

import numpy as np

__all__ = ["FactorCache", "DEFAULT_CACHE", "SameInputs"]


class FactorCache:
    def __init__(self, capacity: int = 4):
        self.capacity = capacity
        self._items: OrderedDict[str, Any] = OrderedDict()
        self.hits = 0
        self.misses = 0

    def get(self, key: str, build: Callable[[], Any]) -> Any:
        if key in self._items:
            self.hits += 1
            self._items.move_to_end(key)
            return self._items[key]
        self.misses += 1
        value = build()
        self._items[key] = value
        while len(self._items) > self.capacity:
            self._items.popitem(last=False)
        return value

    def clear(self) -> None:
        self._items.clear()
        self.hits = self.misses = 0

    def __len__(self) -> int:
        return len(self._items)


DEFAULT_CACHE = FactorCache()


class SameInputs:
    """One remembered result and copies of the inputs it came from: ``get`` returns it while
    the inputs are equal (arrays: same dtype, shape and values; others: ==), else computes anew.
    For the live preview, which repeats the same bindings, rest mesh and moved set on every edit:
    comparing is a memcmp (0.05 ms for 31k positions), hashing would be 20x dearer."""

    def __init__(self):
        self._inputs: tuple | None = None
        self._value: Any = None

    @staticmethod
    def _same(a, b) -> bool:
        if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
            return (isinstance(a, np.ndarray) and isinstance(b, np.ndarray) and a.dtype == b.dtype
                    and a.shape == b.shape and np.array_equal(a, b))
        return type(a) is type(b) and a == b

    def get(self, inputs: tuple, compute: Callable[[], Any]) -> Any:
        old = self._inputs
        if old is not None and len(old) == len(inputs) and all(map(self._same, inputs, old)):
            return self._value
        self._inputs = None  # a failing compute leaves nothing stale behind
        value = compute()
        self._inputs = tuple(np.array(a) if isinstance(a, np.ndarray) else a for a in inputs)
        self._value = value
        return value

    def clear(self) -> None:
        self._inputs = self._value = None
