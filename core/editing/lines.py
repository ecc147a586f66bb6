"""Curvature edits around one feature line (Zhou et al. 2011, §3.1): sharpen, blur, erase.

The band is the set of vertices within ``width`` mean edge lengths of the line; the optimised
area is the band plus a ``halo``; everything farther is pinned. Targets (from the tensor
estimator on the current shape) change inside the band with a smooth cos^2 fall-off phi(d):

* sharpen: k_own' = k_own (1 + (s - 1) phi)   (kmax for a ridge, kmin for a valley)
* blur:    targets = phi-blend of the band's curvatures smoothed by ``passes`` umbrella passes
* erase:   targets harmonic inside the band, interpolated from the band border, so no extremum
           of the line's curvature remains
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.sparse import csgraph
from scipy.spatial import cKDTree

from ..errors import CrestlineError, NoLinesError, OptionError
from ..mesh import face_edges, vertex_adjacency
from ..mesh.cleaning import SolverMesh, solver_mesh
from ..validation import as_points
from .engine import OptimizeResult, optimize_on, target_curvatures, targets_on

__all__ = ["FEATURE_OPS", "add_feature", "feature_targets", "edit_feature"]

FEATURE_OPS = ("sharpen", "blur", "erase")
SHEET_SLACK = 1.5  # graph distance over geodesic distance allowed before a vertex counts as another sheet


def band_distance(X: np.ndarray, F: np.ndarray, points: np.ndarray, h: float, reach: float) -> np.ndarray:
    """(n,) distance of every vertex to the line points, in h, measured on the surface's own sheet.

    The value is the straight distance to the nearest point (smooth, as the band's falloff needs),
    but only for vertices that the mesh connects to the line within ``SHEET_SLACK * reach`` h of
    edge-graph distance (Dijkstra from the vertices nearest to the points); every other vertex is
    at infinity. So a band never reaches through a thin part (an ear, a fin, a lip) to the other
    side, which is near in space but far along the surface."""
    P = np.asarray(points, float)
    d_space, _ = cKDTree(P).query(X)
    seeds = np.unique(cKDTree(X).query(P)[1])
    E = face_edges(F)
    w = np.linalg.norm(X[E[:, 0]] - X[E[:, 1]], axis=1)
    G = sp.coo_matrix((w, (E[:, 0], E[:, 1])), shape=(len(X), len(X))).tocsr()
    d_graph = csgraph.dijkstra(G, directed=False, indices=seeds, min_only=True, limit=SHEET_SLACK * reach * h + h)
    return np.where(np.isfinite(d_graph), d_space / h, np.inf)


def feature_targets(X, F, line_points, kind: str, op: str, *, s: float = 2.0, width: float = 3.0,
                    passes: int = 10, h: float | None = None, reach: float | None = None,
                    sm: SolverMesh | None = None):
    """(a, b, band distance in h, phi) for an edit of the line (``kind`` "ridge" or "valley");
    ``sm``: (X, F) already through ``solver_mesh``."""
    if op not in FEATURE_OPS:
        raise OptionError(f"op must be one of {', '.join(FEATURE_OPS)}, not {op!r}")
    if width <= 0:
        raise OptionError("the band width must be > 0")
    n = len(X)
    if h is None:
        h = float(np.mean(np.linalg.norm(X[F[:, 0]] - X[F[:, 1]], axis=1)))
    d = band_distance(X, F, line_points, h, width + 3.0 if reach is None else reach)
    phi = np.where(d < width, np.cos(0.5 * np.pi * np.clip(d / width, 0, 1)) ** 2, 0.0)
    k1, k2 = target_curvatures(X, F) if sm is None else targets_on(X, sm)
    own = k1 if kind == "ridge" else k2
    band = d < width
    if op == "sharpen":
        new_own = own * (1 + (s - 1) * phi)
        a, b = (new_own, k2) if kind == "ridge" else (k1, new_own)
    else:
        A = vertex_adjacency(F, n)
        deg = np.maximum(np.asarray(A.sum(1)).ravel(), 1)
        if op == "blur":
            sm1, sm2 = k1.copy(), k2.copy()
            for _ in range(passes):
                sm1 = np.where(band, (A @ sm1) / deg, sm1)
                sm2 = np.where(band, (A @ sm2) / deg, sm2)
            a, b = (1 - phi) * k1 + phi * sm1, (1 - phi) * k2 + phi * sm2
        else:  # erase: harmonic fill of the band from its border
            inner = np.nonzero(band)[0]
            if len(inner) == 0:
                raise CrestlineError("the band holds no vertex: widen it")
            L = sp.diags(deg) - A
            Lii = L[inner][:, inner].tocsc()
            border = ~band
            out = []
            for k in (k1, k2):
                rhs = -(L[inner][:, np.nonzero(border)[0]] @ k[border])
                v = k.copy()
                v[inner] = spla.spsolve(Lii, rhs)
                out.append(v)
            a, b = out
    a, b = np.maximum(a, b), np.minimum(a, b)
    return a, b, d, phi


DEFAULT_WIDTH = {"sharpen": 3.0, "blur": 3.0, "erase": 8.0}


def edit_feature(X, F, line_points, kind: str, op: str, *, s: float = 2.0, width: float | None = None,
                 halo: float = 3.0, passes: int = 10, reference=None, k_conf: float = 0.1, **options) -> OptimizeResult:
    """Apply a feature-line edit and optimise the band plus halo (the rest is pinned).

    ``width`` defaults per op (DEFAULT_WIDTH, in h): erasing needs a wider band than sharpening,
    or the optimised surface keeps a weaker copy of the line (measured on a Gaussian bump)."""
    width = DEFAULT_WIDTH.get(op, 3.0) if width is None else width
    if kind not in ("ridge", "valley"):
        raise OptionError(f"kind must be 'ridge' or 'valley', not {kind!r}")
    sm = solver_mesh(X, F, f"the {op}")
    X, F = sm.X, sm.F
    line_points = as_points(line_points, "line points")
    if len(line_points) == 0:
        raise NoLinesError("the line has no points: choose a feature line with points")
    a, b, d, _ = feature_targets(X, F, line_points, kind, op, s=s, width=width, passes=passes, reach=width + halo,
                                 sm=sm)
    free = d < width + halo
    if not free.any():
        raise CrestlineError("no vertex near the line")
    return optimize_on(X, sm, a, b, weight=free.astype(float), pinned=np.nonzero(~free)[0], reference=reference,
                       k_conf=k_conf, **options)


def add_feature(X, F, curve_points, kind: str = "ridge", *, s: float = 2.0, width: float = 3.0, halo: float = 3.0,
                reference=None, k_conf: float = 0.1, **options) -> OptimizeResult:
    """Create a ridge (valley) along a drawn curve: kmax (kmin) gets a cos^2 bump of amplitude
    A = max((s - 1) * median |k| in the band, 1 / (width h)) across the curve, so that it has an
    extremum there and dominates the other curvature; targets return to the original values
    at the band border."""
    if kind not in ("ridge", "valley"):
        raise OptionError("kind must be 'ridge' or 'valley'")
    sm = solver_mesh(X, F, "the new feature")
    X, F = sm.X, sm.F
    P = as_points(np.asarray(curve_points, float).reshape(-1, 3), "drawn curve points")
    if len(P) < 2:
        raise CrestlineError("draw a curve with at least two points")
    h = float(np.mean(np.linalg.norm(X[F[:, 0]] - X[F[:, 1]], axis=1)))
    # resample the drawn polyline finely so the band is continuous
    seg = np.linalg.norm(np.diff(P, axis=0), axis=1)
    k = np.maximum(1, np.ceil(seg / (0.25 * h)).astype(int))
    dense = np.concatenate([P[i] + np.linspace(0, 1, k[i], endpoint=False)[:, None] * (P[i + 1] - P[i])
                            for i in range(len(P) - 1)] + [P[-1:]])  # one piece per drawn segment
    d = band_distance(X, F, dense, h, width + halo)
    phi = np.where(d < width, np.cos(0.5 * np.pi * np.clip(d / width, 0, 1)) ** 2, 0.0)
    k1, k2 = targets_on(X, sm)
    band = d < width
    amp = max((s - 1) * float(np.median(np.abs(np.concatenate([k1[band], k2[band]])))) if band.any() else 0.0,
              1.0 / (width * h))
    a, b = (k1 + amp * phi, k2) if kind == "ridge" else (k1, k2 - amp * phi)
    a, b = np.maximum(a, b), np.minimum(a, b)
    free = d < width + halo
    return optimize_on(X, sm, a, b, weight=free.astype(float), pinned=np.nonzero(~free)[0], reference=reference,
                       k_conf=k_conf, **options)
