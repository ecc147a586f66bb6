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

from ..errors import DegenerateFaceError, MeshError
from .elements import face_normals_areas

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

    def referenced(self) -> np.ndarray:
        """(n,) bool: vertices used by at least one face."""
        r = np.zeros(self.n_vertices, dtype=bool)
        r[self.F.ravel()] = True
        return r


def _as_faces(faces) -> tuple[np.ndarray, np.ndarray]:
    """Triangles and their source polygon from an (m, 3|4) array or a list of polygons."""
    if isinstance(faces, np.ndarray) and faces.ndim == 2 and faces.shape[1] >= 3:
        F = faces.astype(np.int64, copy=False)
        if F.shape[1] == 3:
            return F, np.arange(len(F))
        totals = np.full(len(F), F.shape[1])
        return triangulate_polygons(F.ravel(), totals)
    polys = [np.asarray(p, dtype=np.int64).ravel() for p in faces]
    if not polys:
        return np.zeros((0, 3), np.int64), np.zeros(0, np.int64)
    totals = np.array([len(p) for p in polys])
    return triangulate_polygons(np.concatenate(polys), totals)


def prepare_mesh(vertices, faces, *, area_tol: float = 1e-10) -> TriMesh:
    """Clean triangle mesh with edge topology from vertices and polygons.

    Parameters
    ----------
    vertices : (n, 3) array_like of float.
    faces : (m, 3) or (m, 4) int array, or a sequence of polygons (vertex index lists).
    area_tol : faces with area below ``area_tol * h**2`` (or with repeated corners) are dropped.

    Raises
    ------
    MeshError
        Empty input, non-finite coordinates or face indices out of range.
    DegenerateFaceError
        Every face is degenerate.
    """
    V = np.ascontiguousarray(vertices, dtype=np.float64)
    if V.ndim != 2 or V.shape[1] != 3 or len(V) == 0:
        raise MeshError(f"expected an (n, 3) vertex array with n > 0, got shape {V.shape}")
    if not np.all(np.isfinite(V)):
        raise MeshError(f"{int(np.sum(~np.isfinite(V).all(1)))} vertices have non-finite coordinates")
    F, tri_source = _as_faces(faces)
    if len(F) == 0:
        raise MeshError("the mesh has no faces: feature lines need a surface")
    if F.min() < 0 or F.max() >= len(V):
        bad = int(np.sum((F < 0) | (F >= len(V))))
        raise MeshError(f"{bad} face corners index outside the {len(V)} vertices")
    warnings: list[str] = []
    # drop faces with repeated corners or (relative) zero area
    rep = (F[:, 0] == F[:, 1]) | (F[:, 1] == F[:, 2]) | (F[:, 2] == F[:, 0])
    el = np.linalg.norm(V[F] - V[np.roll(F, -1, axis=1)], axis=2)
    h0 = float(np.mean(el[~rep])) if np.any(~rep) else 0.0
    _, A = face_normals_areas(V, F)
    bad = rep | (A <= area_tol * max(h0, np.finfo(float).tiny) ** 2)
    if np.all(bad):
        raise DegenerateFaceError(f"all {len(F)} faces have zero area; nothing to compute on")
    n_dropped = int(bad.sum())
    if n_dropped:
        warnings.append(
            f"{n_dropped} faces have (near) zero area and were ignored; "
            "Mesh > Clean Up > Degenerate Dissolve removes them"
        )
    F, tri_source = F[~bad], tri_source[~bad]
    # edges
    m = len(F)
    he = np.stack([F, np.roll(F, -1, axis=1)], axis=2).reshape(-1, 2)  # (3m, 2), half-edge j of face f
    lo, hi = np.minimum(he[:, 0], he[:, 1]), np.maximum(he[:, 0], he[:, 1])
    ukey, inv = np.unique(lo * len(V) + hi, return_inverse=True)  # scalar keys: fast 1-D unique
    E = np.stack([ukey // len(V), ukey % len(V)], axis=1)
    inv = inv.ravel()
    face_edges = inv.reshape(m, 3)
    counts = np.bincount(inv, minlength=len(E))
    edge_faces = -np.ones((len(E), 2), dtype=np.int64)
    order = np.argsort(inv, kind="stable")
    fid = order // 3
    starts = np.concatenate(([0], np.cumsum(counts)[:-1]))
    ok2 = counts <= 2
    edge_faces[ok2, 0] = fid[starts[ok2]]
    two = counts == 2
    edge_faces[two, 1] = fid[starts[two] + 1]
    nm = int(np.sum(~ok2))
    if nm:
        edge_faces[~ok2] = -1
        warnings.append(f"{nm} non-manifold edges (more than two faces) are treated as boundaries")
    h = float(np.mean(np.linalg.norm(V[E[:, 0]] - V[E[:, 1]], axis=1)))
    ref = np.zeros(len(V), dtype=bool)
    ref[F.ravel()] = True
    n_unref = int(np.sum(~ref))
    used = V[ref]
    bbox = float(np.max(used.max(0) - used.min(0)))
    return TriMesh(
        V=V, F=F, E=E.astype(np.int64), face_edges=face_edges, edge_faces=edge_faces,
        tri_source=tri_source, h=h, bbox_size=bbox, n_nonmanifold_edges=nm,
        n_dropped_faces=n_dropped, n_unreferenced=n_unref, warnings=warnings,
    )
