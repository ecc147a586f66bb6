"""Lines that only follow the tessellation of a curved face.

A cylinder, cone or fillet made of flat facets bends only at the facet edges: each is a kink
of a few degrees between two flat faces. Once the tessellation is fine against the jet fits'
radius (the CAD solid of tests/blender/test_cad_solid.py subdivided to 106k vertices: facets
6 h wide), the fits resolve
every kink, and a smooth ridge runs along each one (48 ridges on a 48-sided boss), although
the face is one smooth cylinder. Such a kink is an interior edge whose dihedral angle is at
least ``KINK_FLOOR`` degrees and ``KINK_RATIO`` times that of every other edge of its two
faces (the faces beside it are flat); a traced line that runs along kinks (within 25 degrees
of the nearest one's direction, and within 1 h of it, or within ``FACET_REACH`` h on a facet:
a vertex whose edges are all flat) for at least ``KINK_SHARE`` of its length follows the
facets, not a feature of the surface, and is dropped. Sharp creases are exact
lines of their own (creases.py) and not affected.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from ..mesh import TriMesh

__all__ = ["KINK_FLOOR", "KINK_RATIO", "KINK_SHARE", "FACET_REACH", "kink_edges", "off_the_facets"]

KINK_FLOOR = 2.0  # degrees: a 48-sided cylinder bends 7.5 at each facet edge, a 40-step quarter fillet 2.25
KINK_RATIO = 4.0  # ...and at least this many times more than the other edges of its two faces
KINK_SHARE = 0.8  # a line this much along kinks is dropped
FACET_REACH = 3.0  # h: a line on a flat facet this close to a kink, parallel to it, follows the facets too
_ALIGNED = np.cos(np.radians(25.0))


def kink_edges(mesh: TriMesh, dihedral: np.ndarray) -> np.ndarray:
    """(k,) bool over ``mesh.E``: edges that bend between two faces flat against them (only the
    edges over KINK_FLOOR are looked at: on a dense smooth mesh, none)."""
    fe, ef = mesh.face_edges, mesh.edge_faces
    rows = np.flatnonzero((ef[:, 1] >= 0) & (dihedral >= KINK_FLOOR))
    other = np.zeros(len(rows))
    for side in (0, 1):  # the largest angle among the two other edges of each face beside the edge
        e3 = fe[ef[rows, side]]
        other = np.maximum(other, np.where(e3 == rows[:, None], -1.0, dihedral[e3]).max(axis=1))
    kink = np.zeros(len(mesh.E), bool)
    kink[rows[dihedral[rows] >= KINK_RATIO * other]] = True
    return kink


def off_the_facets(lines: list, mesh: TriMesh, dihedral: np.ndarray) -> tuple[list, int]:
    """(the lines that do not run along facet kinks, how many did)."""
    if not lines:
        return [], 0
    kink = kink_edges(mesh, dihedral)
    if not kink.any():
        return list(lines), 0
    V, h = mesh.V, mesh.h
    ke = mesh.E[kink]
    kd = V[ke[:, 1]] - V[ke[:, 0]]
    kd /= np.linalg.norm(kd, axis=1, keepdims=True)
    segs, label, near = [], [], []
    for i, ln in enumerate(lines):  # one record per line
        P = np.vstack([ln.points, ln.points[:1]]) if ln.closed else ln.points
        segs.append(np.stack([P[:-1], P[1:]], axis=1))
        label.append(np.full(len(P) - 1, i))
        vid = np.where(ln.t < 0.5, ln.edges[:, 0], ln.edges[:, 1])  # the mesh vertex nearest to each point
        near.append(vid[: len(P) - 1])
    S, lab, near = np.concatenate(segs), np.concatenate(label), np.concatenate(near)
    d = S[:, 1] - S[:, 0]
    seg_len = np.linalg.norm(d, axis=1)
    mid = S.mean(axis=1)
    dist, j = cKDTree(V[ke].mean(axis=1)).query(mid)
    cos = np.abs(np.einsum("ij,ij->i", d, kd[j])) / np.maximum(seg_len, 1e-300)
    # on a facet: the vertex nearest to the segment's start has only flat edges
    bent = np.repeat(dihedral >= KINK_FLOOR / KINK_RATIO, 2).astype(float)
    on_facet = np.bincount(mesh.E.ravel(), bent, mesh.n_vertices)[near] == 0
    along = (cos >= _ALIGNED) & ((dist <= h) | ((dist <= FACET_REACH * h) & on_facet))
    share = np.bincount(lab, seg_len * along, len(lines)) / np.maximum(np.bincount(lab, seg_len, len(lines)), 1e-300)
    keep = share < KINK_SHARE
    return [ln for ln, k in zip(lines, keep, strict=True) if k], int((~keep).sum())
