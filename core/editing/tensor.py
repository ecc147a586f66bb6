"""Discrete principal curvatures as smooth functions of the positions, with exact gradients.

Per vertex v, the Cohen-Steiner & Morvan (2003) normal-cycle tensor over its one-ring edges,
divided by the barycentric vertex area and projected onto the tangent plane of the
(area-weighted) vertex normal N_v:

    T_v = 1 / A_v * sum_{e ∋ v} beta_e / (2 |e|) e e^T,     M_v = P_v T_v P_v,  P = I - N N^T

with beta_e the signed dihedral angle (convex > 0). The non-zero eigenvalues of M_v are the
principal curvatures (convex-positive). The per-vertex curvature energy

    E_v = A_v [(k1 - a)^2 + (k2 - b)^2] = A_v [q - (a + b) s - (a - b) d + a^2 + b^2]

uses the invariants s = tr M = k1 + k2, q = tr M^2 = k1^2 + k2^2, d = sqrt(2 q - s^2) = k1 - k2,
so no eigen-decomposition is differentiated, and with P = I - N N^T they need no projection:

    s = tr T - N.TN,     q = tr T^2 - 2 |TN|^2 + (N.TN)^2.

Vectors are held as (3, k) arrays (one contiguous row per coordinate) and symmetric 3x3
tensors as (6, k) arrays (xx, yy, zz, xy, xz, yz). Every quantity
is built from face cross products m_f = (x1 - x0) x (x2 - x0), edge vectors and dihedral
angles, whose gradients are assembled in closed form and scattered with bincounts (no Python
loop over elements).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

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

    @classmethod
    def build(cls, F: np.ndarray, n: int) -> CurvatureTopology:
        F = np.asarray(F, np.int64)
        m = len(F)
        he_from = F.ravel()
        he_to = np.roll(F, -1, axis=1).ravel()
        he_opp = np.roll(F, -2, axis=1).ravel()
        he_face = np.repeat(np.arange(m), 3)
        # twins: half-edges with the same undirected key and opposite directions
        key = np.minimum(he_from, he_to) * n + np.maximum(he_from, he_to)
        order = np.argsort(key, kind="stable")
        sk = key[order]
        i = np.flatnonzero(sk[1:] == sk[:-1])
        p, q = order[i], order[i + 1]
        ok = he_from[p] == he_to[q]
        p, q = p[ok], q[ok]
        fwd = he_from[p] < he_to[p]
        h = np.where(fwd, p, q)  # each interior edge once, as x0 < x1, in vertex order
        t = np.where(fwd, q, p)
        return cls(F=F, e0=he_from[h], e1=he_to[h], o2=he_opp[h], o3=he_opp[t], f1=he_face[h], f2=he_face[t], n=n)

    @property
    def corners(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The three corner-index columns of F, contiguous."""
        if not hasattr(self, "_corners"):
            self._corners = tuple(np.ascontiguousarray(self.F[:, k]) for k in range(3))
        return self._corners


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross products of (3, k) arrays (written row by row into one buffer)."""
    out = np.empty_like(a)
    tmp = np.empty(a.shape[1])
    for i, j, k in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
        np.multiply(a[j], b[k], out=out[i])
        np.multiply(a[k], b[j], out=tmp)
        out[i] -= tmp
    return out


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _take(A: np.ndarray, idx: np.ndarray) -> np.ndarray:
    """Columns idx of a (c, n) array."""
    return np.take(A, idx, axis=1)


def _scatter(idx: np.ndarray, vals: np.ndarray, n: int) -> np.ndarray:
    """(c, n): sums of the columns of vals (c, k) by target index."""
    out = np.empty((len(vals), n))
    for i, row in enumerate(vals):
        out[i] = np.bincount(idx, row, n)
    return out


def _unit(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    nrm = np.sqrt(_dot(v, v))
    return v / np.maximum(nrm, 1e-300), nrm


def _sym_outer(c: np.ndarray, e: np.ndarray) -> np.ndarray:
    """(6, k): c e e^T."""
    x, y, z = e
    out = np.empty((6, e.shape[1]))
    cx, cy = c * x, c * y
    np.multiply(cx, x, out=out[0])
    np.multiply(cy, y, out=out[1])
    np.multiply(c * z, z, out=out[2])
    np.multiply(cx, y, out=out[3])
    np.multiply(cx, z, out=out[4])
    np.multiply(cy, z, out=out[5])
    return out


def _sym_matvec(S: np.ndarray, v: np.ndarray) -> np.ndarray:
    """S v for (6, k) symmetric S and (3, k) v."""
    out = np.empty_like(v)
    tmp = np.empty(v.shape[1])
    for i, (p, q, r) in enumerate(((0, 3, 4), (3, 1, 5), (4, 5, 2))):
        np.multiply(S[p], v[0], out=out[i])
        out[i] += np.multiply(S[q], v[1], out=tmp)
        out[i] += np.multiply(S[r], v[2], out=tmp)
    return out


def face_cross(Xt: np.ndarray, corners: tuple[np.ndarray, np.ndarray, np.ndarray]
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(m_f, a, b), each (3, m): m_f = a x b with a = x1 - x0, b = x2 - x0; Xt is X.T (3, n) and
    ``corners`` the three corner-index columns of the faces (CurvatureTopology.corners)."""
    c0, c1, c2 = corners
    x0 = _take(Xt, c0)
    a = _take(Xt, c1) - x0
    b = _take(Xt, c2) - x0
    return _cross(a, b), a, b


