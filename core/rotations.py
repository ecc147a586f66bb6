"""Batched closest rotations (the ARAP local step) without a Python loop or LAPACK per matrix.

For S (n, 3, 3) the rotation maximising tr(R^T S)... more precisely the R in SO(3) that
minimises sum_j w_j |x_j - R v_j|^2 for S = sum_j w_j x_j v_j^T, is R = U diag(1, 1, det) V^T
from S = U Sigma V^T (Kabsch / Sorkine & Alexa 2007, §3). Here V and Sigma^2 come from cyclic
Jacobi sweeps on S^T S vectorised over the batch, U's first two columns from S V (Gram-Schmidt)
and u3 = u1 x u2, v3 = v1 x v2, which yields det(R) = +1 directly and stays well defined for
rank-2 S (flat neighbourhoods).
"""

from __future__ import annotations

import numpy as np

__all__ = ["closest_rotations", "sym_eig3"]


def sym_eig3(A: np.ndarray, sweeps: int = 5) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues (n, 3), descending, and eigenvectors (n, 3, 3) (columns) of symmetric A.

    Cyclic Jacobi (Numerical Recipes §11.1) on structure-of-arrays copies of the entries, so
    every update is one contiguous vector operation over the batch.
    """
    a = {(i, j): np.ascontiguousarray(A[:, i, j]) for i in range(3) for j in range(i, 3)}
    n = len(A)
    one, zero = np.ones(n), np.zeros(n)
    v = {(i, j): (one.copy() if i == j else zero.copy()) for i in range(3) for j in range(3)}

    def get(i, j):
        return a[(i, j)] if i <= j else a[(j, i)]

    def put(i, j, x):
        a[(i, j) if i <= j else (j, i)] = x

    with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
        for _ in range(sweeps):
            for p, q, r in ((0, 1, 2), (0, 2, 1), (1, 2, 0)):
                apq = get(p, q)
                theta = (get(q, q) - get(p, p)) / (2.0 * apq)
                t = np.sign(theta) / (np.abs(theta) + np.sqrt(theta * theta + 1.0))
                t = np.where(theta == 0, 1.0, t)
                t = np.where(np.isfinite(theta), t, 0.0)  # apq == 0: nothing to rotate
                c = 1.0 / np.sqrt(t * t + 1.0)
                s = t * c
                put(p, p, get(p, p) - t * apq)
                put(q, q, get(q, q) + t * apq)
                put(p, q, zero)
                arp, arq = get(r, p), get(r, q)
                put(r, p, c * arp - s * arq)
                put(r, q, s * arp + c * arq)
                for k in range(3):
                    vp, vq = v[(k, p)], v[(k, q)]
                    v[(k, p)] = c * vp - s * vq
                    v[(k, q)] = s * vp + c * vq
    lam = np.stack([a[(0, 0)], a[(1, 1)], a[(2, 2)]], axis=1)
    V = np.stack([np.stack([v[(i, j)] for j in range(3)], axis=1) for i in range(3)], axis=1)
    order = np.argsort(-lam, axis=1)
    lam = np.take_along_axis(lam, order, axis=1)
    V = np.take_along_axis(V, order[:, None, :], axis=2)
    return lam, V


def _unit(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    nrm = np.linalg.norm(x, axis=1)
    return x / np.maximum(nrm, 1e-300)[:, None], nrm


def closest_rotations(S: np.ndarray) -> np.ndarray:
    """R (n, 3, 3) in SO(3) maximising tr(R^T S) for each S (n, 3, 3)."""
    lam, V = sym_eig3(np.einsum("nki,nkj->nij", S, S))
    v1, v2 = V[:, :, 0], V[:, :, 1]
    v3 = np.cross(v1, v2)
    B1 = np.einsum("nij,nj->ni", S, v1)
    B2 = np.einsum("nij,nj->ni", S, v2)
    u1, s1 = _unit(B1)
    B2 = B2 - np.einsum("ni,ni->n", u1, B2)[:, None] * u1
    u2, s2 = _unit(B2)
    scale = np.maximum(s1, 1e-300)
    rank1 = s2 <= 1e-12 * scale
    if np.any(rank1):  # any unit vector orthogonal to u1 completes the frame
        a = np.where(np.abs(u1[rank1, :1]) < 0.6, [[1.0, 0, 0]], [[0, 1.0, 0]])
        u2[rank1] = _unit(np.cross(u1[rank1], a))[0]
    zero = s1 <= 1e-300
    u3 = np.cross(u1, u2)
    U = np.stack([u1, u2, u3], axis=2)
    Vm = np.stack([v1, v2, v3], axis=2)
    R = np.einsum("nik,njk->nij", U, Vm)
    R[zero] = np.eye(3)
    return R
