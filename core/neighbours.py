"""Fixed-size vertex neighbourhoods gathered by rings (for the jet fits)."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

__all__ = ["ring_neighbourhoods"]


def ring_neighbourhoods(
    V: np.ndarray, A: sp.csr_matrix, k: int, *, max_rings: int = 8, coverage: float = 0.98
) -> tuple[np.ndarray, np.ndarray]:
    """The ``k`` Euclidean-nearest vertices among each vertex's topological rings.

    Rings grow (``R <- R @ (I + A)``) until ``coverage`` of the vertices have at least ``k``
    candidates, or ``max_rings`` is reached. Restricting candidates to rings keeps the
    neighbourhood on the same sheet of a thin part, which a plain k-d tree would not.

    Returns
    -------
    idx : (n, k) int64 neighbour indices, the vertex itself first.
    valid : (n, k) bool, False where a vertex's rings hold fewer than ``k`` vertices.
    """
    n = V.shape[0]
    step = (A + sp.identity(n, dtype=bool, format="csr")).tocsr()
    step.data[:] = True
    R = step
    for _ in range(max_rings - 1):
        counts = np.diff(R.indptr)
        if np.mean(counts >= k) >= coverage:
            break
        R = (R @ step).tocsr()
        R.data[:] = True
    counts = np.diff(R.indptr)
    lmax = int(counts.max())
    # pad the rows to a dense (n, lmax) candidate table
    rows = np.repeat(np.arange(n), counts)
    pos = np.arange(R.indices.size) - np.repeat(R.indptr[:-1], counts)
    cand = np.zeros((n, lmax), dtype=np.int64)
    ind = R.indices.astype(np.int64)
    cand[rows, pos] = ind
    diff = np.take(V, ind, axis=0) - np.take(V, rows, axis=0)
    d2 = np.full((n, lmax), np.inf)
    d2[rows, pos] = np.einsum("ij,ij->i", diff, diff)
    kk = min(k, lmax)
    if lmax > kk:
        part = np.argpartition(d2, kk - 1, axis=1)[:, :kk]
    else:
        part = np.broadcast_to(np.arange(lmax), (n, lmax)).copy()
    pd = np.take_along_axis(d2, part, axis=1)
    order = np.argsort(pd, axis=1, kind="stable")
    part = np.take_along_axis(part, order, axis=1)
    idx = np.take_along_axis(cand, part, axis=1)
    valid = np.isfinite(np.take_along_axis(pd, order, axis=1))
    if kk < k:
        idx = np.concatenate([idx, np.repeat(idx[:, :1], k - kk, axis=1)], axis=1)
        valid = np.concatenate([valid, np.zeros((n, k - kk), dtype=bool)], axis=1)
    idx[~valid] = np.arange(n)[:, None].repeat(k, axis=1)[~valid]
    return idx, valid
