"""Curve points <-> mesh: barycentric constraint rows.

A line point on edge (a, b) at t gives the row ``(1 - t) V'[a] + t V'[b] = p`` (two non-zeros,
never snapped to a vertex). A point without an edge binding is projected onto the rest surface
and bound to the triangle it lands on with its three barycentric weights.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.spatial import cKDTree

__all__ = ["stack_lines", "edge_rows", "closest_points_on_triangles", "bind_to_surface", "rows_matrix",
           "valid_bindings", "edge_keys", "BINDING_TOL"]

#: a binding's point may lie this far (in h) from its stored rest position and still count as bound
BINDING_TOL = 0.05


def stack_lines(lines) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The points of many lines (records with ``points``, ``edges``, ``t``) as one set:
    (points (p, 3), edges (p, 2), t (p,), line index of every point (p,))."""
    lines = list(lines)
    if not lines:
        return np.zeros((0, 3)), np.zeros((0, 2), np.int64), np.zeros(0), np.zeros(0, np.int64)
    return (np.concatenate([ln.points for ln in lines]), np.concatenate([ln.edges for ln in lines]),
            np.concatenate([ln.t for ln in lines]), np.repeat(np.arange(len(lines)), [len(ln.t) for ln in lines]))


def edge_rows(edges: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(p, 2) vertex indices and (p, 2) weights ``(1 - t, t)`` of edge-bound points."""
    t = np.asarray(t, dtype=np.float64)
    return np.asarray(edges, dtype=np.int64), np.stack([1.0 - t, t], axis=1)


def rows_matrix(idx: np.ndarray, w: np.ndarray, n: int) -> sp.csr_matrix:
    """Sparse (p, n) matrix with row r = sum_k w[r, k] e_{idx[r, k]}."""
    p, k = idx.shape
    return sp.csr_matrix((w.ravel(), (np.repeat(np.arange(p), k), idx.ravel())), shape=(p, n))


def closest_points_on_triangles(P: np.ndarray, A: np.ndarray, B: np.ndarray, C: np.ndarray):
    """Closest points of P (q, 3) on triangles (A, B, C) (q, 3 each), vectorised (Ericson,
    "Real-Time Collision Detection" §5.1.5). Returns (points (q, 3), barycentrics (q, 3))."""
    ab, ac, ap = B - A, C - A, P - A
    d1, d2 = np.einsum("ij,ij->i", ab, ap), np.einsum("ij,ij->i", ac, ap)
    bp = P - B
    d3, d4 = np.einsum("ij,ij->i", ab, bp), np.einsum("ij,ij->i", ac, bp)
    cp = P - C
    d5, d6 = np.einsum("ij,ij->i", ab, cp), np.einsum("ij,ij->i", ac, cp)
    va = d3 * d6 - d5 * d4
    vb = d5 * d2 - d1 * d6
    vc = d1 * d4 - d3 * d2
    q = len(P)
    bary = np.zeros((q, 3))
    done = np.zeros(q, dtype=bool)

    def put(mask, w):
        m = mask & ~done
        bary[m] = w[m] if w.ndim == 2 else w
        done[m] = True

    one = np.ones(q)
    zero = np.zeros(q)
    put((d1 <= 0) & (d2 <= 0), np.stack([one, zero, zero], 1))
    put((d3 >= 0) & (d4 <= d3), np.stack([zero, one, zero], 1))
    put((d6 >= 0) & (d5 <= d6), np.stack([zero, zero, one], 1))
    with np.errstate(divide="ignore", invalid="ignore"):
        v = d1 / (d1 - d3)
        put((vc <= 0) & (d1 >= 0) & (d3 <= 0), np.stack([1 - v, v, zero], 1))
        w = d2 / (d2 - d6)
        put((vb <= 0) & (d2 >= 0) & (d6 <= 0), np.stack([1 - w, zero, w], 1))
        u = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        put((va <= 0) & (d4 - d3 >= 0) & (d5 - d6 >= 0), np.stack([zero, 1 - u, u], 1))
        den = va + vb + vc
        v = vb / den
        w = vc / den
        put(np.ones(q, dtype=bool), np.stack([1 - v - w, v, w], 1))
    bary = np.nan_to_num(bary)
    X = bary[:, :1] * A + bary[:, 1:2] * B + bary[:, 2:] * C
    return X, bary


def bind_to_surface(V: np.ndarray, F: np.ndarray, P: np.ndarray, *, candidates: int = 16):
    """Project points P (q, 3) onto the triangle mesh (V, F).

    Candidate triangles are the ``candidates`` nearest by centroid; returns (face (q,),
    vertex indices (q, 3), barycentric weights (q, 3), distance (q,)).
    """
    P = np.asarray(P, dtype=np.float64).reshape(-1, 3)
    cen = V[F].mean(axis=1)
    k = min(candidates, len(F))
    _, cand = cKDTree(cen).query(P, k=k)
    cand = cand.reshape(len(P), k)
    q = len(P)
    Pr = np.repeat(P, k, axis=0)
    f = cand.ravel()
    X, bary = closest_points_on_triangles(Pr, V[F[f, 0]], V[F[f, 1]], V[F[f, 2]])
    d = np.linalg.norm(X - Pr, axis=1).reshape(q, k)
    best = np.argmin(d, axis=1)
    sel = np.arange(q) * k + best
    face = f[sel]
    return face, F[face], bary[sel], d[np.arange(q), best]


def edge_keys(F: np.ndarray, n: int) -> np.ndarray:
    """Sorted unique keys ``a * n + b`` (a < b) of the edges of the triangles F."""
    F = np.asarray(F, np.int64)
    he = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])
    return np.unique(he.min(axis=1) * n + he.max(axis=1))


def valid_bindings(V: np.ndarray, F: np.ndarray, edges: np.ndarray, t: np.ndarray, rest: np.ndarray | None = None,
                   *, h: float | None = None, tol: float = BINDING_TOL,
                   mesh_keys: np.ndarray | None = None) -> np.ndarray:
    """(p,) bool: the points whose binding (edge (a, b), t) can be trusted.

    Bound means: a != b, both are vertices, (a, b) is an edge of the triangles F, t is finite and
    in [0, 1], and (when ``rest`` is given) the bound point (1 - t) V[a] + t V[b] lies within
    ``tol * h`` (plus float32 rounding of the stored rest) of ``rest``. Anything else, e.g.
    points Blender interpolated when subdividing a curve, drawn or hand-edited points, is not
    bound and gets projected onto the surface instead. ``mesh_keys``: :func:`edge_keys` of F,
    when the caller keeps them (the deformation's rest-mesh record does).
    """
    n = len(V)
    E = np.asarray(edges, np.int64).reshape(-1, 2)
    t = np.asarray(t, np.float64).ravel()
    a, b = E.min(axis=1), E.max(axis=1)
    ok = (a != b) & (a >= 0) & (b < n) & np.isfinite(t) & (t >= 0.0) & (t <= 1.0)
    if not ok.any():
        return ok
    F = np.asarray(F, np.int64)
    if mesh_keys is None:
        mesh_keys = edge_keys(F, n)
    keys = a[ok] * n + b[ok]
    pos = np.clip(np.searchsorted(mesh_keys, keys), 0, len(mesh_keys) - 1)
    ok[np.flatnonzero(ok)] = mesh_keys[pos] == keys
    if rest is not None and ok.any():
        if h is None:
            h = float(np.mean(np.linalg.norm(V[F[:, 0]] - V[F[:, 1]], axis=1)))
        R = np.asarray(rest, np.float64).reshape(-1, 3)
        i = np.flatnonzero(ok)
        ti = t[i, None]
        P = (1.0 - ti) * V[E[i, 0]] + ti * V[E[i, 1]]
        slack = tol * h + 8 * np.finfo(np.float32).eps * np.abs(R[i]).max(axis=1)
        ok[i] = np.linalg.norm(P - R[i], axis=1) <= slack
    return ok
