"""Acceptance cases on a rounded box (superellipsoid p = 6): flatten a face region; sharpen,
blur and erase an edge ridge."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from core import extract_feature_lines, principal_curvatures
from core.editing.engine import target_curvatures
from core.editing.lines import edit_feature
from core.editing.regions import edit_region
from core.lines.segmentation import segment_by_lines
from samples import shapes


@pytest.fixture(scope="module")
def box():
    V, F = shapes.rounded_box(12000, p=6)
    res = extract_feature_lines(V, F)
    tri, _ = segment_by_lines(V, F, res.lines)
    return V, F, res, tri


def test_the_box_splits_into_its_six_faces(box):
    V, F, res, tri = box
    sizes = np.bincount(tri)
    assert len(sizes) == 6 and sizes.min() > 0.9 * sizes.max()


def test_flatten_a_face(box):
    V, F, res, tri = box
    top = tri[np.argmax(V[F].mean(1)[:, 2])]
    inside = tri == top
    vin = np.zeros(len(V), bool)
    vin[F[inside].ravel()] = True
    vout = np.zeros(len(V), bool)
    vout[F[~inside].ravel()] = True
    d = cKDTree(np.concatenate([ln.points for ln in res.lines])).query(V)[0] / res.h
    core_v = vin & ~vout & (d > 2)
    r = edit_region(V, F, tri, top, "flatten", max_iterations=400)
    k1, k2 = target_curvatures(V, F)
    j1, j2 = target_curvatures(r.X, F)
    ratio = np.mean(np.abs(j1[core_v]) + np.abs(j2[core_v])) / np.mean(np.abs(k1[core_v]) + np.abs(k2[core_v]))
    assert ratio <= 0.05, ratio
    assert np.abs(r.X[vout] - V[vout]).max() <= 1e-6  # the enclosing lines and the rest: hard pins
    assert r.foldovers == 0 and r.worst_angle_deg >= 0.5 * r.diagnostics["worst_angle_before_deg"]


def test_sharpen_an_edge_ridge(box):
    V, F, res, tri = box
    ridge = max((ln for ln in res.lines if ln.kind == "ridge"), key=lambda ln: ln.length)
    r = edit_feature(V, F, ridge.points, "ridge", "sharpen", s=2.0, max_iterations=300)
    again = extract_feature_lines(r.X, F).lines
    near = [ln for ln in again if ln.kind == "ridge" and cKDTree(ridge.points).query(ln.points)[0].mean() < res.h]
    assert near
    idx = cKDTree(V).query(ridge.points)[1]
    before = principal_curvatures(V, F).k1[idx].mean()
    after = principal_curvatures(r.X, F).k1[idx].mean()
    assert after >= 1.5 * before, (before, after)


def _ridge_cover(lines, pts, h):
    """Fraction of pts within 1 h of a re-extracted ridge."""
    ridges = [ln.points for ln in lines if ln.kind == "ridge"]
    if not ridges:
        return 0.0
    return float(np.mean(cKDTree(np.concatenate(ridges)).query(pts)[0] <= h))


def test_blur_an_edge_ridge_lowers_it_and_keeps_it(box):
    V, F, res, tri = box
    ridge = max((ln for ln in res.lines if ln.kind == "ridge"), key=lambda ln: ln.length)
    r = edit_feature(V, F, ridge.points, "ridge", "blur", max_iterations=400)
    idx = cKDTree(V).query(ridge.points)[1]
    assert principal_curvatures(r.X, F).k1[idx].mean() < 0.95 * principal_curvatures(V, F).k1[idx].mean()
    assert _ridge_cover(extract_feature_lines(r.X, F).lines, ridge.points, res.h) >= 0.9


def test_erase_an_edge_ridge_keeps_the_others(box):
    V, F, res, tri = box
    ridge = max((ln for ln in res.lines if ln.kind == "ridge"), key=lambda ln: ln.length)
    r = edit_feature(V, F, ridge.points, "ridge", "erase", max_iterations=400)
    again = extract_feature_lines(r.X, F).lines
    assert _ridge_cover(again, ridge.points, res.h) <= 0.1
    for other in (ln for ln in res.lines if ln is not ridge):
        assert _ridge_cover(again, other.points, res.h) >= 0.5  # the erase band reaches the ends of its neighbours


def test_planarize_the_border_of_a_face_then_flatten(box):
    """The face's border runs over four ridge lines that meet at the corners (and continue down
    the sides): only its own points are planarised, without fold-overs."""
    from core.editing.regions import planarize_enclosing_lines

    V, F, res, tri = box
    top = tri[np.argmax(V[F].mean(1)[:, 2])]
    Y, moved, offset = planarize_enclosing_lines(V, F, tri, top, res.lines)
    assert 0 < offset < 2 and len(moved) >= 4
    assert np.linalg.norm(Y - V, axis=1).max() < 2 * res.h
    r = edit_region(Y, F, tri, top, "flatten", max_iterations=400)
    assert r.converged and r.foldovers == 0
