"""Restore the curvature of a deformed mesh (Zhou et al. 2011, §3.3 and Fig. 3).

Targets: the tensor curvatures of the mesh before the deformation. The feature-line points
are held softly where the deformation put them (eq. 6, on the points themselves, which lie
on mesh edges, not on those edges' vertices); everything outside the active area is pinned.

Mesh quality: the paper keeps triangles conformal to the pre-deformation ones. Between lines
that moved apart the surface *must* stretch anisotropically to become flat again, and that
term then buys conformality by bending: measured on two bumps pulled apart (tests), the
flat region between them keeps 32 % of its curvature deviation at k_conf = 0.01 and 13 % at
1e-3. The default therefore regularises with a weak tangential anchor instead (k_tangent:
vertices slide little along the surface, normal motion is free): 4.5 % remains and the line
points stay within 0.01 h. ``k_conf > 0`` brings the conformal term back (reference: the
pre-deformation triangles).
"""

from __future__ import annotations

import numpy as np

from ..errors import OptionError
from ..lines.binding import edge_rows, rows_matrix, valid_bindings
from ..mesh.cleaning import solver_mesh
from ..validation import as_indices, as_vertex_mask, as_vertices
from .engine import OptimizeResult, optimize_on, targets_on

__all__ = ["restore_curvature"]


def restore_curvature(X: np.ndarray, F: np.ndarray, original: np.ndarray, *, line_edges: np.ndarray,
                      line_t: np.ndarray, active: np.ndarray | None = None, k_conf: float = 0.0,
                      k_tangent: float = 0.01, **options) -> OptimizeResult:
    """Optimise the deformed X towards the curvatures of ``original`` (same topology).

    ``line_edges`` (p, 2) and ``line_t`` (p,) bind the feature-line points to mesh edges; they
    are held at their positions on X. ``active`` (n,) bool limits the free vertices (default
    all); the others are pinned.
    """
    sm = solver_mesh(original, F, "the restore")  # the undeformed mesh says which triangles are usable
    original, F = sm.X, sm.F
    n = len(original)
    X = as_vertices(X, "deformed shape")
    if original.shape != X.shape:
        raise OptionError(f"the original shape has {len(original)} vertices, the deformed {len(X)}")
    a, b = targets_on(original, sm)
    free = np.ones(n, dtype=bool) if active is None else as_vertex_mask(active, n, "active").copy()
    edges = np.asarray(line_edges).reshape(-1, 2) if np.size(line_edges) else np.zeros((0, 2), np.int64)
    edges = as_indices(edges, n, "line_edges", width=2)
    t = np.asarray(line_t, float).ravel()
    if len(t) != len(edges):
        raise OptionError(f"line_t: expected {len(edges)} values (one per line point), got {len(t)}")
    bound = valid_bindings(original, F, edges, t)  # points off their edge (subdivided, edited) are not held
    C = rows_matrix(*edge_rows(edges[bound], t[bound]), n)
    res = optimize_on(X, sm, a, b, weight=free.astype(float), pinned=np.nonzero(~free)[0], points=(C, C @ X),
                      reference=original, k_conf=k_conf, k_tangent=k_tangent, **options)
    if (~bound).any():
        res.warnings.append(f"{int((~bound).sum())} line points without a valid mesh binding are not held")
    return res
