"""Discrete principal curvatures as smooth functions of the positions, with exact gradients.

Per vertex v, the Cohen-Steiner & Morvan (2003) normal-cycle tensor over its one-ring edges,
divided by the barycentric vertex area and projected onto the tangent plane of the
(area-weighted) vertex normal N_v:

    T_v = 1 / A_v * sum_{e ∋ v} beta_e / (2 |e|) e e^T,     M_v = P_v T_v P_v,  P = I - N N^T

with beta_e the signed dihedral angle (convex > 0). The non-zero eigenvalues of M_v are the
principal curvatures (convex-positive). The per-vertex curvature energy

    E_v = A_v [(k1 - a)^2 + (k2 - b)^2] = A_v [q - (a + b) s - (a - b) d + a^2 + b^2]

uses the invariants s = tr M = k1 + k2, q = tr M^2 = k1^2 + k2^2, d = sqrt(2 q - s^2) = k1 - k2,
so no eigen-decomposition is differentiated. Every quantity is built from face cross products
m_f = (x1 - x0) x (x2 - x0), edge vectors and dihedral angles, whose gradients are assembled
in closed form and scattered with sparse products (no Python loop over elements).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

__all__ = ["CurvatureTopology", "tensor_curvatures", "curvature_energy"]


@dataclass
class CurvatureTopology:
    """Index structure for interior edges: edge (x0 -> x1) with opposite vertices x2 (face f1 =
    (x0, x1, x2) as oriented) and x3 (face f2 = (x1, x0, x3))."""

    F: np.ndarray
    e0: np.ndarray
    e1: np.ndarray
    o2: np.ndarray
    o3: np.ndarray
    f1: np.ndarray
    f2: np.ndarray
    n: int
    face_to_vertex: sp.csr_matrix  # (n, m) with ones: sums over incident faces
    edge_to_vertex: sp.csr_matrix  # (n, k) with ones at both ends of every interior edge

    @classmethod
    def build(cls, F: np.ndarray, n: int) -> CurvatureTopology:
        F = np.asarray(F, np.int64)
        m = len(F)
        he_from = F.ravel()
        he_to = np.roll(F, -1, axis=1).ravel()
        he_opp = np.roll(F, -2, axis=1).ravel()
        he_face = np.repeat(np.arange(m), 3)
        key = he_from * n + he_to
        rkey = he_to * n + he_from
        order = np.argsort(key)
        pos = np.searchsorted(key[order], rkey)
        pos = np.clip(pos, 0, len(key) - 1)
        twin = order[pos]
        has = key[twin] == rkey
        first = has & (he_from < he_to)  # each interior edge once
        h = np.nonzero(first)[0]
        t = twin[h]
        f2v = sp.csr_matrix((np.ones(3 * m), (F.ravel(), he_face)), shape=(n, m))
        k = len(h)
        e2v = sp.csr_matrix((np.ones(2 * k), (np.concatenate([he_from[h], he_to[h]]), np.tile(np.arange(k), 2))),
                            shape=(n, k))
        return cls(F=F, e0=he_from[h], e1=he_to[h], o2=he_opp[h], o3=he_opp[t], f1=he_face[h], f2=he_face[t],
                   n=n, face_to_vertex=f2v, edge_to_vertex=e2v)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product of (k, 3) arrays (faster than np.cross for this shape)."""
    out = np.empty_like(a)
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out


def _take(A: np.ndarray, idx: np.ndarray) -> np.ndarray:
    return np.take(A, idx, axis=0)


def _face_cross(X, F):
    x0 = _take(X, F[:, 0])
    a = _take(X, F[:, 1]) - x0
    b = _take(X, F[:, 2]) - x0
    return _cross(a, b), a, b


