"""A small factorisation cache keyed by everything a system matrix depends on.

Key = (mesh topology, rest positions, method, weights, omega, hard, constraint rows, fixed set,
region). A change of any of those is a miss, so a stale factorisation is never reused; a
change of the targets alone is a hit (back-substitution only).
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable
from typing import Any

__all__ = ["FactorCache", "DEFAULT_CACHE"]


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