def scatter_face_cross_grad(Gt: np.ndarray, topo: CurvatureTopology, a: np.ndarray, b: np.ndarray,
                            gm: np.ndarray) -> None:
    """Add d(gm . m_f)/dX (d/da (gm . a x b) = b x gm) into Gt (3, n)."""
    ga = _cross(b, gm)
    gb = _cross(gm, a)
    n = Gt.shape[1]
    c0, c1, c2 = topo.corners
    for c in range(3):
        Gt[c] += np.bincount(c1, ga[c], n) + np.bincount(c2, gb[c], n) - np.bincount(c0, ga[c] + gb[c], n)


def _parts(Xt: np.ndarray, topo: CurvatureTopology, fc=None) -> dict:
    """Everything the curvatures and their gradient are built from (see the module docstring)."""
    n = topo.n
    m, a, b = face_cross(Xt, topo.corners) if fc is None else fc
    mu, mlen = _unit(m)
    c0, c1, c2 = topo.corners
    third = mlen / 6.0  # face area / 3
    Av = np.bincount(c0, third, n) + np.bincount(c1, third, n) + np.bincount(c2, third, n)
    nv = _scatter(c0, m, n) + _scatter(c1, m, n) + _scatter(c2, m, n)
    N, nlen = _unit(nv)
    e = _take(Xt, topo.e1) - _take(Xt, topo.e0)
    elen = np.sqrt(_dot(e, e))
    eu = e / elen
    n1, n2 = _take(mu, topo.f1), _take(mu, topo.f2)
    sinb = _dot(_cross(n1, n2), eu)
    cosb = _dot(n1, n2)
    beta = np.arctan2(sinb, cosb)
    E6 = _sym_outer(beta / (2.0 * elen), e)
    W = _scatter(topo.e0, E6, n) + _scatter(topo.e1, E6, n)
    T = W / np.maximum(Av, 1e-300)
    TN = _sym_matvec(T, N)
    tau = _dot(N, TN)
    trT2 = T[0] ** 2 + T[1] ** 2 + T[2] ** 2 + 2 * (T[3] ** 2 + T[4] ** 2 + T[5] ** 2)
    s = T[0] + T[1] + T[2] - tau
    q = trT2 - 2 * _dot(TN, TN) + tau * tau
    return dict(m=m, a=a, b=b, mu=mu, mlen=mlen, Av=Av, N=N, nlen=nlen, e=e, eu=eu, elen=elen, n1=n1, n2=n2,
                sinb=sinb, cosb=cosb, beta=beta, T=T, TN=TN, tau=tau, s=s, q=q)