def _scatter_face_cross_grad(G, F, a, b, gm):
    """Add d(gm . m_f)/dX for m_f = a x b, a = x1 - x0, b = x2 - x0, into G (n, 3)."""
    ga = _cross(b, gm)  # d(gm . (a x b))/da = b x gm
    gb = _cross(gm, a)
    n = len(G)
    for k, g in ((1, ga), (2, gb), (0, -(ga + gb))):
        for c in range(3):
            G[:, c] += np.bincount(F[:, k], g[:, c], minlength=n)


def _unit(v):
    nrm = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.maximum(nrm, 1e-300), nrm[..., 0]


def tensor_curvatures(X: np.ndarray, topo: CurvatureTopology, *, with_parts: bool = False):
    """Principal curvatures (k1 >= k2) (n,), vertex areas (n,) and, with ``with_parts``, the
    intermediate quantities the gradient needs."""
    F = topo.F
    m, a, b = _face_cross(X, F)
    mu, mlen = _unit(m)
    Af = 0.5 * mlen
    Av = (topo.face_to_vertex @ Af) / 3.0
    nv = topo.face_to_vertex @ m
    N, nlen = _unit(nv)
    # dihedral angles of interior edges
    e = _take(X, topo.e1) - _take(X, topo.e0)
    eu, elen = _unit(e)
    n1, n2 = _take(mu, topo.f1), _take(mu, topo.f2)
    sinb = np.einsum("ij,ij->i", _cross(n1, n2), eu)
    cosb = np.einsum("ij,ij->i", n1, n2)
    beta = np.arctan2(sinb, cosb)
    c = beta / (2.0 * elen)
    ce = c[:, None] * e
    E3 = (ce[:, :, None] * e[:, None, :]).reshape(-1, 9)
    W = (topo.edge_to_vertex @ E3).reshape(-1, 3, 3)
    T = W / np.maximum(Av, 1e-300)[:, None, None]
    P = np.eye(3)[None] - N[:, :, None] * N[:, None, :]
    M = P @ T @ P
    s = np.trace(M, axis1=1, axis2=2)
    q = np.einsum("nij,nij->n", M, M)
    d = np.sqrt(np.maximum(2 * q - s * s, 0.0))
    k1, k2 = 0.5 * (s + d), 0.5 * (s - d)
    if not with_parts:
        return k1, k2, Av
    parts = dict(m=m, a=a, b=b, mu=mu, mlen=mlen, Af=Af, Av=Av, nv=nv, N=N, nlen=nlen, e=e, eu=eu, elen=elen,
                 n1=n1, n2=n2, sinb=sinb, cosb=cosb, beta=beta, W=W, T=T, P=P, M=M, s=s, q=q, d=d)
    return k1, k2, Av, parts


