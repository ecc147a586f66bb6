"""Feature-preserving denoising by bilateral filtering of face normals (Zheng et al. 2011,
local scheme) and a vertex update that follows the filtered normals (Sun et al. 2007).

Normals, per iteration k (faces j sharing a vertex with face i):

    n_i <- normalize( sum_j A_j W_s(|c_i - c_j|) W_r(|n_i - n_j|) n_j ),
    W_s(d) = exp(-d^2 / 2 sigma_s^2) with sigma_s the mean distance of adjacent centroids,
    W_r(d) = exp(-d^2 / 2 sigma_r^2),

so normals average within a smooth part and not across a crease, where they differ by more
than sigma_r. The feature lines are guidance on top of that: two faces on either side of an
edge that a line crosses do not average at all (per-line weight 0 lets a line's edges through).
Vertices then move to the filtered normals' planes:

    x_v <- x_v + 1/|F_v| sum_{f in F_v} n_f (n_f . (c_f - x_v)),

and a closed mesh is scaled about its centroid back to its volume (the filter shrinks it by a
fraction of a percent). Each iteration is a few sparse products over the face-pair list.
"""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from functools import partial

import numpy as np
import scipy.sparse as sp

from ..mesh import TriMesh, face_normals_areas
from ..parallel import THREADS
from ..progress import checkpoint, stage

__all__ = ["SIGMA_R", "BENT_MAX", "BENT_EARLY", "BENT_EARLY_AT", "FOLDED_MAX", "bent_fraction", "filter_normals",
           "folded_faces", "follow_normals", "denoise"]

SIGMA_R = 0.35  # the range weight's width: normals differing by more (|n_i - n_j|, 0.35 ~ 20 deg) barely mix


