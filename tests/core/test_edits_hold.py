"""Edits that hold: results that do not depend on history, bands that stay on their own sheet,
quality figures that match an independent count."""

import numpy as np
import pytest

import core
from core.linalg.cache import FactorCache
from core.mesh import corner_angles, face_normals_areas, prepare_mesh
from samples import shapes


@pytest.fixture(scope="module")
def bumps():
    V, F = shapes.gaussian_bump(4000, 0.3, 0.18, 1.6, centres=((-0.7, 0), (0.7, 0)))
    res = core.extract_feature_lines(V, F)
    P = np.concatenate([ln.points for ln in res.lines])
    E = np.concatenate([ln.edges for ln in res.lines])
    t = np.concatenate([ln.t for ln in res.lines])
    cur = np.concatenate([np.full(len(ln.t), i) for i, ln in enumerate(res.lines)])
    return V, F, res, P, E, t, cur


def test_arap_result_is_a_function_of_the_curves_not_of_earlier_edits(bumps):
    V, F, res, P, E, t, cur = bumps
    ring = cur == int(np.argmax([ln.points[:, 0].mean() for ln in res.lines]))
    cache = FactorCache()
    kw = dict(rest=P, edges=E, t=t, curve_of_point=cur, method="arap", cache=cache)
    far = P.copy()
    far[ring, 2] += 1e6
    core.deform_to_curves(V, F, position=far, **kw)
    back = P.copy()
    back[ring, 2] += 0.1
    again = core.deform_to_curves(V, F, position=back, **kw)
    fresh = core.deform_to_curves(V, F, position=back, **dict(kw, cache=FactorCache()))
    assert not again.factorised  # the same system, reused
    assert np.abs(again.X - fresh.X).max() <= 1e-3 * 0.1


def test_deformation_reports_quality_figures_that_match_an_independent_count(bumps):
    V, F, res, P, E, t, cur = bumps
    pos = P.copy()
    pos[cur == 0, 2] += 0.05
    r = core.deform_to_curves(V, F, position=pos, rest=P, edges=E, t=t, curve_of_point=cur, method="laplacian_cotan")
    q = r.quality
    N0, N1 = face_normals_areas(V, F)[0], face_normals_areas(r.X, F)[0]
    assert q["foldovers"] == int((np.einsum("ij,ij->i", N0, N1) < 0).sum())
    assert q["min_angle_after_deg"] == pytest.approx(corner_angles(r.X, F).min())
    assert q["max_move_h"] == pytest.approx(np.linalg.norm(r.X - V, axis=1).max() / r.h)
    assert q["max_move_h"] > 0.05 / r.h * 0.9


@pytest.fixture(scope="module")
def flap():
    """A thin ellipsoidal flap: 0.06 thick, about 2 h: thinner than the 3 h band of an edit."""
    V, F = shapes.ellipsoid(8000, 1.0, 0.6, 0.03)
    xs = np.linspace(-0.5, 0.5, 40)
    P = np.stack([xs, np.zeros_like(xs), 0.03 * np.sqrt(1 - xs**2)], 1)  # a curve on the top side
    return V, F, prepare_mesh(V, F).h, P


def _other_side_move(V, X, h):
    bottom = V[:, 2] < -0.015
    return np.linalg.norm(X - V, axis=1)[bottom].max() / h


def _independent_quality(V, X, F):
    moved = np.linalg.norm(X - V, axis=1) > 0
    faces = moved[F].any(axis=1)
    N0, N1 = face_normals_areas(V, F)[0], face_normals_areas(X, F)[0]
    return int((np.einsum("ij,ij->i", N0, N1) < 0).sum()), corner_angles(X, F)[faces].min()


def test_add_and_sharpen_on_a_thin_flap_stay_on_their_sheet(flap):
    V, F, h, P = flap
    r = core.add_feature(V, F, P, "ridge", s=3.0)
    assert np.linalg.norm(r.X - V, axis=1).max() / h > 1.0  # the top side moved
    assert _other_side_move(V, r.X, h) < 0.1
    folds, worst_changed = _independent_quality(V, r.X, F)
    assert r.foldovers == folds and r.worst_angle_deg <= worst_changed + 1e-9
    s = core.edit_feature(r.X, F, P, "ridge", "sharpen", s=2.0)
    assert _other_side_move(V, s.X, h) < 0.1
    folds, worst_changed = _independent_quality(r.X, s.X, F)
    assert s.foldovers == folds and s.worst_angle_deg <= worst_changed + 1e-9


def test_erase_on_a_thin_flap_stays_on_its_sheet(flap):
    V, F, h, P = flap
    r = core.add_feature(V, F, P, "ridge", s=3.0)
    e = core.edit_feature(r.X, F, P, "ridge", "erase")
    assert _other_side_move(V, e.X, h) < 0.1
    folds, worst_changed = _independent_quality(r.X, e.X, F)
    assert e.foldovers == folds and e.worst_angle_deg <= worst_changed + 1e-9
