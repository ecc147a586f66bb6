"""Constraints from (edited) feature curves: which points are handles, anchors or free.

Input is what the feature object stores per point: the current position, ``crest_rest``,
``crest_edge`` (a, b) and ``crest_t``, plus the curve each point belongs to. A point whose
edge is not a mesh edge (a == b, e.g. drawn or subdivided in Edit Mode) is projected onto the
rest surface and bound to that triangle with barycentric weights.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import cKDTree

from ..errors import CrestlineError
from ..lines.binding import bind_to_surface, edge_rows

__all__ = ["CurveConstraints", "constraints_from_curves"]


@dataclass
class CurveConstraints:
    idx: np.ndarray  # (p, 3) vertex indices (unused slots repeat a vertex with weight 0)
    w: np.ndarray  # (p, 3) weights
    targets: np.ndarray  # (p, 3)
    moved: np.ndarray  # (p,) bool: handle (moved) vs anchor
    fixed: np.ndarray  # (f,) vertex indices pinned at rest
    n_projected: int = 0
    warnings: list[str] = field(default_factory=list)


def constraints_from_curves(
    V: np.ndarray,
    F: np.ndarray,
    position: np.ndarray,
    rest: np.ndarray,
    edges: np.ndarray,
    t: np.ndarray,
    curve_of_point: np.ndarray,
    *,
    h: float,
    free_unmoved_lines: bool = False,
    anchors: np.ndarray | None = None,
    roi_distance: float = 0.0,
    moved_tol: float = 1e-4,
) -> CurveConstraints:
    """Constraint rows for the deformation.

    ``moved_tol`` and ``roi_distance`` are in units of h. With ``roi_distance > 0`` only the
    vertices within that distance of a moved point are free; the rest are pinned.
    """
    n = len(V)
    position = np.asarray(position, float).reshape(-1, 3)
    rest = np.asarray(rest, float).reshape(-1, 3)
    edges = np.asarray(edges, np.int64).reshape(-1, 2)
    t = np.asarray(t, float).ravel()
    warnings: list[str] = []
    if len(position) and (edges.max(initial=0) >= n or edges.min(initial=0) < 0):
        raise CrestlineError("curve points reference vertices the mesh does not have: the mesh was edited "
                             "after extraction; run Extract Feature Lines again")
    bound = edges[:, 0] != edges[:, 1]
    moved = np.linalg.norm(position - rest, axis=1) > moved_tol * h
    moved[~bound] = True  # new points pull the surface to where they are drawn
    idx = np.zeros((len(position), 3), np.int64)
    w = np.zeros((len(position), 3))
    ei, ew = edge_rows(edges[bound], t[bound])
    idx[bound, :2], w[bound, :2] = ei, ew
    idx[bound, 2] = ei[:, 0]
    # a bound point asks its surface point to move by its own displacement: target =
    # C V + (position - rest). Equal to ``position`` when rest == C V, and immune to the float32
    # rounding of stored rest positions and t (a pure translation stays exact).
    targets = position.copy()
    targets[bound] = ew[:, :1] * V[ei[:, 0]] + ew[:, 1:] * V[ei[:, 1]] + (position[bound] - rest[bound])
    nproj = int((~bound).sum())
    if nproj:
        _, fv, bary, dist = bind_to_surface(V, F, position[~bound])
        idx[~bound], w[~bound] = fv, bary
        warnings.append(f"{nproj} curve points had no mesh binding and were projected onto the surface "
                        f"(farthest {dist.max() / h:.1f} h away)")
    keep = np.ones(len(position), dtype=bool)
    curve_of_point = np.asarray(curve_of_point, np.int64).ravel()
    if free_unmoved_lines and len(position):
        moved_curve = np.zeros(curve_of_point.max() + 1, dtype=bool)
        moved_curve[curve_of_point[moved]] = True
        keep &= moved_curve[curve_of_point]
    fixed = np.zeros(n, dtype=bool)
    if anchors is not None and len(anchors):
        fixed[np.asarray(anchors, np.int64)] = True
    if roi_distance > 0 and np.any(moved):
        centres = np.concatenate([position[moved], rest[moved]])
        d, _ = cKDTree(centres).query(V, distance_upper_bound=roi_distance * h)
        fixed |= ~np.isfinite(d)
    # a constraint that only touches pinned vertices carries no information
    touches_free = np.any(~fixed[idx] & (w != 0), axis=1)
    keep &= touches_free
    return CurveConstraints(idx=idx[keep], w=w[keep], targets=targets[keep], moved=moved[keep],
                            fixed=np.nonzero(fixed)[0], n_projected=nproj, warnings=warnings)