def _face_pairs(F: np.ndarray, n: int, edge_faces: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(i, j) for every ordered pair of distinct faces that share a vertex (or, given the
    (k, 2) ``edge_faces``, an edge)."""
    if edge_faces is not None:
        ef = edge_faces[(edge_faces >= 0).all(axis=1)]
        return np.r_[ef[:, 0], ef[:, 1]].astype(np.int64), np.r_[ef[:, 1], ef[:, 0]].astype(np.int64)
    m = len(F)
    VF = sp.csr_matrix((np.ones(3 * m), (F.ravel(), np.repeat(np.arange(m), 3))), shape=(n, m))
    A = (VF.T @ VF).tocoo()
    keep = A.row != A.col
    return A.row[keep].astype(np.int64), A.col[keep].astype(np.int64)


def _barrier(mesh: TriMesh, i: np.ndarray, j: np.ndarray, cut_edges: np.ndarray | None) -> np.ndarray:
    """(pairs,) bool: the face pairs that share an edge a feature line crosses."""
    if cut_edges is None or not cut_edges.any():
        return np.zeros(len(i), bool)
    ef = mesh.edge_faces[cut_edges]
    ef = ef[(ef >= 0).all(axis=1)]
    m = len(mesh.F)
    blocked = np.unique(np.r_[ef[:, 0] * m + ef[:, 1], ef[:, 1] * m + ef[:, 0]])
    key = i * m + j
    pos = np.clip(np.searchsorted(blocked, key), 0, max(len(blocked) - 1, 0))
    return (blocked[pos] == key) if len(blocked) else np.zeros(len(i), bool)


def _neighbour_table(i: np.ndarray, j: np.ndarray, m: int) -> tuple[np.ndarray, np.ndarray]:
    """Pairs (i, j) as a padded (m, k) table of neighbours and its (m, k) validity mask."""
    order = np.argsort(i, kind="stable")
    i, j = i[order], j[order]
    counts = np.bincount(i, minlength=m)
    k = int(counts.max()) if len(counts) else 0
    slot = np.arange(len(i)) - np.repeat(np.cumsum(counts) - counts, counts)
    table = np.repeat(np.arange(m)[:, None], max(k, 1), axis=1)  # padding: the face itself, weight 0
    valid = np.zeros((m, max(k, 1)), bool)
    table[i, slot] = j
    valid[i, slot] = True
    return table, valid


def filter_normals(mesh: TriMesh, V: np.ndarray, *, iterations: int = 40, sigma_r: float = SIGMA_R,
                   cut_edges: np.ndarray | None = None, ring: str = "edge",
                   stop: tuple[int, Callable[[np.ndarray], bool]] | None = None) -> np.ndarray:
    """(m, 3) bilaterally filtered unit face normals of (V, mesh.F) (see the module docstring).

    ``stop`` = (k, test): after k iterations the normals so far go to ``test``; when it returns
    True they are returned at once (a caller that only needs a decision from them).

    ``ring`` "edge" (default: faces sharing an edge) or "vertex" (sharing a vertex: fewer
    iterations, each 4x dearer); ``cut_edges`` (k,) bool over ``mesh.E``: edges that feature
    lines cross (no averaging across them). Neighbours sit in a padded (m, k) table, so every
    iteration is k gathers and elementwise arithmetic, no sparse product."""
    F = mesh.F
    m = len(F)
    N, A = face_normals_areas(V, F)
    C = V[F].mean(axis=1)
    if ring == "edge":
        nbr, valid = _edge_neighbour_table(mesh, cut_edges)
    else:
        i, j = _face_pairs(F, len(V))
        keep = ~_barrier(mesh, i, j, cut_edges)
        nbr, valid = _neighbour_table(i[keep], j[keep], m)
    dc = C[nbr] - C[:, None, :]
    d2 = np.einsum("mkc,mkc->mk", dc, dc)
    sigma_s = float(np.sqrt(d2[valid]).mean()) if valid.any() else 1.0
    ws = np.where(valid, A[nbr] * np.exp(-d2 / (2.0 * sigma_s**2)), 0.0)
    inv = np.float32(1.0 / sigma_r**2)  # |n_i - n_j|^2 / (2 sigma_r^2) = (1 - n_i . n_j) / sigma_r^2
    # float32 structure of arrays, faces in Morton order of their centroids: the gathers stay in
    # cache and move half the bytes (measured 2.3x faster at 400k faces; normals need no more)
    order = _morton_order(C)
    rank = np.empty(m, np.int64)
    rank[order] = np.arange(m)
    nbr = np.ascontiguousarray(rank[nbr[order]].astype(np.int32).T)  # (k, m): one 1-D row per slot
    ws = np.ascontiguousarray(ws[order].astype(np.float32).T)
    Nt = [np.ascontiguousarray(N[order, c], dtype=np.float32) for c in range(3)]
    chunks = _chunks(m, THREADS)
    with ThreadPoolExecutor(len(chunks)) as pool:  # NumPy releases the GIL in these kernels
        for it in range(iterations):
            checkpoint(it / iterations)
            parts = list(pool.map(partial(_filter_step, Nt, nbr, ws, inv), chunks))
            Nt = [np.concatenate([p[c] for p in parts]) for c in range(3)]
            if stop is not None and it + 1 == stop[0] and stop[1](_unordered(Nt, order)):
                break
    return _unordered(Nt, order)


def _unordered(Nt: list[np.ndarray], order: np.ndarray) -> np.ndarray:
    """(m, 3) float64 normals in face order from the three Morton-ordered float32 rows."""
    out = np.empty((len(order), 3))
    out[order] = np.stack(Nt, axis=1)
    return out


def _edge_neighbour_table(mesh: TriMesh, cut_edges: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    """The faces across each face's edges as ``_neighbour_table`` lays out the edge pairs of
    ``_face_pairs`` (same slots, same order: the edges where the face is the first of
    ``edge_faces``, then those where it is the second, each in edge order), built from
    ``face_edges`` without a sort over all pairs. Boundary, non-manifold and cut edges are no pair."""
    F, fe, ef = mesh.F, mesh.face_edges, mesh.edge_faces
    m, k = len(F), len(ef)
    f = np.arange(m)[:, None]
    e0, e1 = ef[fe, 0], ef[fe, 1]  # (m, 3) the two faces of each of the face's edges
    ok = (e0 >= 0) & (e1 >= 0)
    if cut_edges is not None and cut_edges.any():
        ok &= ~cut_edges[fe]
    second = e1 == f
    other = np.where(second, e0, e1)
    rank = np.where(ok, second * k + fe, 2 * k + fe)  # valid slots first, in _face_pairs' order
    srt = np.argsort(rank, axis=1, kind="stable")
    nbr = np.take_along_axis(np.where(ok, other, f), srt, axis=1)
    valid = np.take_along_axis(ok, srt, axis=1)
    width = max(int(valid.sum(axis=1).max(initial=0)), 1)
    return np.ascontiguousarray(nbr[:, :width]), np.ascontiguousarray(valid[:, :width])


def _chunks(m: int, k: int) -> list[slice]:
    b = np.linspace(0, m, k + 1).astype(int)
    return [slice(int(b[i]), int(b[i + 1])) for i in range(k) if b[i + 1] > b[i]]


def _filter_step(Nt, nbr_all, ws_all, inv, sl):
    """One bilateral step for the faces ``sl``; neighbours and weights are (k, m) slot-major, so
    every operation runs over contiguous 1-D float32 arrays."""
    own = [Nt[c][sl] for c in range(3)]
    acc = [np.float32(1e-12) * own[c] for c in range(3)]
    for nbr, ws in zip(nbr_all[:, sl], ws_all[:, sl], strict=True):
        G = [np.take(Nt[c], nbr) for c in range(3)]
        w = G[0] * own[0]
        w += G[1] * own[1]
        w += G[2] * own[2]
        w -= 1.0
        w *= inv
        np.exp(w, out=w)
        w *= ws  # the weight w_ij of this slot
        for c in range(3):
            acc[c] += w * G[c]
    norm = np.sqrt(acc[0] * acc[0] + acc[1] * acc[1] + acc[2] * acc[2])
    return [a / norm for a in acc]


def _spread_bits(x: np.ndarray) -> np.ndarray:
    """10-bit integers (uint32) with two zero bits inserted after every bit (x -> Morton lanes)."""
    x = (x | (x << np.uint32(16))) & np.uint32(0x030000FF)
    x = (x | (x << np.uint32(8))) & np.uint32(0x0300F00F)
    x = (x | (x << np.uint32(4))) & np.uint32(0x030C30C3)
    return (x | (x << np.uint32(2))) & np.uint32(0x09249249)


def _morton_order(P: np.ndarray) -> np.ndarray:
    """Indices sorting the points P (m, 3) along a Z-order (Morton) curve of 10 bits an axis
    (only the memory layout depends on it: any order gives the same filtered normals)."""
    lo, hi = P.min(axis=0), P.max(axis=0)
    q = ((P - lo) / np.maximum(hi - lo, 1e-300) * 1023).astype(np.uint32)
    code = _spread_bits(q[:, 0]) | (_spread_bits(q[:, 1]) << np.uint32(1)) | (_spread_bits(q[:, 2]) << np.uint32(2))
    return np.argsort(code, kind="stable")


def follow_normals(V: np.ndarray, F: np.ndarray, N: np.ndarray, *, iterations: int = 10,
                   fixed: np.ndarray | None = None) -> np.ndarray:
    """Vertex positions whose faces take the normals N (Sun et al. 2007, eq. 8, area-weighted so
    that slivers, whose normals mean little, pull little); ``fixed`` (n,) bool vertices stay.

    With N fixed, x_v <- x_v + (b_v - M_v x_v) / sum_f A_f where M_v = sum_f A_f n_f n_f^T is
    constant and b_v = sum_f A_f n_f (n_f . c_f): per iteration two sparse products a coordinate
    (coordinates as separate 1-D arrays: scipy's one-vector product is 3x faster than its (n, 3))."""
    n = len(V)
    m = len(F)
    A = face_normals_areas(np.asarray(V, float), F)[1]
    A = A / max(float(A.mean()), 1e-300)
    rows, cols = F.ravel(), np.repeat(np.arange(m), 3)
    FV = sp.csr_matrix((np.repeat(A, 3), (rows, cols)), shape=(n, m))
    centroid = sp.csr_matrix((np.full(3 * m, 1.0 / 3.0), (cols, rows)), shape=(m, n))  # X -> c_f
    wsum = np.maximum(np.asarray(FV.sum(axis=1)).ravel(), 1e-12)
    free = np.ones(n) if fixed is None else (~np.asarray(fixed, bool)).astype(float)
    FVw = (sp.diags(free / wsum) @ FV).tocsr()  # the update's weights; fixed vertices' rows are zero
    Nt = [np.ascontiguousarray(N[:, i], dtype=float) for i in range(3)]
    # M_v / sum_f A_f (symmetric 3 x 3 per vertex), as 6 arrays
    M = {(i, j): FVw @ (Nt[i] * Nt[j]) for i in range(3) for j in range(i, 3)}
    X = [np.array(V[:, i], dtype=float) for i in range(3)]
    for it in range(iterations):
        checkpoint(it / iterations)
        s = sum((centroid @ X[i]) * Nt[i] for i in range(3))  # n_f . c_f
        disp = [FVw @ (s * Nt[i]) - sum(M[min(i, j), max(i, j)] * X[j] for j in range(3)) for i in range(3)]
        for i in range(3):
            X[i] += disp[i]
    return np.stack(X, axis=1)


def _volume(X: np.ndarray, F: np.ndarray) -> float:
    """Enclosed volume sum_f x0 . (x1 x x2) / 6 (structure of arrays)."""
    Xt = np.ascontiguousarray(np.asarray(X, float).T)
    a, b, c = (np.take(Xt, np.ascontiguousarray(F[:, k]), axis=1) for k in range(3))
    det = a[0] * (b[1] * c[2] - b[2] * c[1]) + a[1] * (b[2] * c[0] - b[0] * c[2]) + a[2] * (b[0] * c[1] - b[1] * c[0])
    return float(det.sum() / 6.0)


#: "Auto" smoothing: the largest fraction of edges whose filtered face normals still differ by
#: 5-30 degrees for which the bilateral filter is used. Measured with sigma 0.3 h noise: where
#: the filter beats the plain Laplacian (RMS to the clean surface, h): fandisk 0.016 (0.078
#: against 0.117), capped cylinder 0.001 (0.058 / 0.093), bumpy cube 0.013 (0.064 / 0.076),
#: ellipsoid 0.007, two bumps 0.007, torus 0.087 (0.054 / 0.070); where the Laplacian is
#: closer: Max Planck 0.14 (0.092 / 0.128), rocker arm 0.18 (0.095 / 0.152), rounded box 0.21
#: (0.074 / 0.205), bunny 0.21 (0.123 / 0.173), fertility 0.34 (0.087 / 0.125). A coarse
#: tessellation of a curved surface bends its normals everywhere, and the filter then keeps
#: noise as if it were features.
BENT_MAX = 0.1
#: ... and the early answer: after BENT_EARLY_AT of the default 40 iterations, a fraction above
#: BENT_EARLY is organic already (the filter stops there). Measured (bent after 20 / 40, noise 0,
#: 0.1, 0.3 h): every mesh Auto filters stays at or below 0.140 after 20 (the 6k rounded box at
#: 0.1 h: 0.140 / 0.064; fandisk, bumpy cube, capped cylinder, ellipsoid, torus, bump: at most
#: 0.062); caught at 20: rocker arm (0.245-0.299), Max Planck (0.186-0.204), bunny (0.30),
#: fertility (0.35-0.50), rounded box at 0.3 h (6k 0.280, 50k 0.236, 200k 0.20); the filleted
#: box (0.110-0.142) and the 50k rounded box at 0.1 h (0.160) run on to 40, organic there.
BENT_EARLY_AT = 20
BENT_EARLY = 0.18


def bent_fraction(mesh: TriMesh, N: np.ndarray) -> float:
    """The fraction of interior edges whose two face normals N differ by 5 to 30 degrees."""
    ef = mesh.edge_faces[(mesh.edge_faces >= 0).all(axis=1)]
    if not len(ef):
        return 0.0
    c = np.einsum("ij,ij->i", N[ef[:, 0]], N[ef[:, 1]])
    return float(np.mean((c < np.cos(np.radians(5.0))) & (c > np.cos(np.radians(30.0)))))


#: Auto: the largest fraction of triangles the filter's vertex update may fold (turn against
#: their filtered normals) for its result to be used. Long thin triangles (a CAD export's, or the
#: analytic rounded box's: a tenth of them over 47:1) have normals a small vertex move turns
#: over, and the vertices cannot follow theirs. Measured after the default 40 + 10 iterations, 0,
#: 0.1, 0.2, 0.3 h noise: rounded box 6k / 20k / 50k 0.18-3.9 % (0.1 h: 21 and 395 triangles, where
#: the plain Laplacian is also closer: RMS 0.026 against 0.036 h and 0.025 against 0.029 h);
#: fandisk, capped cylinder, bumpy cube, ellipsoid, torus, bump, roof, filleted box: at most
#: 0.055 % (fandisk at 0.3 h: 8 triangles).
FOLDED_MAX = 1e-3


def folded_faces(X: np.ndarray, F: np.ndarray, N: np.ndarray) -> int:
    """The triangles of (X, F) whose normal points against N (m, 3), their filtered normals."""
    return int(np.count_nonzero(np.einsum("ij,ij->i", face_normals_areas(X, F)[0], N) < 0))


def denoise(mesh: TriMesh, *, iterations: int = 40, sigma_r: float = SIGMA_R, vertex_iterations: int = 10,
            cut_edges: np.ndarray | None = None, keep_volume: bool = True,
            normals: np.ndarray | None = None) -> np.ndarray:
    """Filtered normals (or the given ``normals``), then vertices that follow them; a closed mesh
    keeps its volume."""
    V, F = mesh.V, mesh.F
    with stage(0.0, 0.8):
        N = normals if normals is not None else filter_normals(mesh, V, iterations=iterations, sigma_r=sigma_r,
                                                                cut_edges=cut_edges)
    used = mesh.referenced()
    with stage(0.8, 1.0):
        X = follow_normals(V, F, N, iterations=vertex_iterations, fixed=~used)
    closed = (mesh.edge_faces >= 0).all()
    if keep_volume and closed:
        v0, v1 = _volume(V, F), _volume(X, F)
        if v0 * v1 > 0:
            c = X[used].mean(axis=0)
            X[used] = c + (X[used] - c) * (v0 / v1) ** (1.0 / 3.0)
    return X
