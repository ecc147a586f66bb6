"""Per-element quantities and index sets of triangle meshes.

Face normals and areas, the undirected edge list, vertex adjacency, one-ring growth, the
vertices of a face set and the sub-mesh they span, and chaining a set of edges into a path.
Conventions as in ``prepare``: ``F`` (m, 3) int64, ``E`` (k, 2) int64 with ``E[:, 0] < E[:, 1]``.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ..errors import CrestlineError

__all__ = ["corner_angles", "face_cross_products", "face_normal_dots", "face_normal_dots_t", "face_normals_areas",
           "face_edges", "chain_edges", "vertices_of", "interior_vertices", "submesh", "grow_rings", "vertex_adjacency"]


CHUNK = 4096  # faces per block of elementwise work: its temporaries (32 KB a row) are reused from
#: the heap and stay in cache, where whole-mesh temporaries are fresh pages every call (measured at
#: 63k faces: 1.9 ms in blocks against 9-12 ms in one piece)


def _block_cross(Vt: np.ndarray, c0: np.ndarray, c1: np.ndarray, c2: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(x1 - x0) x (x2 - x0) of the faces with corners c0, c1, c2, coordinates from Vt (3, n):
    the products and sums of ``np.cross``."""
    p0, p1, p2 = (np.take(Vt, c, axis=1) for c in (c0, c1, c2))
    u, w = p1 - p0, p2 - p0
    return u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]


def face_cross_products(V: np.ndarray, F: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The three components (each (m,)) of (x1 - x0) x (x2 - x0) per face: twice the area times
    the unit normal. Structure of arrays, in blocks of ``CHUNK`` faces."""
    Vt = np.ascontiguousarray(np.asarray(V, float).T)
    F = np.asarray(F)
    out = np.empty((3, len(F)))
    for s in range(0, len(F), CHUNK):
        f = F[s:s + CHUNK]
        out[:, s:s + CHUNK] = _block_cross(Vt, f[:, 0], f[:, 1], f[:, 2])
    return out[0], out[1], out[2]


def face_normal_dots(V: np.ndarray, F: np.ndarray, N: np.ndarray) -> np.ndarray:
    """(m,) N_f . ((x1 - x0) x (x2 - x0)) per face, in blocks: its sign tells whether a face still
    faces along N."""
    return face_normal_dots_t(np.asarray(V, float).T, np.asarray(F).T, np.asarray(N).T)


def face_normal_dots_t(Vt: np.ndarray, Ft: np.ndarray, Nt: np.ndarray) -> np.ndarray:
    """``face_normal_dots`` from the transposed arrays Vt (3, n), Ft (3, m) and Nt (3, m): rows
    read contiguously (callers that repeat F and N, like the live preview, keep them transposed;
    20 % faster than strided columns at 63k faces, the same products). One thread: on two, the
    pool's start-up cost more than it saved at 63k faces (2.6 against 1.6 ms). The products are
    taken in the precision of Vt and Nt (float32 inputs: float32 results)."""
    Vt, Ft, Nt = np.ascontiguousarray(Vt), np.ascontiguousarray(Ft), np.ascontiguousarray(Nt)
    m = Ft.shape[1]
    out = np.empty(m, np.result_type(Vt, Nt))
    for s in range(0, m, CHUNK):
        cx, cy, cz = _block_cross(Vt, *Ft[:, s:s + CHUNK])
        n = Nt[:, s:s + CHUNK]
        out[s:s + CHUNK] = n[0] * cx + n[1] * cy + n[2] * cz
    return out


def face_normals_areas(V: np.ndarray, F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit face normals (m, 3) (right-hand rule on the corner order) and face areas (m,).

    Structure of arrays: the same products and sums as ``np.cross`` and ``np.linalg.norm`` (bit
    for bit), 2.5x faster at 60k faces."""
    c = np.stack(face_cross_products(V, F), axis=1)
    dbl = np.sqrt(c[:, 0] * c[:, 0] + c[:, 1] * c[:, 1] + c[:, 2] * c[:, 2])
    with np.errstate(invalid="ignore", divide="ignore"):
        N = c / dbl[:, None]
    N[dbl == 0] = 0.0
    return N, 0.5 * dbl


def corner_angles(X: np.ndarray, F: np.ndarray) -> np.ndarray:
    """(m, 3) interior angle of every triangle corner, in degrees (structure-of-arrays, no BLAS)."""
    Xt = np.ascontiguousarray(np.asarray(X, float).T)
    P = [np.take(Xt, np.ascontiguousarray(F[:, k]), axis=1) for k in range(3)]
    E = [P[(k + 1) % 3] - P[k] for k in range(3)]  # E[k]: corner k -> k + 1
    L = [np.sqrt(np.sum(e * e, axis=0)) for e in E]
    out = np.empty((len(F), 3))
    for k in range(3):  # the angle at corner k between E[k] and -E[k - 1]
        c = -np.sum(E[k] * E[k - 1], axis=0) / np.maximum(L[k] * L[k - 1], 1e-300)
        out[:, k] = np.degrees(np.arccos(np.clip(c, -1, 1)))
    return out


def face_edges(F: np.ndarray) -> np.ndarray:
    """(k, 2) unique undirected edges of the triangles F, ``E[:, 0] < E[:, 1]``."""
    he = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])
    return np.unique(np.sort(he, axis=1), axis=0)


