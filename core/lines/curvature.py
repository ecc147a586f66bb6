"""Principal curvatures and their derivatives by degree-4 jet fitting in a Monge frame.

At every vertex the surface is written as a height function over its tangent plane, with the
height measured along the *inward* normal so that curvature is convex-positive (unit sphere: +1):

    z = 1/2 (k1 x^2 + k2 y^2) + 1/6 (b0 x^3 + 3 b1 x^2 y + 3 b2 x y^2 + b3 y^3)
        + 1/24 (c0 x^4 + 4 c1 x^3 y + 6 c2 x^2 y^2 + 4 c3 x y^3 + c4 y^4) + ...

with x along d1 (max curvature direction) and y along d2. A full bivariate polynomial of degree
4 is least-squares fitted to the K nearest ring neighbours of each vertex, twice: once in the
frame of the area-weighted vertex normal, once in the frame of the fitted normal (so the linear
terms vanish and the coefficients are Monge coefficients). From them (Cazals & Pouget 2005,
"Estimating differential quantities using polynomial fitting of osculating jets"; ridges:
Cazals & Pouget, "Topology driven algorithms for ridge extraction on meshes", 2005):

    dk1/dd1 = b0,  dk2/dd2 = b3                         (extremalities e_max, e_min)
    P1 = d2k1/dd1^2 = c0 - 3 k1^3 + 3 b1^2 / (k1 - k2)
    P2 = d2k2/dd2^2 = c4 - 3 k2^3 - 3 b2^2 / (k1 - k2)

All fits are batched over vertices: one (15 x 15) normal-equation solve per vertex, every
vertex of a chunk at once (``_spd_solve``); no Python loop over vertices.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import product

import numpy as np
import scipy.sparse as sp
from scipy.spatial import cKDTree

from ..errors import OptionError
from ..mesh import TriMesh, prepare_mesh
from ..mesh.neighbours import ring_neighbourhoods
from ..parallel import blocks, map_blocks
from ..progress import checkpoint

__all__ = ["CurvatureField", "principal_curvatures", "curvature_field", "smooth_extremality", "extremality_scale"]

# monomials x^a y^b of degree <= 4, in increasing degree
_MONO = [(a, d - a) for d in range(5) for a in range(d, -1, -1)]
_MA = np.array([m[0] for m in _MONO])
_MB = np.array([m[1] for m in _MONO])
_DEG = _MA + _MB
_COL = {m: i for i, m in enumerate(_MONO)}
PRELIM_DEGREE = 2  # the preliminary fit only sets the frame: a quadric is enough
MIN_NEIGHBOURS, MAX_NEIGHBOURS = 24, 400


@dataclass
class CurvatureField:
    """Per-vertex differential quantities, all (n,) or (n, 3) float64 in object-local units.

    ``k1 >= k2`` (1/length, convex-positive), ``d1``, ``d2`` unit principal directions,
    ``N`` unit outward normal, ``e1 = dk1/dd1`` and ``e2 = dk2/dd2`` (1/length^2), ``P1``, ``P2``
    second derivatives along the own directions (1/length^3), ``valid`` where the fit succeeded.
    """

    k1: np.ndarray
    k2: np.ndarray
    d1: np.ndarray
    d2: np.ndarray
    N: np.ndarray
    e1: np.ndarray
    e2: np.ndarray
    P1: np.ndarray
    P2: np.ndarray
    valid: np.ndarray

    @property
    def mean(self) -> np.ndarray:
        return 0.5 * (self.k1 + self.k2)

    @property
    def gaussian(self) -> np.ndarray:
        return self.k1 * self.k2


def _tangent_frames(w: np.ndarray) -> np.ndarray:
    """(n, 3, 3) orthonormal frames with rows (u, v, w) for unit vectors w."""
    a = np.where(np.abs(w[:, :1]) < 0.6, np.array([[1.0, 0, 0]]), np.array([[0, 1.0, 0]]))
    u = np.cross(w, a)
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    v = np.cross(w, u)
    return np.stack([u, v, w], axis=1)


def _monomials(degree: int) -> tuple[np.ndarray, np.ndarray]:
    m = [(a, d - a) for d in range(degree + 1) for a in range(d, -1, -1)]
    return np.array([t[0] for t in m]), np.array([t[1] for t in m])


def _spd_solve(G: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Solve the SPD systems G[i] x[i] = b[i] for a stack (n, c, c): Cholesky and both
    substitutions column by column over a (c, c, n) copy, each step one vector operation over the
    whole stack (c steps, not n; LAPACK per 15 x 15 matrix costs more in calls than in flops)."""
    A = np.ascontiguousarray(G.transpose(1, 2, 0))  # (c, c, n): A[i, j] is entry (i, j) of every matrix
    c = A.shape[0]
    L = np.zeros_like(A)
    for j in range(c):
        d = A[j, j] - np.einsum("kn,kn->n", L[j, :j], L[j, :j]) if j else A[j, j]
        L[j, j] = np.sqrt(d)
        if j + 1 < c:
            col = A[j + 1:, j] - np.einsum("ikn,kn->in", L[j + 1:, :j], L[j, :j]) if j else A[j + 1:, j]
            L[j + 1:, j] = col / L[j, j]
    y = np.ascontiguousarray(b.T)  # (c, n)
    for i in range(c):
        if i:
            y[i] -= np.einsum("kn,kn->n", L[i, :i], y[:i])
        y[i] /= L[i, i]
    for i in range(c - 1, -1, -1):
        if i < c - 1:
            y[i] -= np.einsum("kn,kn->n", L[i + 1:, i], y[i + 1:])
        y[i] /= L[i, i]
    return np.ascontiguousarray(y.T)


