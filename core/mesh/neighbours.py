"""Fixed-size vertex neighbourhoods for the jet fits: gathered by rings, or spread wide over a
sample of the vertices (for float32 positions on dense meshes)."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.spatial import cKDTree

from ..parallel import blocks, map_blocks

__all__ = ["ring_neighbourhoods", "spread_neighbourhoods", "sample_mask"]


def _nearest_in_rows(V: np.ndarray, R: sp.csr_matrix, s0: int, s1: int, k: int):
    """The k nearest candidates of rows s0..s1 of the candidate matrix R (padded with self)."""
    ptr = R.indptr[s0:s1 + 1]
    ind = R.indices[ptr[0]:ptr[-1]].astype(np.int64)
    counts = np.diff(ptr)
    nr = s1 - s0
    lmax = int(counts.max())
    # slot of every candidate in the padded (nr, lmax) tables, as flat indices (one 1-D scatter)
    flat = np.arange(ind.size) + np.repeat(np.arange(nr) * lmax - (ptr[:-1] - ptr[0]), counts)
    cand = np.zeros((nr, lmax), dtype=np.int64)
    cand.ravel()[flat] = ind
    diff = np.take(V, ind, axis=0) - np.repeat(V[s0:s1], counts, axis=0)
    d2 = np.full((nr, lmax), np.inf)
    d2.ravel()[flat] = np.einsum("ij,ij->i", diff, diff)
    kk = min(k, lmax)
    if lmax > kk:
        part = np.argpartition(d2, kk - 1, axis=1)[:, :kk]
    else:
        part = np.broadcast_to(np.arange(lmax), (nr, lmax))
    idx = np.take_along_axis(cand, part, axis=1)
    valid = np.isfinite(np.take_along_axis(d2, part, axis=1))
    if kk < k:
        idx = np.concatenate([idx, np.repeat(idx[:, :1], k - kk, axis=1)], axis=1)
        valid = np.concatenate([valid, np.zeros((nr, k - kk), dtype=bool)], axis=1)
    idx = np.where(valid, idx, np.arange(s0, s1)[:, None])
    return idx, valid


def ring_neighbourhoods(
    V: np.ndarray, A: sp.csr_matrix, k: int, *, max_rings: int = 8, coverage: float = 0.98,
    chunk: int = 8192, walls: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """The ``k`` Euclidean-nearest vertices among each vertex's topological rings.

    Rings grow (``R <- R @ (I + A)``) until ``coverage`` of the vertices on an edge have at
    least ``k`` candidates, or ``max_rings`` is reached. Restricting candidates to rings keeps the
    neighbourhood on the same sheet of a thin part, which a plain k-d tree would not.
    ``walls`` (n,) bool marks vertices the rings reach but do not grow through (the vertices of
    sharp creases): a neighbourhood then stays on its own smooth patch of a CAD part, while a
    wall vertex's own rings grow as usual.

    Returns
    -------
    idx : (n, k) int64 neighbour indices (the vertex itself among them, in no particular order).
    valid : (n, k) bool, False where a vertex's rings hold fewer than ``k`` vertices.
    """
    n = V.shape[0]
    step = (A + sp.identity(n, dtype=bool, format="csr")).tocsr()
    step.data[:] = True
    R = step
    if walls is not None and walls.any():  # wall rows only keep themselves: growth stops there
        keep = sp.diags((~walls).astype(np.int8), format="csr")
        step = (keep @ step + sp.diags(walls.astype(np.int8), format="csr")).tocsr()
        step.data[:] = True
    # vertices in no edge (unreferenced) never gather k candidates: the coverage counts the others
    linked = np.diff(A.indptr) > 0
    for _ in range(max_rings - 1):
        counts = np.diff(R.indptr)[linked]
        if not len(counts) or np.mean(counts >= k) >= coverage:
            break
        R = (R @ step).tocsr()
        R.data[:] = True
    idx = np.empty((n, k), dtype=np.int64)
    valid = np.empty((n, k), dtype=bool)
    slices = blocks(n, chunk)  # row blocks keep the padded tables cache-sized, on THREADS threads
    for sl, (i, v) in zip(slices, map_blocks(lambda sl: _nearest_in_rows(V, R, sl.start, sl.stop, k), slices),
                          strict=True):
        idx[sl], valid[sl] = i, v
    return idx, valid


FACING = 0.5  # cos 60 deg: the least normal agreement of a spread neighbour with its centre


def sample_mask(n: int, fraction: float) -> np.ndarray:
    """(n,) bool: a fixed pseudo-random ``fraction`` of the vertex indices (the splitmix64 hash
    of the index: the same mesh always gets the same sample, and no pattern of the vertex order,
    e.g. the rows of a grid, aliases with it)."""
    x = np.arange(n, dtype=np.uint64) * np.uint64(0x9E3779B97F4A7C15)
    x ^= x >> np.uint64(30)
    x *= np.uint64(0xBF58476D1CE4E5B9)
    x ^= x >> np.uint64(27)
    x *= np.uint64(0x94D049BB133111EB)
    x ^= x >> np.uint64(31)
    return (x >> np.uint64(11)) < np.uint64(fraction * 2.0**53)


def spread_neighbourhoods(
    V: np.ndarray, N: np.ndarray, k: int, fraction: float, *, labels: np.ndarray | None = None,
    chunk: int = 16384,
) -> tuple[np.ndarray, np.ndarray]:
    """Each vertex and its ``k - 1`` nearest usable vertices among a sample of ``fraction`` of them.

    The same k points then span a radius 1/sqrt(fraction) times wider than the k nearest: a
    degree-4 jet's third derivatives carry the positions' rounding divided by about r^3 sqrt(k),
    so the rounding's effect drops by fraction^-1.5 at the same cost per fit. Candidates whose
    vertex normal ``N`` turns more than 60 degrees from the centre's (the other sheet of a thin
    part, the far side of a sharp crease, which the k-d tree does not see) are not used, nor,
    with ``labels`` (n,) (connected parts), candidates of another part; a part too small to
    give 4 k samples takes all its vertices into the sample.

    Returns ``(idx, valid)`` as :func:`ring_neighbourhoods` does.
    """
    n = len(V)
    keep = sample_mask(n, fraction)
    if labels is not None:
        small = np.bincount(labels)[labels] * fraction < 4 * k
        keep |= small
    sample = np.flatnonzero(keep)
    if len(sample) < k:
        raise ValueError(f"a sample of {len(sample)} vertices cannot give {k} neighbours")
    tree = cKDTree(V[sample])
    idx = np.empty((n, k), dtype=np.int64)
    valid = np.empty((n, k), dtype=bool)

    spare = min(len(sample), (3 * (k - 1)) // 2)  # half as many again, for those left out

    def block(sl: slice):
        _, j = tree.query(V[sl], spare)
        nb = sample[j]
        own = np.arange(sl.start, sl.stop)[:, None]
        ok = (nb != own) & (np.einsum("ijc,ic->ij", N[nb], N[sl]) > FACING)
        if labels is not None:
            ok &= labels[nb] == labels[sl, None]
        first = np.argsort(~ok, axis=1, kind="stable")[:, : k - 1]  # the nearest usable ones
        nb, ok = np.take_along_axis(nb, first, axis=1), np.take_along_axis(ok, first, axis=1)
        return np.concatenate([own, np.where(ok, nb, own)], axis=1), np.concatenate(
            [np.ones((len(own), 1), bool), ok], axis=1)

    slices = blocks(n, chunk)
    for sl, (i, v) in zip(slices, map_blocks(block, slices), strict=True):
        idx[sl], valid[sl] = i, v
    return idx, valid
