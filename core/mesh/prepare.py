"""Triangle-mesh preparation: polygons in, a clean indexed triangle mesh with edge topology out.

Conventions: ``V`` (n, 3) float64, ``F`` (m, 3) int64 counter-clockwise seen from outside,
``E`` (k, 2) int64 unique edges with ``E[:, 0] < E[:, 1]``. ``face_edges[f, j]`` is the edge from
``F[f, j]`` to ``F[f, (j + 1) % 3]``. Non-manifold edges (more than two faces) are reported and get
no face adjacency, i.e. they behave as boundaries. Every tolerance is relative to ``h``, the mean
edge length, so nothing depends on the object's scale.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from scipy.sparse import csgraph

from ..errors import DegenerateFaceError, MeshError
from ..validation import Polygons, as_vertices, check_faces_input, face_array, usable_triangles
from .elements import face_normals_areas
from .orientation import orient_consistently

__all__ = ["TriMesh", "prepare_mesh", "triangulate_polygons"]


def triangulate_polygons(loop_vertices: np.ndarray, loop_totals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Fan-triangulate polygons given as Blender stores them.

    Parameters
    ----------
    loop_vertices : (L,) int, the vertex of every face corner, polygon after polygon.
    loop_totals : (P,) int, the corner count of every polygon (each >= 3).

    Returns
    -------
    F : (m, 3) int64 triangles ``(v0, vi, vi+1)``; m = sum(loop_totals - 2).
    tri_poly : (m,) int64, the polygon each triangle came from.
    """
    loop_vertices = np.asarray(loop_vertices, dtype=np.int64).ravel()
    totals = np.asarray(loop_totals, dtype=np.int64).ravel()
    if np.any(totals < 3):
        raise MeshError(f"{int(np.sum(totals < 3))} polygons have fewer than 3 corners")
    if totals.sum() != loop_vertices.size:
        raise MeshError("loop_totals does not add up to the number of loop vertices")
    starts = np.concatenate(([0], np.cumsum(totals)[:-1]))
    ntri = totals - 2
    tri_poly = np.repeat(np.arange(totals.size), ntri)
    # index of the triangle inside its polygon: 0 .. ntri-1
    first = np.concatenate(([0], np.cumsum(ntri)[:-1]))
    k = np.arange(tri_poly.size) - np.repeat(first, ntri)
    base = starts[tri_poly]
    F = np.stack(
        [loop_vertices[base], loop_vertices[base + k + 1], loop_vertices[base + k + 2]], axis=1
    )
    return F, tri_poly


@dataclass
class TriMesh:
    """An indexed triangle mesh with the topology the algorithms need."""

    V: np.ndarray
    F: np.ndarray
    E: np.ndarray
    face_edges: np.ndarray
    edge_faces: np.ndarray
    tri_source: np.ndarray
    h: float
    bbox_size: float
    n_nonmanifold_edges: int = 0
    n_dropped_faces: int = 0
    n_unreferenced: int = 0
    warnings: list[str] = field(default_factory=list)
    n_input_triangles: int = 0  # triangles of the input's fan triangulation
    n_input_polygons: int = 0
    tri_input: np.ndarray | None = None  # (m,) the input triangle each kept triangle is

    @property
    def n_vertices(self) -> int:
        return int(self.V.shape[0])

    def vertex_normals(self) -> np.ndarray:
        """Area-weighted outward vertex normals (n, 3); zero for unreferenced vertices."""
        Nf, A = face_normals_areas(self.V, self.F)
        w = Nf * A[:, None]
        idx = self.F.ravel()
        N = np.stack(
            [np.bincount(idx, weights=np.repeat(w[:, k], 3), minlength=self.n_vertices) for k in range(3)],
            axis=1,
        )
        n = np.linalg.norm(N, axis=1)
        ok = n > 0
        N[ok] /= n[ok, None]
        return N

    def adjacency(self) -> sp.csr_matrix:
        """Symmetric vertex adjacency (n, n) bool from the edges (non-manifold edges included)."""
        n = self.n_vertices
        i, j = self.E[:, 0], self.E[:, 1]
        A = sp.coo_matrix(
            (np.ones(2 * len(i), dtype=bool), (np.concatenate([i, j]), np.concatenate([j, i]))), shape=(n, n)
        )
        return A.tocsr()

    def parts(self) -> tuple[int, np.ndarray]:
        """(count, (n,) label) of the connected parts over the edges (an unreferenced vertex is a
        part of its own)."""
        k, label = csgraph.connected_components(self.adjacency(), directed=False)
        return int(k), label

    def referenced(self) -> np.ndarray:
        """(n,) bool: vertices used by at least one face."""
        r = np.zeros(self.n_vertices, dtype=bool)
        r[self.F.ravel()] = True
        return r


def _as_faces(faces) -> tuple[np.ndarray, np.ndarray]:
    """Triangles and their source polygon from an (m, 3|4) array, a list of polygons or ``Polygons``."""
    if isinstance(faces, Polygons):
        return triangulate_polygons(np.asarray(faces.corners, np.int64), np.asarray(faces.sizes, np.int64))
    A = face_array(faces)
    if A is not None and A.shape[1] >= 3:
        F = A.astype(np.int64, copy=False)
        if F.shape[1] == 3:
            return F, np.arange(len(F))
        totals = np.full(len(F), F.shape[1])
        return triangulate_polygons(F.ravel(), totals)
    polys = [np.asarray(p, dtype=np.int64).ravel() for p in faces]
    if not polys:
        return np.zeros((0, 3), np.int64), np.zeros(0, np.int64)
    totals = np.array([len(p) for p in polys])
    return triangulate_polygons(np.concatenate(polys), totals)