def chain_edges(edges: np.ndarray) -> tuple[np.ndarray, bool]:
    """Vertex order of a set of edges forming one simple path or loop: (vertices, closed).

    Raises CrestlineError when the edges branch, are empty or form several pieces."""
    E = np.asarray(edges, np.int64).reshape(-1, 2)
    if len(E) == 0:
        raise CrestlineError("no edge is selected: select an edge path")
    verts, inv = np.unique(E, return_inverse=True)
    inv = inv.reshape(-1, 2)
    deg = np.bincount(inv.ravel(), minlength=len(verts))
    if deg.max() > 2:
        raise CrestlineError("the selected edges branch: select a single edge path")
    nbr = [[] for _ in verts]
    for a, b in inv:  # one pass over the selected path (a handful of edges), not a mesh loop
        nbr[a].append(b)
        nbr[b].append(a)
    ends = np.flatnonzero(deg == 1)
    closed = len(ends) == 0
    order, prev = [int(ends[0]) if len(ends) else 0], -1
    while True:
        nxt = [v for v in nbr[order[-1]] if v != prev]
        if not nxt or (closed and nxt[0] == order[0]):
            break
        prev = order[-1]
        order.append(nxt[0])
    if len(order) != len(verts):
        raise CrestlineError("the selected edges form several pieces: select a single edge path")
    return verts[order], closed


def vertices_of(F: np.ndarray, faces: np.ndarray, n: int) -> np.ndarray:
    """(n,) bool: the vertices of the faces selected by ``faces`` (bool mask or indices)."""
    out = np.zeros(n, dtype=bool)
    out[np.asarray(F)[faces].ravel()] = True
    return out


def interior_vertices(F: np.ndarray, faces: np.ndarray, n: int) -> np.ndarray:
    """(n,) bool: vertices all of whose faces are selected by the bool mask ``faces``."""
    faces = np.asarray(faces, bool)
    return vertices_of(F, faces, n) & ~vertices_of(F, ~faces, n)


def submesh(F: np.ndarray, faces: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """(vertex indices used by the selected faces, those faces re-indexed to them)."""
    Fk = np.asarray(F)[faces]
    sub = np.flatnonzero(vertices_of(Fk, slice(None), n))
    loc = np.zeros(n, np.int64)
    loc[sub] = np.arange(len(sub))
    return sub, loc[Fk]


def grow_rings(F: np.ndarray, mask: np.ndarray, rings: int = 1) -> np.ndarray:
    """(n,) bool: ``mask`` grown by ``rings`` one-rings (vertices sharing a triangle)."""
    out = np.asarray(mask, bool).copy()
    for _ in range(rings):
        out[F[out[F].any(axis=1)].ravel()] = True
    return out


def vertex_adjacency(F: np.ndarray, n: int) -> sp.csr_matrix:
    """Symmetric (n, n) 0/1 float adjacency of the triangles' vertices."""
    he = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])
    A = sp.coo_matrix((np.ones(len(he)), (he[:, 0], he[:, 1])), shape=(n, n)).tocsr()
    return ((A + A.T) > 0).astype(float).tocsr()
