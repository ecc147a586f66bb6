"""Consistent face orientation: every interior edge traversed in opposite directions by its faces.

Per connected part (faces joined across manifold edges), a spanning forest of the face graph
is grown by one breadth-first search from a virtual root joined to one face per part; the
parity "flip relative to the part's first face" is the XOR of the edge parities along the tree
path, accumulated by pointer jumping (log depth vectorised passes, no loop over faces). A part
whose non-tree edges contradict its parities is non-orientable (a Moebius band): it is left
as it is and reported. A part that needed flips ends up outward when closed (positive signed
volume), else wound like the larger share of its input area.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse import csgraph

__all__ = ["Orientation", "orient_consistently"]


@dataclass
class Orientation:
    F: np.ndarray  # (m, 3) re-oriented triangles
    flipped: np.ndarray  # (m,) bool: triangles whose corner order was reversed
    non_orientable: np.ndarray  # (m,) bool: triangles of non-orientable parts (left as they were)
    n_parts_fixed: int  # parts that needed re-orienting


def _interior_pairs(F: np.ndarray, n: int):
    """(f0, f1, same direction) for every edge shared by exactly two triangles, and (m,) bool:
    the triangles with an edge that is not (a boundary or non-manifold edge)."""
    he = np.stack([F, np.roll(F, -1, axis=1)], axis=2).reshape(-1, 2)
    key = np.minimum(he[:, 0], he[:, 1]) * n + np.maximum(he[:, 0], he[:, 1])
    order = np.argsort(key, kind="stable")
    ks = key[order]
    starts = np.flatnonzero(np.r_[True, ks[1:] != ks[:-1]])
    counts = np.diff(np.r_[starts, len(ks)])
    two = starts[counts == 2]
    h0, h1 = order[two], order[two + 1]
    open_face = np.zeros(len(F), bool)
    open_face[order[np.repeat(counts != 2, counts)] // 3] = True
    return h0 // 3, h1 // 3, he[h0, 0] == he[h1, 0], open_face


def _signed_volumes(V: np.ndarray, F: np.ndarray, label: np.ndarray, k: int) -> np.ndarray:
    vol = np.einsum("ij,ij->i", V[F[:, 0]], np.cross(V[F[:, 1]], V[F[:, 2]])) / 6.0
    return np.bincount(label, vol, minlength=k)


def orient_consistently(V: np.ndarray, F: np.ndarray) -> Orientation:
    """Re-orient the triangles of every connected part consistently (see the module docstring)."""
    F = np.asarray(F, np.int64)
    m, n = len(F), len(V)
    f0, f1, same, open_face = _interior_pairs(F, n)
    nothing = np.zeros(m, bool)
    if not same.any():
        return Orientation(F, nothing, nothing.copy(), 0)
    G = sp.coo_matrix((np.ones(len(f0)), (f0, f1)), shape=(m, m)).tocsr()
    k, label = csgraph.connected_components(G, directed=False)
    first = np.full(k, m)
    np.minimum.at(first, label, np.arange(m))
    # virtual root m joined to the first face of every part
    rows = np.r_[f0, f1, np.full(k, m)]
    cols = np.r_[f1, f0, first]
    T = sp.coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(m + 1, m + 1)).tocsr()
    _, pred = csgraph.breadth_first_order(T, m, directed=True, return_predecessors=True)
    pred[m] = m
    parent = pred[:m].copy()
    at_root = parent == m
    parent[at_root] = np.flatnonzero(at_root)
    # parity of the tree edge (f, parent f): 1 when both traverse the shared edge the same way
    pv = np.tile(same.astype(float) + 1.0, 2)
    P = sp.coo_matrix((pv, (np.r_[f0, f1], np.r_[f1, f0])), shape=(m, m)).tocsr()
    par = np.zeros(m, bool)
    inner = ~at_root
    par[inner] = np.asarray(P[np.flatnonzero(inner), parent[inner]]).ravel() > 1.5
    anc = parent  # pointer jumping: par becomes the XOR of the parities up to the part's root
    while True:  # (a root is its own ancestor with parity 0)
        nxt = anc[anc]
        if np.array_equal(nxt, anc):
            break
        par = par ^ par[anc]
        anc = nxt
    # non-tree edges that contradict the parities mark non-orientable parts
    bad_edge = same ^ par[f0] ^ par[f1]
    bad_part = np.zeros(k, bool)
    bad_part[label[f0[bad_edge]]] = True
    needs = np.zeros(k, bool)
    needs[label[f0[same]]] = True
    fix = needs & ~bad_part
    flip = par & fix[label]
    F2 = F.copy()
    F2[flip] = F2[flip][:, ::-1]
    # final orientation of every fixed part: outward when closed, else the larger input area
    boundary = np.zeros(k, bool)  # parts with a boundary or non-manifold edge (open)
    boundary[label[open_face]] = True
    vol = _signed_volumes(V, F2, label, k)
    c = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    area = 0.5 * np.linalg.norm(c, axis=1)
    kept_area = np.bincount(label, np.where(flip, -area, area), minlength=k)
    reverse = fix & np.where(boundary, kept_area < 0, vol < 0)
    rev = reverse[label]
    F2[rev] = F2[rev][:, ::-1]
    return Orientation(F2, flip ^ rev, bad_part[label], int(fix.sum()))
