"""Sharp creases as exact feature lines along mesh edges.

A crease edge is an interior manifold edge whose dihedral angle (between its two face normals)
exceeds ``angle`` degrees, or one the caller marks sharp (Blender's *sharp edge*). It is convex
(a ridge) when the far corner of the second face lies below the first face's plane, else
concave (a valley). Crease edges of one kind are chained through every vertex where exactly two
crease edges meet; vertices where three or more meet (corners) or where the kind changes end
the chains, so lines meeting at a corner share that end point. The points are the chain's
vertices, each bound to a crease edge at t = 0 or 1, so they lie exactly on the mesh.

Isolated short chains (both ends free, shorter than ``min_length`` h) are noise and dropped;
smooth extremality lines are cut back to ``clearance`` h from every crease
(:func:`clear_of_creases`), so no wobbling copy runs beside an exact crease.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse import csgraph
from scipy.spatial import cKDTree

from ..mesh import TriMesh, face_normals_areas
from .feature_line import FeatureLine

__all__ = ["CREASE_ANGLE", "dihedral_angles", "crease_edges", "crease_lines", "clear_of_creases", "crease_noise",
           "auto_crease_angle"]

CREASE_ANGLE = 35.0  # degrees
NOISY_P75 = 15.0  # degrees: above this typical dihedral angle a mesh is a scan or noisy, not a CAD part
NOISE_FACTOR = 3.0  # a crease must be this many times sharper than the typical edge


def crease_noise(mesh: TriMesh, dihedral: tuple[np.ndarray, np.ndarray] | None = None) -> float:
    """The typical dihedral angle of the mesh (75th percentile over interior edges, degrees): near
    0 on CAD parts and smooth meshes, 10-20 on scans and coarse organic models, 25+ when noisy.
    ``dihedral``: ``dihedral_angles(mesh)`` when already computed."""
    dih, _ = dihedral_angles(mesh) if dihedral is None else dihedral
    inner = mesh.edge_faces[:, 1] >= 0
    return float(np.percentile(dih[inner], 75)) if inner.any() else 0.0


def auto_crease_angle(mesh: TriMesh, angle: float = CREASE_ANGLE,
                      dihedral: tuple[np.ndarray, np.ndarray] | None = None) -> tuple[float | None, float]:
    """(the crease threshold for this mesh, or None for no creases; its typical dihedral angle).

    Creases are exact lines only where the mesh is clean enough for an edge's angle to mean a
    crease: on a noisy mesh (typical angle above NOISY_P75) every edge is "sharp" and the smooth
    lines (with the noise settings) are the better answer. Otherwise the threshold is ``angle``,
    raised to NOISE_FACTOR times the typical angle on rough meshes."""
    noise = crease_noise(mesh, dihedral)
    if noise > NOISY_P75:
        return None, noise
    return max(angle, NOISE_FACTOR * noise), noise


def dihedral_angles(mesh: TriMesh) -> tuple[np.ndarray, np.ndarray]:
    """(k,) angle between the two face normals of every edge of ``mesh.E`` (degrees; 0 on
    boundary and non-manifold edges) and (k,) bool: the edge is convex."""
    V, F, E, ef = mesh.V, mesh.F, mesh.E, mesh.edge_faces
    inner = ef[:, 1] >= 0
    N = face_normals_areas(V, F)[0]
    dih = np.zeros(len(E))
    f0, f1 = ef[inner, 0], ef[inner, 1]
    dih[inner] = np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", N[f0], N[f1]), -1.0, 1.0)))
    # the corner of f1 that is not on the edge (its three indices sum to a + b + far): below
    # f0's plane -> convex
    a, b = E[inner, 0], E[inner, 1]
    far = F[f1].sum(axis=1) - a - b
    convex = np.zeros(len(E), bool)
    convex[inner] = np.einsum("ij,ij->i", N[f0], V[far] - V[a]) < 0
    return dih, convex


def crease_edges(mesh: TriMesh, angle: float = CREASE_ANGLE, sharp: np.ndarray | None = None,
                 dihedral: tuple[np.ndarray, np.ndarray] | None = None):
    """(k,) bool crease mask over ``mesh.E``, (k,) dihedral angles (degrees), (k,) bool convex."""
    V, E, ef = mesh.V, mesh.E, mesh.edge_faces
    dih, convex = dihedral_angles(mesh) if dihedral is None else dihedral
    inner = ef[:, 1] >= 0
    crease = inner & (dih > angle)
    if sharp is not None and len(sharp):
        n = len(V)
        s = np.sort(np.asarray(sharp, np.int64).reshape(-1, 2), axis=1)
        keys = E[:, 0] * n + E[:, 1]
        pos = np.clip(np.searchsorted(keys, s[:, 0] * n + s[:, 1]), 0, len(keys) - 1)
        hit = pos[keys[pos] == s[:, 0] * n + s[:, 1]]
        crease[hit[inner[hit]]] = True
    return crease, dih, convex


def _chains(E: np.ndarray, kind: np.ndarray, n: int):
    """Chains of crease edges (k', 2) with kinds (k',): list of (vertex order, edge rows, closed)."""
    deg = np.bincount(E.ravel(), minlength=n)
    kinds_at = np.zeros((n, 2), np.int64)
    np.add.at(kinds_at, (E.ravel(), np.repeat(kind.astype(np.int64), 2)), 1)
    through = (deg == 2) & (kinds_at.max(axis=1) == 2)  # two crease edges of one kind meet here
    # edge adjacency through "through" vertices: the two edges at such a vertex are one chain
    inc = np.argsort(E.ravel(), kind="stable")  # half-edge slots sorted by vertex
    vs = E.ravel()[inc]
    first = np.searchsorted(vs, np.arange(n))
    tv = np.flatnonzero(through)
    e1, e2 = inc[first[tv]] // 2, inc[first[tv] + 1] // 2
    k = len(E)
    A = sp.coo_matrix((np.ones(len(tv)), (e1, e2)), shape=(k, k))
    nc, comp = csgraph.connected_components(A, directed=False)
    order = np.argsort(comp, kind="stable")
    bounds = np.r_[0, np.cumsum(np.bincount(comp, minlength=nc))]
    out = []
    for c in range(nc):  # one walk per chain (a handful per part), in C through csgraph
        rows = order[bounds[c]:bounds[c + 1]]
        Ec = E[rows]
        verts, loc = np.unique(Ec, return_inverse=True)
        loc = loc.reshape(-1, 2)
        m = len(verts)
        G = sp.coo_matrix((np.ones(len(loc)), (loc[:, 0], loc[:, 1])), shape=(m, m))
        G = (G + G.T).tocsr()
        dloc = np.asarray(G.sum(axis=1)).ravel()
        ends = np.flatnonzero(dloc == 1)
        closed = len(ends) == 0
        walk = csgraph.depth_first_order(G, int(ends[0]) if len(ends) else 0, directed=False,
                                         return_predecessors=False)
        out.append((verts[walk], rows, closed))
    return out, deg


def crease_lines(mesh: TriMesh, *, angle: float = CREASE_ANGLE, sharp: np.ndarray | None = None,
                 min_length: float = 4.0, dihedral: tuple[np.ndarray, np.ndarray] | None = None):
    """Crease lines of ``mesh`` as FeatureLine records (kind "ridge" or "valley", crease=True).

    ``strength`` is sum(theta_e |e|) / h (theta in radians: the crease's integrated turning,
    comparable to a smooth line's integral of |k|); ``sharpness`` the mean dihedral angle in
    degrees. Returns (lines, (n,) bool crease vertices, (k,) bool crease edges of ``mesh.E``)."""
    n = mesh.n_vertices
    crease, dih, convex = crease_edges(mesh, angle, sharp, dihedral)
    ids = np.flatnonzero(crease)
    on = np.zeros(n, bool)
    if not len(ids):
        return [], on, crease
    E = mesh.E[ids]
    chains, deg = _chains(E, convex[ids], n)
    V, h = mesh.V, mesh.h
    lines = []
    for verts, rows, closed in chains:  # one record per chain
        seg = np.linalg.norm(np.diff(V[verts], axis=0), axis=1)
        length = float(seg.sum() + (np.linalg.norm(V[verts[-1]] - V[verts[0]]) if closed else 0.0))
        free_ends = (not closed) and deg[verts[0]] == 1 and deg[verts[-1]] == 1
        if free_ends and length < min_length * h:
            continue
        on[verts] = True
        # point i at vertex verts[i], bound to the chain edge (verts[i], verts[i + 1]) (the last: to
        # the edge before it), stored as (a < b) with t = 0 at a and 1 at b
        nxt = np.r_[verts[1:], verts[-2] if not closed else verts[0]]
        pe = np.sort(np.stack([verts, nxt], 1), axis=1)
        t = (pe[:, 1] == verts).astype(float)
        theta = np.radians(dih[ids[rows]])
        elen = np.linalg.norm(V[E[rows, 0]] - V[E[rows, 1]], axis=1)
        lines.append(FeatureLine(kind="ridge" if convex[ids[rows[0]]] else "valley", points=V[verts].copy(),
                                 edges=pe, t=t, closed=bool(closed), strength=float(np.sum(theta * elen) / h),
                                 sharpness=float(np.degrees(theta).mean()), length=length, crease=True))
    return lines, on, crease


def clear_of_creases(lines, V: np.ndarray, crease_vertices: np.ndarray, h: float, clearance: float,
                     min_length: float):
    """Cut the smooth lines where they come within ``clearance`` h of a crease vertex; keep the
    pieces at least ``min_length`` h long (their strength and sharpness are the parent's)."""
    if not crease_vertices.any() or not lines:
        return list(lines)
    tree = cKDTree(V[crease_vertices])
    out = []
    for ln in lines:  # one pass per line
        far = tree.query(ln.points, distance_upper_bound=clearance * h)[0] > clearance * h
        if far.all():
            out.append(ln)
            continue
        cut = np.flatnonzero(np.diff(np.r_[0, far.astype(np.int8), 0]))
        for s, e in zip(cut[::2], cut[1::2], strict=True):  # the runs of far points
            P = ln.points[s:e]
            length = float(np.linalg.norm(np.diff(P, axis=0), axis=1).sum()) if len(P) > 1 else 0.0
            if len(P) >= 2 and length >= min_length * h:
                out.append(type(ln)(kind=ln.kind, points=P, edges=ln.edges[s:e], t=ln.t[s:e], closed=False,
                                    strength=ln.strength, sharpness=ln.sharpness, length=length,
                                    salient=ln.salient))
    return out