def _fit_jets(
    Q: np.ndarray, valid: np.ndarray, frames: np.ndarray, degree: int = 4
) -> tuple[np.ndarray, np.ndarray]:
    """Least-squares height functions of the points Q (n, K, 3, relative to the centre).

    Returns the coefficients (n, 15) of ``z = sum c_ab x^a y^b`` in each frame (zero above
    ``degree``) and a (n,) bool that is False where too few valid points were available.
    Coordinates are scaled by the neighbourhood radius before the normal equations are formed.
    """
    ma, mb = _monomials(degree)
    L = np.matmul(Q, frames.transpose(0, 2, 1))
    x, y, z = L[..., 0], L[..., 1], L[..., 2]
    r2 = np.where(valid, x * x + y * y, 0.0)
    s = np.sqrt(np.max(r2, axis=1))
    ok = (valid.sum(1) >= (3 * len(ma)) // 2) & (s > 0)
    s[~ok] = 1.0
    inv = 1.0 / s[:, None]
    x = x * inv
    y = y * inv
    z = z * inv * valid
    # normal equations from power moments: G_ij = sum_k x^(a_i + a_j) y^(b_i + b_j), so one
    # (2d+1) x (2d+1) moment matrix per vertex replaces the (c x K) design matrix
    nc = len(ma)
    x, y = np.ascontiguousarray(x), np.ascontiguousarray(y)
    X = np.empty((2 * degree + 1,) + x.shape)  # power-major: every power is one contiguous block
    Y = np.empty_like(X)
    X[0] = valid
    Y[0] = 1.0
    for p in range(1, 2 * degree + 1):
        np.multiply(X[p - 1], x, out=X[p])
        np.multiply(Y[p - 1], y, out=Y[p])
    X = X.transpose(1, 0, 2)
    Y = Y.transpose(1, 0, 2)
    mom = np.matmul(X, Y.transpose(0, 2, 1)).reshape(len(x), -1)
    w = 2 * degree + 1
    G = np.take(mom, ((ma[:, None] + ma[None, :]) * w + (mb[:, None] + mb[None, :])).ravel(), axis=1)
    G = G.reshape(-1, nc, nc)
    Yz = Y[:, : degree + 1] * z[:, None, :]
    zm = np.matmul(X[:, : degree + 1], Yz.transpose(0, 2, 1)).reshape(len(x), -1)
    rhs = np.take(zm, ma * (degree + 1) + mb, axis=1)
    G[~ok] = np.eye(nc)
    rhs[~ok] = 0.0
    tr = np.trace(G, axis1=1, axis2=2)
    G.reshape(len(G), -1)[:, :: nc + 1] += (1e-12 * tr)[:, None]  # + 1e-12 tr(G) I, on the diagonal only
    c = _spd_solve(G, rhs)
    c *= s[:, None] ** (1 - (ma + mb))[None, :]
    full = np.zeros((len(c), len(_MONO)))
    full[:, [_COL[(a, b)] for a, b in zip(ma, mb, strict=True)]] = c
    return full, ok


def _sym_tensor(c: np.ndarray, order: int) -> np.ndarray:
    """The order-th derivative tensor (n, 2, ..., 2) of the polynomial part of that degree."""
    n = c.shape[0]
    T = np.zeros((n,) + (2,) * order)
    for ind in product((0, 1), repeat=order):
        b = sum(ind)  # number of y derivatives
        a = order - b
        # d^order/dx^a dy^b of c_ab x^a y^b = a! b! c_ab
        T[(slice(None),) + ind] = c[:, _COL[(a, b)]] * np.prod(range(1, a + 1)) * np.prod(range(1, b + 1))
    return T


def _contract(T: np.ndarray, *vecs: np.ndarray) -> np.ndarray:
    out = T
    for v in vecs:
        out = np.einsum("n...i,ni->n...", out, v)
    return out


def _monge(c: np.ndarray, frames: np.ndarray) -> dict[str, np.ndarray]:
    """Monge quantities from jet coefficients in a frame whose linear terms are ~0."""
    a = 2 * c[:, _COL[(2, 0)]]
    b = c[:, _COL[(1, 1)]]
    cc = 2 * c[:, _COL[(0, 2)]]
    mean = 0.5 * (a + cc)
    rad = np.sqrt((0.5 * (a - cc)) ** 2 + b * b)
    k1, k2 = mean + rad, mean - rad
    th = 0.5 * np.arctan2(2 * b, a - cc)
    e1 = np.stack([np.cos(th), np.sin(th)], axis=1)
    e2 = np.stack([-np.sin(th), np.cos(th)], axis=1)
    T3 = _sym_tensor(c, 3)
    T4 = _sym_tensor(c, 4)
    b0 = _contract(T3, e1, e1, e1)
    b1 = _contract(T3, e1, e1, e2)
    b2 = _contract(T3, e1, e2, e2)
    b3 = _contract(T3, e2, e2, e2)
    c0 = _contract(T4, e1, e1, e1, e1)
    c4 = _contract(T4, e2, e2, e2, e2)
    gap = np.maximum(k1 - k2, 1e-12 * (np.abs(k1) + np.abs(k2)) + 1e-300)
    P1 = c0 - 3 * k1**3 + 3 * b1 * b1 / gap
    P2 = c4 - 3 * k2**3 - 3 * b2 * b2 / gap
    u, v = frames[:, 0], frames[:, 1]
    d1 = e1[:, :1] * u + e1[:, 1:] * v
    d2 = e2[:, :1] * u + e2[:, 1:] * v
    return dict(k1=k1, k2=k2, d1=d1, d2=d2, e1=b0, e2=b3, P1=P1, P2=P2)


def _fit_rows(V: np.ndarray, Nv: np.ndarray, idx: np.ndarray, valid: np.ndarray, rows, ref: np.ndarray):
    """The two jet fits (degree 2 for the normal, then degree 4 in the re-centred frame) of the
    vertices ``rows`` (a slice or indices) with neighbourhoods ``idx``, ``valid`` (one row each):
    (Monge quantities, normals, ok)."""
    Q = np.take(V, idx, axis=0) - V[rows, None, :]
    w = -Nv[rows]
    good = np.linalg.norm(w, axis=1) > 0.5
    w[~good] = [0.0, 0.0, 1.0]
    fr = _tangent_frames(w)
    c, ok = _fit_jets(Q, valid, fr, degree=PRELIM_DEGREE)
    # re-centre the frame on the fitted normal: n' ~ (-c10, -c01, 1) in (u, v, w)
    g = c[:, [_COL[(1, 0)], _COL[(0, 1)]]]
    w2 = w - g[:, :1] * fr[:, 0] - g[:, 1:] * fr[:, 1]
    w2 /= np.linalg.norm(w2, axis=1, keepdims=True)
    fr2 = _tangent_frames(w2)
    c2, ok2 = _fit_jets(Q, valid, fr2)
    return _monge(c2, fr2), -w2, ok & ok2 & good & ref[rows]


def extremality_scale(mesh: TriMesh, neighbours: int = 40, sample: int = 4096) -> float:
    """The extremality's own scale, max(median |e1|, median |e2|) h^2 (scale-free), from jet fits
    at ``sample`` vertices spread over the index range, each on its ``neighbours`` nearest
    vertices: cheap at any size (no fit of the whole mesh). 0 when no fit is valid."""
    V, n = mesh.V, mesh.n_vertices
    ref = mesh.referenced()
    rows = np.unique(np.linspace(0, n - 1, min(sample, n)).astype(np.int64))
    rows = rows[ref[rows]]
    k = min(neighbours, n)
    if len(rows) == 0 or k < MIN_NEIGHBOURS:
        return 0.0
    _, idx = cKDTree(V).query(V[rows], k)
    q, _, ok = _fit_rows(V, mesh.vertex_normals(), idx, np.ones(idx.shape, bool), rows, ref)
    if not ok.any():
        return 0.0
    return max(float(np.median(np.abs(q["e1"][ok]))), float(np.median(np.abs(q["e2"][ok])))) * mesh.h**2


def curvature_field(
    mesh: TriMesh, *, neighbours: int = 40, chunk: int = 2048,
    neighbourhood: tuple[np.ndarray, np.ndarray] | None = None,
) -> CurvatureField:
    """Jet-fitted :class:`CurvatureField` of a prepared mesh (see the module docstring).

    ``neighbourhood`` may pass a precomputed :func:`ring_neighbourhoods` result. The fits run
    in blocks of ``chunk`` vertices: at 2048 a block's temporaries (about 12 MB) are reused from
    the heap, at 4096 every block faulted in fresh pages (fits 1.3-1.6x slower at 100k and 1M,
    one core; the results are the same bit for bit).
    """
    if not MIN_NEIGHBOURS <= neighbours <= MAX_NEIGHBOURS:
        raise OptionError(f"neighbours = {neighbours}: a degree-4 jet fit needs between {MIN_NEIGHBOURS} "
                          f"and {MAX_NEIGHBOURS} vertices")
    V = mesh.V
    n = len(V)
    Nv = mesh.vertex_normals()
    if neighbourhood is None:
        neighbourhood = ring_neighbourhoods(V, mesh.adjacency(), neighbours)
    idx, valid = neighbourhood
    out = {k: np.full(n, np.nan) for k in ("k1", "k2", "e1", "e2", "P1", "P2")}
    for k in ("d1", "d2", "N"):
        out[k] = np.full((n, 3), np.nan)
    ok_all = np.zeros(n, dtype=bool)
    ref = mesh.referenced()

    def fit(sl: slice) -> tuple[dict, np.ndarray, np.ndarray]:
        return _fit_rows(V, Nv, idx[sl], valid[sl], sl, ref)

    slices = blocks(n, chunk)
    for sl, (q, normal, ok) in zip(slices, map_blocks(fit, slices), strict=True):  # blocks on THREADS threads
        checkpoint(sl.start / n)
        for k, val in q.items():
            out[k][sl] = val
        out["N"][sl] = normal
        ok_all[sl] = ok
    for k in out:
        out[k][~ok_all] = np.nan
    return CurvatureField(valid=ok_all, **out)


def smooth_extremality(mesh: TriMesh, field: CurvatureField, iterations: int) -> CurvatureField:
    """Laplacian smoothing of e1, e2 over 1-rings (Zhou et al. 2011, §2.1), direction-aware.

    A neighbour's extremality enters with the sign ``sign(<d_i, d_j>)``, since e flips with its
    direction: ``e_i <- (e_i + sum_j s_ij e_j) / (1 + deg_i)``; invalid vertices do not contribute.
    """
    if iterations <= 0:
        return field
    i, j = mesh.E[:, 0], mesh.E[:, 1]
    n = mesh.n_vertices
    ok = field.valid
    res = {}
    for e_name, d_name in (("e1", "d1"), ("e2", "d2")):
        d = np.nan_to_num(getattr(field, d_name))
        s = np.sign(np.einsum("ij,ij->i", d[i], d[j]))
        s[~(ok[i] & ok[j])] = 0.0
        S = sp.coo_matrix((np.concatenate([s, s]), (np.concatenate([i, j]), np.concatenate([j, i]))),
                          shape=(n, n)).tocsr()
        deg = np.asarray(abs(S).sum(axis=1)).ravel()
        e = np.nan_to_num(getattr(field, e_name))
        for _ in range(iterations):
            e = (e + S @ e) / (1.0 + deg)
        e[~ok] = np.nan
        res[e_name] = e
    return CurvatureField(**{**field.__dict__, **res})


def principal_curvatures(vertices, faces, *, neighbours: int = 40, smoothing: int = 0) -> CurvatureField:
    """Per-vertex principal curvatures, directions, normals and derivatives of a mesh.

    Parameters
    ----------
    vertices : (n, 3) float, faces : (m, 3|4) int or a list of polygons.
    neighbours : K, the neighbourhood size of each jet fit (larger is smoother, for noise).
    smoothing : Laplacian smoothing passes applied to the extremalities e1, e2.

    Returns
    -------
    CurvatureField, indexed like ``vertices`` (unreferenced vertices are NaN, ``valid`` False).
    """
    mesh = prepare_mesh(vertices, faces)
    return smooth_extremality(mesh, curvature_field(mesh, neighbours=neighbours), smoothing)

