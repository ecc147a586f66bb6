"""Regions of a mesh bounded by feature lines.

A line point on edge (a, b) cuts the face adjacency across that edge; the regions are the
connected components of the remaining face graph. Open line ends that nearly touch another
line (within ``gap`` mean edge lengths) are joined first: every mesh edge whose midpoint lies
within h/2 of the straight gap segment is cut as well, so a region does not leak through it.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse import csgraph
from scipy.spatial import cKDTree

from ..mesh import TriMesh, prepare_mesh

__all__ = ["segment_by_lines", "cut_edges"]


def _edge_ids(mesh: TriMesh, edges: np.ndarray) -> np.ndarray:
    n = mesh.n_vertices
    key = np.sort(np.asarray(edges, np.int64).reshape(-1, 2), axis=1)
    key = key[(key[:, 0] >= 0) & (key[:, 1] < n) & (key[:, 0] != key[:, 1])]  # only edges of this mesh cut
    k = key[:, 0] * n + key[:, 1]
    ek = mesh.E[:, 0] * n + mesh.E[:, 1]
    pos = np.searchsorted(ek, k)
    pos = np.clip(pos, 0, len(ek) - 1)
    return pos[ek[pos] == k]


def _segment_distance(P: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ab = b - a
    t = np.clip(((P - a) @ ab) / max(float(ab @ ab), 1e-300), 0.0, 1.0)
    return np.linalg.norm(P - (a + t[:, None] * ab), axis=1)


def cut_edges(mesh: TriMesh, lines, gap: float = 2.0) -> np.ndarray:
    """(k,) bool over mesh.E: the edges the lines (and their closed gaps) cross."""
    cut = np.zeros(len(mesh.E), dtype=bool)
    if not lines:
        return cut
    for ln in lines:
        cut[_edge_ids(mesh, ln.edges)] = True
    # close gaps: each open end to the nearest point of any other line (or other end)
    ends, owners, partner = [], [], []
    sizes = [len(ln.points) for ln in lines]
    start = np.concatenate([[0], np.cumsum(sizes)[:-1]])
    for i, ln in enumerate(lines):
        if not ln.closed and len(ln.points) >= 2:
            ends += [ln.points[0], ln.points[-1]]
            owners += [i, i]
            partner += [start[i] + sizes[i] - 1, start[i]]  # its own other end may close it
    if ends and gap > 0:
        allp = np.concatenate([ln.points for ln in lines])
        own = np.repeat(np.arange(len(lines)), sizes)
        tree = cKDTree(allp)
        mid = 0.5 * (mesh.V[mesh.E[:, 0]] + mesh.V[mesh.E[:, 1]])
        mtree = cKDTree(mid)
        for p, o, other_end in zip(ends, owners, partner, strict=True):
            near = tree.query_ball_point(p, gap * mesh.h)
            cand = [j for j in near if own[j] != o or j == other_end]
            if not cand:
                continue
            q = allp[cand[int(np.argmin(np.linalg.norm(allp[cand] - p, axis=1)))]]
            box = mtree.query_ball_point(0.5 * (p + q), 0.5 * np.linalg.norm(q - p) + mesh.h)
            if box:
                box = np.asarray(box)
                d = _segment_distance(mid[box], p, q)
                cut[box[d <= 0.5 * mesh.h]] = True
    return cut


def _merge_small(lab: np.ndarray, ef: np.ndarray, cut: np.ndarray, min_faces: int) -> np.ndarray:
    """Merge regions of fewer than ``min_faces`` triangles (slivers where lines cross) into the
    neighbour they share most cut edges with."""
    for _ in range(3):
        sizes = np.bincount(lab)
        small = sizes < min_faces
        if not small.any() or small.all():
            break
        inner = (ef[:, 1] >= 0) & cut
        a, b = lab[ef[inner, 0]], lab[ef[inner, 1]]
        pairs = np.concatenate([np.stack([a, b], 1), np.stack([b, a], 1)])
        pairs = pairs[(pairs[:, 0] != pairs[:, 1]) & small[pairs[:, 0]]]
        if not len(pairs):
            break
        key, cnt = np.unique(pairs, axis=0, return_counts=True)
        # for every small region: the neighbour with the most shared edges (ties: the larger one)
        score = cnt * (len(lab) + 1) + sizes[key[:, 1]]
        order = np.lexsort((-score, key[:, 0]))
        key = key[order]
        first = np.concatenate([[True], key[1:, 0] != key[:-1, 0]])
        target = np.arange(len(sizes))
        target[key[first, 0]] = key[first, 1]
        lab = target[lab]
    return np.unique(lab, return_inverse=True)[1].ravel()


def segment_by_lines(vertices, faces, lines, *, gap: float = 2.0, min_faces: int = 10
                     ) -> tuple[np.ndarray, np.ndarray]:
    """Region label of every triangle and of every input polygon.

    Parameters
    ----------
    lines : sequence of objects with ``edges`` (n, 2), ``points`` (n, 3) and ``closed``
        (core.FeatureLine, or the same fields read back from a feature object).
    gap : open line ends closer than ``gap * h`` to another line are joined to it.
    min_faces : regions with fewer triangles (slivers where lines cross) join a neighbour.

    Returns
    -------
    tri_region : (m,) int labels 0..r-1 of the input's triangles (its fan triangulation: for an
        (m, 3) input, its rows), largest region first; -1 for degenerate triangles left out.
    poly_region : (P,) the label of each input polygon (that of its first kept triangle; -1 when
        all its triangles are degenerate).
    """
    mesh = prepare_mesh(vertices, faces)
    cut = cut_edges(mesh, list(lines), gap)
    ef = mesh.edge_faces
    ok = (ef[:, 1] >= 0) & ~cut
    m = len(mesh.F)
    A = sp.coo_matrix((np.ones(int(ok.sum())), (ef[ok, 0], ef[ok, 1])), shape=(m, m))
    _, lab = csgraph.connected_components(A + A.T, directed=False)
    lab = _merge_small(lab, ef, cut, min_faces)
    # relabel by decreasing size, so region 0 is the largest
    sizes = np.bincount(lab)
    order = np.argsort(-sizes, kind="stable")
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    kept_region = rank[lab]
    tri_region = np.full(mesh.n_input_triangles, -1, dtype=np.int64)
    tri_region[mesh.tri_input] = kept_region
    poly_region = np.full(mesh.n_input_polygons, -1, dtype=np.int64)
    poly_region[mesh.tri_source[::-1]] = kept_region[::-1]  # first triangle wins
    return tri_region, poly_region
