"""One feature line as every stage stores it: points bound to mesh edges, kind and measures."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["KINDS", "FeatureLine", "polyline_length"]

#: line kinds; the index is the ``crest_kind`` attribute value
KINDS = ("ridge", "valley", "max_hyperbolic", "min_hyperbolic")


@dataclass
class FeatureLine:
    """One traced line: ``points[i] = (1 - t[i]) V[edges[i, 0]] + t[i] V[edges[i, 1]]``."""

    kind: str
    points: np.ndarray
    edges: np.ndarray
    t: np.ndarray
    closed: bool
    strength: float
    sharpness: float
    length: float
    salient: bool = True
    crease: bool = False  # an exact crease along mesh edges (see creases.py)

    @property
    def kind_index(self) -> int:
        return KINDS.index(self.kind)


def polyline_length(P: np.ndarray, closed: bool) -> float:
    """Length of the polyline P (p, 3), closing segment included when ``closed``."""
    pts = np.vstack([P, P[:1]]) if closed else P
    return float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())
