"""Public test meshes from ../shared/meshes (skipped only when that folder is absent)."""

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import cKDTree

from core import extract_feature_lines
from core.mesh import face_normals_areas, prepare_mesh
from samples.meshfile import read_mesh

MESHES = Path(__file__).resolve().parents[3] / "shared" / "meshes"
FILES = sorted(p for p in MESHES.glob("*") if p.suffix in (".off", ".obj")) if MESHES.is_dir() else []
needs_shared = pytest.mark.skipif(not FILES, reason="../shared/meshes is not present")


@needs_shared
@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_real_mesh_extracts_without_error(path):
    V, faces = read_mesh(path)
    res = extract_feature_lines(V, faces)
    assert len(res.lines) > 0
    for ln in res.lines:
        Q = (1 - ln.t)[:, None] * V[ln.edges[:, 0]] + ln.t[:, None] * V[ln.edges[:, 1]]
        assert np.allclose(Q, ln.points)


@needs_shared
def test_fandisk_sharp_creases_are_covered():
    V, faces = read_mesh(MESHES / "libigl_fandisk.off")
    m = prepare_mesh(V, faces)
    Nf, _ = face_normals_areas(m.V, m.F)
    inner = np.all(m.edge_faces >= 0, axis=1)
    ef = m.edge_faces[inner]
    angle = np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", Nf[ef[:, 0]], Nf[ef[:, 1]]), -1, 1)))
    crease = np.nonzero(inner)[0][angle > 40]
    assert len(crease) > 300
    mid = 0.5 * (m.V[m.E[crease, 0]] + m.V[m.E[crease, 1]])
    res = extract_feature_lines(V, faces)
    P = np.concatenate([ln.points for ln in res.lines])
    covered = np.mean(cKDTree(P).query(mid)[0] <= m.h)
    assert covered >= 0.9, covered


def _vertex_pairs(ln):
    """The mesh edges between consecutive points of a crease line (points sit on vertices)."""
    vid = np.where(ln.t == 0, ln.edges[:, 0], ln.edges[:, 1])
    pairs = np.stack([vid[:-1], vid[1:]], 1)
    if ln.closed:
        pairs = np.vstack([pairs, [vid[-1], vid[0]]])
    return np.sort(pairs, axis=1)


@needs_shared
def test_fandisk_creases_are_exact_connected_lines():
    V, faces = read_mesh(MESHES / "libigl_fandisk.off")
    m = prepare_mesh(V, faces)
    from core.lines.creases import crease_edges

    _, dih, convex = crease_edges(m, 180.0)
    res = extract_feature_lines(V, faces)
    creases = [ln for ln in res.lines if ln.crease]
    n = len(m.V)
    keys = m.E[:, 0] * n + m.E[:, 1]
    on = np.zeros(len(m.E), bool)
    for ln in creases:
        k = _vertex_pairs(ln) @ [n, 1]
        pos = np.searchsorted(keys, k)
        assert (keys[pos] == k).all()  # consecutive points are joined by a mesh edge
        assert np.allclose(ln.points, m.V[np.where(ln.t == 0, ln.edges[:, 0], ln.edges[:, 1])])  # distance 0
        assert (convex[pos] == (ln.kind == "ridge")).all()  # convex creases are ridges, concave valleys
        on[pos] = True
    sharp = dih > 40
    assert on[sharp].mean() >= 0.97, on[sharp].mean()
    assert (sharp & ~convex).sum() > 50 and on[sharp & ~convex].all()
    # the network is connected at its corners: no short line ends within 1 h of another line's end
    ends = [(i, ln.points[j]) for i, ln in enumerate(res.lines) if not ln.closed for j in (0, -1)]
    for i, p in ends:
        if res.lines[i].length < 3 * m.h:
            others = [q for k, q in ends if k != i]
            d = np.linalg.norm(np.asarray(others) - p, axis=1)
            assert not ((d > 0) & (d < m.h)).any()


@needs_shared
@pytest.mark.parametrize("name", ["libigl_fandisk.off", "c3d_rocker-arm.obj", "libigl_fertility.off"])
def test_float32_positions_give_the_float64_lines(name):
    """Blender stores positions in float32. On real meshes (the fandisk's rounding is 2.1e-5 h,
    as large as a 300k ellipsoid's, but its extremality is 100x stronger) that must not change
    the lines: same lines, edge for edge, no extremality smoothing."""
    V, faces = read_mesh(MESHES / name)
    a = extract_feature_lines(V, faces)
    b = extract_feature_lines(V.astype(np.float32).astype(np.float64), faces)
    assert b.settings["smoothing"] == 0 and b.settings["float32_sample"] == 1.0  # the rings, as in float64
    assert [(x.kind, x.crease, x.closed) for x in a.lines] == [(x.kind, x.crease, x.closed) for x in b.lines]
    for x, y in zip(a.lines, b.lines, strict=True):
        assert np.array_equal(x.edges, y.edges)
        assert np.abs(x.points - y.points).max() < 1e-3 * a.h