def _edge_topology(F: np.ndarray, n: int):
    """(E (k, 2), face_edges (m, 3), edge_faces (k, 2), non-manifold count, any interior edge
    traversed the same way by its two faces)."""
    m = len(F)
    he = np.stack([F, np.roll(F, -1, axis=1)], axis=2).reshape(-1, 2)  # (3m, 2), half-edge j of face f
    lo, hi = np.minimum(he[:, 0], he[:, 1]), np.maximum(he[:, 0], he[:, 1])
    key = lo * n + hi  # scalar keys: one 1-D sort
    order = np.argsort(key, kind="stable")  # half-edges grouped by edge, in face order within one
    sk = key[order]
    first = np.r_[True, sk[1:] != sk[:-1]]
    ukey = sk[first]
    inv = np.empty(len(key), np.int64)
    inv[order] = np.cumsum(first) - 1
    E = np.stack([ukey // n, ukey % n], axis=1)
    face_edges = inv.reshape(m, 3)
    counts = np.diff(np.r_[np.flatnonzero(first), len(sk)])
    edge_faces = -np.ones((len(E), 2), dtype=np.int64)
    fid = order // 3
    starts = np.concatenate(([0], np.cumsum(counts)[:-1]))
    ok2 = counts <= 2
    edge_faces[ok2, 0] = fid[starts[ok2]]
    two = counts == 2
    edge_faces[two, 1] = fid[starts[two] + 1]
    nm = int(np.sum(~ok2))
    if nm:
        edge_faces[~ok2] = -1
    same = he[order[starts[two]], 0] == he[order[starts[two] + 1], 0]
    return E.astype(np.int64), face_edges, edge_faces, nm, bool(same.any())


def prepare_mesh(vertices, faces, *, area_tol: float = 1e-10) -> TriMesh:
    """Clean triangle mesh with edge topology from vertices and polygons.

    Parameters
    ----------
    vertices : (n, 3) array_like of float.
    faces : (m, 3) or (m, 4) integer array, a sequence of polygons (vertex index lists), or
        ``Polygons`` (Blender's corner vertices and corner counts).
    area_tol : faces with area below ``area_tol * h**2`` (or with repeated corners) are dropped.

    Repairs, each reported in ``warnings``: degenerate faces are dropped; faces whose winding
    disagrees with their neighbours are re-oriented per connected part (``orientation``); the
    faces of a non-orientable part are left out. Unreferenced vertices are kept but unused.

    Raises
    ------
    InputError
        Wrong shapes, non-integral or out-of-range face indices, non-finite coordinates.
    MeshError
        No faces.
    DegenerateFaceError
        Every face is degenerate.
    """
    V = as_vertices(vertices)
    check_faces_input(faces, len(V))
    F, tri_source = _as_faces(faces)
    if len(F) == 0:
        raise MeshError("the mesh has no faces: feature lines need a surface")
    n_input = len(F)
    warnings: list[str] = []
    bad = ~usable_triangles(V, F, area_tol)
    if np.all(bad):
        raise DegenerateFaceError(f"all {len(F)} faces have zero area; nothing to compute on")
    n_dropped = int(bad.sum())
    if n_dropped:
        warnings.append(
            f"{n_dropped} faces have (near) zero area and were ignored; "
            "Mesh > Clean Up > Degenerate Dissolve removes them"
        )
    tri_input = np.flatnonzero(~bad)
    F, tri_source = F[~bad], tri_source[~bad]
    E, face_edges, edge_faces, nm, inconsistent = _edge_topology(F, len(V))
    if inconsistent:
        o = orient_consistently(V, F)
        F = o.F
        if o.flipped.any():
            warnings.append(f"{int(o.flipped.sum())} faces were wound against their neighbours and were "
                            f"re-oriented ({o.n_parts_fixed} parts); Mesh > Normals > Recalculate Outside fixes "
                            "the mesh itself")
        if o.non_orientable.any():
            warnings.append(f"{int(o.non_orientable.sum())} faces form non-orientable parts (like a Moebius band) "
                            "and were left out")
            keep = ~o.non_orientable
            if not keep.any():
                raise MeshError("the mesh is non-orientable (like a Moebius band): it has no consistent normal")
            F, tri_source, tri_input = F[keep], tri_source[keep], tri_input[keep]
        E, face_edges, edge_faces, nm, _ = _edge_topology(F, len(V))
    if nm:
        warnings.append(f"{nm} non-manifold edges (more than two faces) are treated as boundaries")
    h = float(np.mean(np.linalg.norm(V[E[:, 0]] - V[E[:, 1]], axis=1)))
    ref = np.zeros(len(V), dtype=bool)
    ref[F.ravel()] = True
    n_unref = int(np.sum(~ref))
    used = V[ref]
    bbox = float(np.max(used.max(0) - used.min(0)))
    return TriMesh(
        V=V, F=F, E=E, face_edges=face_edges, edge_faces=edge_faces,
        tri_source=tri_source, h=h, bbox_size=bbox, n_nonmanifold_edges=nm,
        n_dropped_faces=n_dropped, n_unreferenced=n_unref, warnings=warnings, n_input_triangles=n_input,
        tri_input=tri_input,
        n_input_polygons=_polygon_count(faces),
    )


def _polygon_count(faces) -> int:
    return len(faces.sizes) if isinstance(faces, Polygons) else len(faces)