def curvature_energy(X: np.ndarray, topo: CurvatureTopology, a: np.ndarray, b: np.ndarray,
                     weight: np.ndarray, *, eps: float = 1e-12, smooth: bool = False,
                     delta: float | None = None) -> tuple[float, np.ndarray]:
    """Curvature energy and its exact gradient (n, 3); ``a`` >= ``b`` the target principal
    curvatures, ``weight`` selects/weights vertices.

    ``smooth=False`` (default): E = sum_v w_v A_v [(k1 - a)^2 + (k2 - b)^2] (Zhou et al. eq. 4),
    whose d = k1 - k2 = sqrt(2q - s^2) has a kink at umbilics. ``smooth=True`` writes the
    same quantity as 1/2 [(s - s*)^2 + (d - d*)^2] and replaces the second square by
    (d^2 - d*^2)^2 / (4 d*^2 + delta): identical to second order wherever the target is not
    umbilic, polynomial in the tensor everywhere (no kink on spheres and flat regions).
    """
    k1, k2, Av, p = tensor_curvatures(X, topo, with_parts=True)
    s, q, M, T, P, N = p["s"], p["q"], p["M"], p["T"], p["P"], p["N"]
    I3 = np.eye(3)[None]
    if smooth:
        D = 2 * q - s * s
        Ds = (a - b) ** 2
        if delta is None:
            delta = (0.1 * float(np.median(np.abs(a) + np.abs(b)))) ** 2 + 1e-300
        den = 4 * Ds + delta
        Ev = 0.5 * (s - (a + b)) ** 2 + 0.5 * (D - Ds) ** 2 / den
        GM = (s - (a + b))[:, None, None] * I3 + ((D - Ds) / den)[:, None, None] * (4 * M - 2 * s[:, None, None] * I3)
    else:
        d = np.sqrt(np.maximum(2 * q - s * s, 0.0) + eps)
        Ev = q - (a + b) * s - (a - b) * d + a * a + b * b
        GM = (2 * M - (a + b)[:, None, None] * I3 - ((a - b) / d)[:, None, None] * (2 * M - s[:, None, None] * I3))
    E = float(np.sum(weight * Av * Ev))
    n = topo.n
    G = np.zeros((n, 3))
    wA = weight * Av
    GM *= wA[:, None, None]
    # M = P T P
    GT = P @ GM @ P
    Y = GM @ P @ T + T @ P @ GM
    Ys = 0.5 * (Y + Y.transpose(0, 2, 1))
    gN = -2.0 * np.einsum("nij,nj->ni", Ys, N)
    # T = W / A : dE/dW = GT / A, dE/dA (through T) = -<GT, T> / A ; plus the weight's A_v: weight * Ev
    Aclip = np.maximum(Av, 1e-300)
    GW = GT / Aclip[:, None, None]
    gA = -np.einsum("nij,nij->n", GT, T) / Aclip + weight * Ev
    # W = sum_e beta/(2|e|) e e^T over edges at both ends: Gamma_e = GW_i + GW_j
    e, eu, elen, beta = p["e"], p["eu"], p["elen"], p["beta"]
    Gam = (topo.edge_to_vertex.T @ GW.reshape(-1, 9)).reshape(-1, 3, 3)
    Gamma_e = np.einsum("nij,nj->ni", Gam, e)
    ge = np.einsum("ni,ni->n", e, Gamma_e)
    grad_e = (beta / elen)[:, None] * Gamma_e - (beta * ge / (2 * elen**3))[:, None] * e
    for c in range(3):
        G[:, c] += np.bincount(topo.e1, grad_e[:, c], n) - np.bincount(topo.e0, grad_e[:, c], n)
    dbeta = ge / (2 * elen)
    # beta = atan2((n1 x n2).e_hat, n1.n2): dbeta/dn1 = cos (n2 x e_hat) - sin n2, dbeta/dn2 = cos (e_hat x n1) - sin n1
    n1, n2, sinb, cosb = p["n1"], p["n2"], p["sinb"], p["cosb"]
    gn1 = dbeta[:, None] * (cosb[:, None] * _cross(n2, eu) - sinb[:, None] * n2)
    gn2 = dbeta[:, None] * (cosb[:, None] * _cross(eu, n1) - sinb[:, None] * n1)
    mu, mlen = p["mu"], p["mlen"]
    m_count = len(topo.F)
    gmu = np.zeros((m_count, 3))
    for c in range(3):
        gmu[:, c] += np.bincount(topo.f1, gn1[:, c], m_count) + np.bincount(topo.f2, gn2[:, c], m_count)
    # unit face normals: d mu = (I - mu mu^T) dm / |m|
    gm = (gmu - np.einsum("ij,ij->i", gmu, mu)[:, None] * mu) / np.maximum(mlen, 1e-300)[:, None]
    # vertex areas A_v = sum_f |m_f| / 6 over incident faces
    gm += (topo.face_to_vertex.T @ gA / 6.0)[:, None] * mu
    # vertex normals N = nv / |nv|, nv = sum_f m_f
    nlen = p["nlen"]
    gnv = (gN - np.einsum("ij,ij->i", gN, N)[:, None] * N) / np.maximum(nlen, 1e-300)[:, None]
    gm += topo.face_to_vertex.T @ gnv
    _scatter_face_cross_grad(G, topo.F, p["a"], p["b"], gm)
    return E, G
