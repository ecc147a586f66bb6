"""Sharpen, blur and erase a valley line of a two-bump disc; restore after an ARAP edit."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from core import extract_feature_lines, principal_curvatures
from core.deform.job import deform_to_curves
from core.editing.engine import _min_angles, target_curvatures
from core.editing.lines import add_feature, edit_feature
from core.editing.restore import restore_curvature
from core.lines.binding import edge_rows, rows_matrix, stack_lines
from samples import shapes


@pytest.fixture(scope="module")
def two_bumps():
    V, F = shapes.gaussian_bump(8000, 0.3, 0.18, 1.6, centres=((-0.7, 0), (0.7, 0)))
    res = extract_feature_lines(V, F)
    ring = next(ln for ln in res.lines if ln.kind == "valley" and ln.points[:, 0].mean() > 0)
    return V, F, res, ring


def valleys_near(X, F, ring, h, within=2.0):
    out = extract_feature_lines(X, F).lines
    near = [ln for ln in out if ln.kind == "valley" and cKDTree(ring.points).query(ln.points)[0].mean() < within * h]
    other = [ln for ln in out if ln.kind == "valley" and ln.points[:, 0].mean() < 0]
    return near, other


def k2_along(X, F, pts):
    f = principal_curvatures(X, F)
    return f.k2[cKDTree(X).query(pts)[1]].mean()


def test_sharpen_keeps_the_line_and_raises_its_curvature(two_bumps):
    V, F, res, ring = two_bumps
    r = edit_feature(V, F, ring.points, "valley", "sharpen", s=2.0, max_iterations=300)
    near, other = valleys_near(r.X, F, ring, res.h, within=1.0)
    assert len(near) >= 1 and len(other) == 1
    assert k2_along(r.X, F, ring.points) <= 1.5 * k2_along(V, F, ring.points)  # kmin < 0: |kmin| grows >= 50 %
    assert r.foldovers == 0


def test_blur_lowers_the_curvature_and_the_line_persists(two_bumps):
    V, F, res, ring = two_bumps
    r = edit_feature(V, F, ring.points, "valley", "blur", max_iterations=300)
    near, _ = valleys_near(r.X, F, ring, res.h)
    assert len(near) >= 1
    assert abs(k2_along(r.X, F, ring.points)) < abs(k2_along(V, F, ring.points))


def test_erase_removes_the_line_and_keeps_the_other(two_bumps):
    V, F, res, ring = two_bumps
    r = edit_feature(V, F, ring.points, "valley", "erase", max_iterations=400)
    near, other = valleys_near(r.X, F, ring, res.h)
    assert near == [] and len(other) == 1


def test_restore_cures_the_dent_an_arap_edit_leaves_between_two_lines():
    """Zhou et al. Fig. 3: two bumps' lines pulled apart by ARAP dent the flat region between
    them; Restore brings that region's curvature back to the original (>= 90 %)."""
    V, F = shapes.gaussian_bump(8000, 0.3, 0.15, 1.6, centres=((-0.8, 0), (0.8, 0)))
    res = extract_feature_lines(V, F)
    pos, edges, t, cur = stack_lines(res.lines)
    moved = pos.copy()
    moved[:, 0] += np.sign(moved[:, 0]) * 0.15
    X = deform_to_curves(V, F, position=moved, rest=pos, edges=edges, t=t, curve_of_point=cur,
                         method="arap", iterations=50, smooth_rotations=0.0).X  # plain ARAP, as in the paper
    k1, k2 = target_curvatures(V, F)
    flat = (np.abs(V[:, 0]) < 0.15) & (np.abs(V[:, 1]) < 0.6)  # between the lines, 11 h from them

    def dev(Y):
        j1, j2 = target_curvatures(Y, F)
        return np.mean(np.abs(j1 - k1)[flat] + np.abs(j2 - k2)[flat])

    assert dev(X) > 50 * np.mean(np.abs(k1[flat]) + np.abs(k2[flat]))  # the ARAP edit dents the flat region
    r = restore_curvature(X, F, V, line_edges=edges, line_t=t, max_iterations=400)
    assert r.converged and r.foldovers == 0
    assert dev(r.X) <= 0.1 * dev(X), (dev(r.X), dev(X))
    C = rows_matrix(*edge_rows(edges, t), len(V))
    assert np.linalg.norm(C @ r.X - C @ X, axis=1).max() <= 0.05 * res.h  # the lines stay put
    assert r.worst_angle_deg >= 0.5 * _min_angles(X, F).min()


def test_add_a_ridge_across_the_flat_part():
    V, F = shapes.gaussian_bump(8000)
    x = np.linspace(-0.55, 0.55, 12)
    P = np.stack([x, -0.7 + 0.05 * x**2, 0 * x], 1)
    r = add_feature(V, F, P, "ridge", max_iterations=300)
    res = extract_feature_lines(r.X, F)
    xs = np.linspace(-0.45, 0.45, 200)
    drawn = np.stack([xs, -0.7 + 0.05 * xs**2], 1)
    ridges = [ln for ln in res.lines if ln.kind == "ridge"]
    best = min(ridges, key=lambda ln: np.median(cKDTree(drawn).query(ln.points[:, :2])[0]))
    assert np.median(cKDTree(drawn).query(best.points[:, :2])[0]) <= res.h
    assert cKDTree(best.points[:, :2]).query(drawn)[0].max() <= res.h  # the drawn curve is covered