def tensor_curvatures(X: np.ndarray, topo: CurvatureTopology) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Principal curvatures (k1 >= k2) (n,) and barycentric vertex areas (n,) of X (n, 3)."""
    p = _parts(np.ascontiguousarray(np.asarray(X, float).T), topo)
    s, q = p["s"], p["q"]
    d = np.sqrt(np.maximum(2 * q - s * s, 0.0))
    return 0.5 * (s + d), 0.5 * (s - d), p["Av"]


def curvature_energy(X: np.ndarray, topo: CurvatureTopology, a: np.ndarray, b: np.ndarray,
                     weight: np.ndarray, *, eps: float = 1e-12, smooth: bool = False,
                     delta: float | None = None, face_cross_t=None,
                     extra_face_grad: np.ndarray | None = None, transposed: bool = False) -> tuple[float, np.ndarray]:
    """Curvature energy and its exact gradient (n, 3); ``a`` >= ``b`` the target principal
    curvatures, ``weight`` selects/weights vertices.

    ``smooth=False`` (default): E = sum_v w_v A_v [(k1 - a)^2 + (k2 - b)^2] (Zhou et al. eq. 4),
    whose d = k1 - k2 = sqrt(2q - s^2) has a kink at umbilics. ``smooth=True`` writes the
    same quantity as 1/2 [(s - s*)^2 + (d - d*)^2] and replaces the second square by
    (d^2 - d*^2)^2 / (4 d*^2 + delta): identical to second order wherever the target is not
    umbilic, polynomial in the tensor everywhere (no kink on spheres and flat regions).
    ``transposed``: X is given, and the gradient returned, as (3, n). ``face_cross_t``: the
    caller's face_cross of X; ``extra_face_grad`` (3, m): a caller's dE/dm_f added before the one
    scatter to the vertices (e.g. the conformal term's area gradient).

    Back-propagation: with f_s, f_q the partials of E_v, the tensor gradient is
    dE/dT = f_s P + f_q (2T - 2(T N N^T + N N^T T) + 2 tau N N^T), tau = N.TN,
    dE/dN = -2 f_s TN - 4 f_q (T TN - tau TN), and <dE/dT, T> = f_s s + 2 f_q q.
    """
    Xt = X if transposed else np.ascontiguousarray(np.asarray(X, float).T)
    p = _parts(Xt, topo, face_cross_t)
    s, q, T, N, TN, tau, Av = p["s"], p["q"], p["T"], p["N"], p["TN"], p["tau"], p["Av"]
    if smooth:
        D = 2 * q - s * s
        Ds = (a - b) ** 2
        if delta is None:
            delta = (0.1 * float(np.median(np.abs(a) + np.abs(b)))) ** 2 + 1e-300
        den = 4 * Ds + delta
        Ev = 0.5 * (s - (a + b)) ** 2 + 0.5 * (D - Ds) ** 2 / den
        r = (D - Ds) / den
        fs, fq = (s - (a + b)) - 2 * s * r, 2 * r
    else:
        d = np.sqrt(np.maximum(2 * q - s * s, 0.0) + eps)
        Ev = q - (a + b) * s - (a - b) * d + a * a + b * b
        fs, fq = -(a + b) + (a - b) * s / d, 1.0 - (a - b) / d
    E = float(np.sum(weight * Av * Ev))  # not np.dot: no BLAS (see engine.py)
    n = topo.n
    wA = weight * Av
    gs, gq = wA * fs, wA * fq
    Aclip = np.maximum(Av, 1e-300)
    # dE/dW = dE/dT / A (6, n); dE/dA through T = -(g_s s + 2 g_q q) / A, plus w E_v
    u, v = gs / Aclip, gq / Aclip
    v2, v4 = 2 * v, 4 * v
    Nx, Ny, Nz = N
    Tx, Ty, Tz = TN
    c_nn = v2 * tau - u
    GW = np.stack([u + v2 * T[0] - v4 * Tx * Nx + c_nn * Nx * Nx,
                   u + v2 * T[1] - v4 * Ty * Ny + c_nn * Ny * Ny,
                   u + v2 * T[2] - v4 * Tz * Nz + c_nn * Nz * Nz,
                   v2 * (T[3] - Tx * Ny - Ty * Nx) + c_nn * Nx * Ny,
                   v2 * (T[4] - Tx * Nz - Tz * Nx) + c_nn * Nx * Nz,
                   v2 * (T[5] - Ty * Nz - Tz * Ny) + c_nn * Ny * Nz])
    gA = -(gs * s + 2 * gq * q) / Aclip + weight * Ev
    gN = -2 * gs * TN - 4 * gq * (_sym_matvec(T, TN) - tau * TN)
    # W_v = sum_e beta/(2|e|) e e^T over the edges at v: Gamma_e = GW_i + GW_j
    e, eu, elen, beta = p["e"], p["eu"], p["elen"], p["beta"]
    Gam = _take(GW, topo.e0) + _take(GW, topo.e1)
    Gamma_e = _sym_matvec(Gam, e)
    ge = _dot(e, Gamma_e)
    grad_e = (beta / elen) * Gamma_e - (beta * ge / (2 * elen**3)) * e
    G = _scatter(topo.e1, grad_e, n) - _scatter(topo.e0, grad_e, n)
    dbeta = ge / (2 * elen)
    # beta = atan2((n1 x n2).e_hat, n1.n2) with n2 = cos n1 + sin (e_hat x n1): on the unit
    # sphere dbeta/dn1 = -(e_hat x n1), dbeta/dn2 = e_hat x n2, tangent to it already
    n1, n2 = p["n1"], p["n2"]
    mu, mlen = p["mu"], p["mlen"]
    mc = mlen.shape[0]
    gmu = _scatter(topo.f2, dbeta * _cross(eu, n2), mc) - _scatter(topo.f1, dbeta * _cross(eu, n1), mc)
    # unit face normals: d mu = (I - mu mu^T) dm / |m| (gmu is tangent);  A_v = sum_f |m_f| / 6
    c0, c1, c2 = topo.corners
    gAf = (np.take(gA, c0) + np.take(gA, c1) + np.take(gA, c2)) / 6.0
    inv = 1.0 / np.maximum(mlen, 1e-300)
    gm = gmu * inv + gAf * mu
    # vertex normals N = nv / |nv|, nv = sum_f m_f
    gnv = (gN - _dot(gN, N) * N) / np.maximum(p["nlen"], 1e-300)
    gm += _take(gnv, c0) + _take(gnv, c1) + _take(gnv, c2)
    if extra_face_grad is not None:
        gm += extra_face_grad
    scatter_face_cross_grad(G, topo, p["a"], p["b"], gm)
    return E, (G if transposed else np.ascontiguousarray(G.T))
