"""Discrete Laplacians.

Sign convention: both operators are *positive* semi-definite on functions (gpytoolbox's sign,
the opposite of libigl's ``cotmatrix``): ``(L f)_i = sum_j w_ij (f_i - f_j)`` up to the row
normalisation of the uniform one.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

__all__ = ["uniform_laplacian", "cotangent_laplacian", "cotangent_weights"]


def uniform_laplacian(n: int, E: np.ndarray) -> sp.csr_matrix:
    """``L = I - D^-1 A`` (n, n) (Hu et al. 2014, §IV; Sorkine et al. 2004): row i maps a
    vertex to its offset from the centroid of its neighbours. Isolated vertices get L_ii = 1."""
    i, j = E[:, 0], E[:, 1]
    A = sp.coo_matrix((np.ones(2 * len(i)), (np.concatenate([i, j]), np.concatenate([j, i]))), shape=(n, n))
    A = A.tocsr()
    deg = np.asarray(A.sum(axis=1)).ravel()
    inv = np.divide(1.0, deg, out=np.zeros_like(deg), where=deg > 0)
    return (sp.identity(n, format="csr") - sp.diags(inv) @ A).tocsr()


def cotangent_weights(V: np.ndarray, F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Half-edge cotangent weights: for every face corner k the edge opposite it, ``(i, j)`` and
    ``w = cot(angle at k) / 2``. Returns (IJ (3m, 2), w (3m,))."""
    F = np.asarray(F, np.int64)
    Vt = np.ascontiguousarray(np.asarray(V, np.float64).T)
    P = [np.take(Vt, np.ascontiguousarray(F[:, k]), axis=1) for k in range(3)]
    IJ, w = [], []
    for k in range(3):
        i, j = (k + 1) % 3, (k + 2) % 3
        a = P[i] - P[k]
        b = P[j] - P[k]
        cr = np.sqrt((a[1] * b[2] - a[2] * b[1]) ** 2 + (a[2] * b[0] - a[0] * b[2]) ** 2
                     + (a[0] * b[1] - a[1] * b[0]) ** 2)
        cot = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / np.maximum(cr, 1e-300)
        IJ.append(F[:, [i, j]])
        w.append(0.5 * cot)
    return np.concatenate(IJ), np.concatenate(w)


def cotangent_laplacian(V: np.ndarray, F: np.ndarray) -> sp.csr_matrix:
    """Symmetric PSD cotangent Laplacian (n, n): ``L_ij = -(cot a_ij + cot b_ij) / 2``,
    ``L_ii = -sum_j L_ij`` (the linear-FEM stiffness matrix; Pinkall & Polthier 1993)."""
    n = len(V)
    IJ, w = cotangent_weights(V, F)
    i, j = IJ[:, 0], IJ[:, 1]
    rows, vals = np.concatenate([i, j]), np.concatenate([w, w])
    W = sp.csr_matrix((vals, (rows, np.concatenate([j, i]))), shape=(n, n))
    return (sp.diags(np.bincount(rows, vals, n)) - W).tocsr()
