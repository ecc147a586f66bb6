"""Traced lines straightened along themselves, every point kept on its own mesh edge."""

import numpy as np
import pytest
from analytic import planar_grid

from core import extract_feature_lines
from core.lines.feature_line import FeatureLine
from core.lines.wobble import smooth_along_edges, wobble
from core.mesh import prepare_mesh
from samples import shapes
from samples.meshfile import read_mesh


def _grid(k=40):
    """A unit-spaced planar grid of k x k quads split into triangles: (V, F, k)."""
    return (*planar_grid(k), k)


def _line_on_vertical_edges(V, k, y, closed=False):
    """A line x = 1..k-1 crossing the grid's edges from (x, floor y) to (x, floor y + 1) at height y(x)."""
    x = np.arange(1, k)
    a = x * (k + 1) + np.floor(y).astype(int)
    t = y - np.floor(y)
    E = np.stack([a, a + 1], 1)
    P = (1 - t)[:, None] * V[E[:, 0]] + t[:, None] * V[E[:, 1]]
    L = float(np.linalg.norm(np.diff(P, axis=0), axis=1).sum())
    return FeatureLine(kind="ridge", points=P, edges=E, t=t, closed=closed, strength=1.0, sharpness=1.0, length=L)


def test_a_zigzag_becomes_its_straight_line_on_its_own_edges():
    V, F, k = _grid()
    rng = np.random.default_rng(0)
    ln = _line_on_vertical_edges(V, k, 20.5 + rng.uniform(-0.3, 0.3, k - 1))
    before, dev = wobble(ln.points, False), np.abs(ln.points[1:-1, 1] - 20.5).mean()
    edges = ln.edges.copy()
    smooth_along_edges(ln, V)
    assert before > 1.02 and wobble(ln.points, False) < 1.0 + 0.2 * (before - 1.0)  # measured 1.028 -> 1.003
    assert np.abs(ln.points[1:-1, 1] - 20.5).mean() < 0.7 * dev  # what is left is the noise's long waves
    assert np.array_equal(ln.edges, edges) and (ln.t >= 0).all() and (ln.t <= 1).all()
    assert np.array_equal(ln.points, (1 - ln.t)[:, None] * V[edges[:, 0]] + ln.t[:, None] * V[edges[:, 1]])
    assert ln.length == pytest.approx(np.linalg.norm(np.diff(ln.points, axis=0), axis=1).sum())


def test_a_smooth_curve_stays_where_it_is():
    """A sine of amplitude 5 and wavelength 40 edges (curvature radius >= 8 h) moves < 0.02 h
    (measured 0.007; plain smoothing steps instead of Taubin's: 0.12)."""
    V, F, k = _grid()
    x = np.arange(1, k)
    y = 20.5 + 5.0 * np.sin(2 * np.pi * x / 40.0)
    ln = _line_on_vertical_edges(V, k, y)
    smooth_along_edges(ln, V)
    assert np.abs(ln.points[:, 1] - y).max() < 0.02


def test_extraction_straightens_traced_lines_and_leaves_creases_on_their_vertices(shared_meshes):
    V, faces = read_mesh(shared_meshes / "c3d_rocker-arm.obj")
    m = prepare_mesh(V, faces)
    raw = extract_feature_lines(m.V, m.F, straighten=0)
    res = extract_feature_lines(m.V, m.F)
    assert res.settings["wobble_traced"] == pytest.approx(raw.settings["wobble_traced"])
    assert res.settings["wobble"] < 1.0 + 0.5 * (raw.settings["wobble"] - 1.0), (raw.settings, res.settings)
    creases = [ln for ln in res.lines if ln.crease]
    assert creases and all(np.isin(ln.t, (0.0, 1.0)).all() for ln in creases)
    for ln in res.lines:
        Q = (1 - ln.t)[:, None] * m.V[ln.edges[:, 0]] + ln.t[:, None] * m.V[ln.edges[:, 1]]
        assert np.array_equal(Q, ln.points)


def test_straightening_keeps_the_ellipsoid_ridge_on_the_true_curve():
    from analytic import ABC, ellipsoid_ridge_curves
    from scipy.spatial import cKDTree

    V, F = shapes.ellipsoid(20000, *ABC)
    res = extract_feature_lines(V, F)
    ridge = next(ln for ln in res.lines if ln.kind == "ridge")
    d = cKDTree(ellipsoid_ridge_curves(*ABC)["z0"][1]).query(ridge.points)[0]
    assert d.mean() < 0.02 * res.h
    with pytest.raises(Exception, match="straighten"):
        extract_feature_lines(V, F, straighten=-1)
