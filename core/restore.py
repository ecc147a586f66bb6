"""Restore the curvature of a deformed mesh (Zhou et al. 2011, Fig. 3).

Targets: the tensor curvatures of the mesh before the deformation; the feature lines (and
everything outside the active area) are pinned where the deformation put them; the
pre-deformation triangles are the conformal reference. Cures the dents an ARAP edit leaves
between lines.
"""

from __future__ import annotations

import numpy as np

from .curvature_opt import OptimizeResult, optimize_curvature, target_curvatures

__all__ = ["restore_curvature"]


def restore_curvature(X: np.ndarray, F: np.ndarray, original: np.ndarray, *, pinned: np.ndarray,
                      active: np.ndarray | None = None, k_conf: float = 0.01, **options) -> OptimizeResult:
    """Optimise the deformed X towards the curvatures of ``original``.

    ``k_conf`` is low by default: between lines that moved apart the triangles must stretch, so a
    stiff conformal pull towards the original triangles wrinkles the surface (measured: with
    k_conf = 1 the curvature deviation grows; with 0.01 it falls by 75 %).

    ``pinned`` vertex indices (the lines' edge vertices) stay; ``active`` (n,) bool limits the
    free vertices (default: all others).
    """
    X = np.asarray(X, float)
    a, b = target_curvatures(np.asarray(original, float), F)
    n = len(X)
    free = np.ones(n, dtype=bool) if active is None else np.asarray(active, bool).copy()
    free[np.asarray(pinned, np.int64)] = False
    return optimize_curvature(X, F, a, b, weight=free.astype(float), pinned=np.nonzero(~free)[0],
                              reference=original, k_conf=k_conf, **options)
