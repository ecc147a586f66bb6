"""Region curvature edits on the Gaussian bump (region inside its valley line)."""

import numpy as np
import pytest

from core import extract_feature_lines
from core.editing.engine import target_curvatures
from core.editing.regions import edit_region
from core.lines.segmentation import segment_by_lines
from samples import shapes


@pytest.fixture(scope="module")
def bump():
    V, F = shapes.gaussian_bump(6000)
    res = extract_feature_lines(V, F)
    tri, _ = segment_by_lines(V, F, res.lines)
    cen = V[F].mean(1)
    inner = tri[np.argmin(np.linalg.norm(cen[:, :2], axis=1))]
    ring_z = float(np.mean(res.lines[0].points[:, 2]))
    top = int(np.argmax(V[:, 2]))
    return V, F, tri, inner, ring_z, top


def test_invert_turns_the_bump_into_a_dent_of_the_same_depth(bump):
    V, F, tri, inner, ring_z, top = bump
    r = edit_region(V, F, tri, inner, "invert", max_iterations=400)
    height = V[top, 2] - ring_z
    depth = ring_z - r.X[top, 2]
    assert abs(depth - height) <= 0.1 * height, (depth, height)
    assert r.foldovers == 0
    outside = ~np.isin(np.arange(len(V)), F[tri == inner].ravel())
    assert np.array_equal(r.X[outside], V[outside])  # the rest of the mesh is untouched


def test_scaling_the_curvature_scales_the_height_monotonically(bump):
    V, F, tri, inner, ring_z, top = bump
    h = {s: edit_region(V, F, tri, inner, "scale", s=s, max_iterations=400).X[top, 2] - ring_z for s in (0.5, 2.0)}
    h[1.0] = V[top, 2] - ring_z
    assert h[0.5] < h[1.0] < h[2.0], h


def test_flatten_removes_the_curvature_inside(bump):
    V, F, tri, inner, ring_z, top = bump
    r = edit_region(V, F, tri, inner, "flatten", max_iterations=400)
    k1, k2 = target_curvatures(V, F)
    j1, j2 = target_curvatures(r.X, F)
    core_v = np.linalg.norm(V[:, :2], axis=1) < 0.3
    before = np.mean(np.abs(k1[core_v]) + np.abs(k2[core_v]))
    after = np.mean(np.abs(j1[core_v]) + np.abs(j2[core_v]))
    assert after <= 0.1 * before, (after, before)
    assert abs(r.X[top, 2] - ring_z) < 0.1 * (V[top, 2] - ring_z)


def test_flattening_inside_a_non_planar_line_is_a_named_conflict_and_the_relaxation_converges():
    V, F = shapes.gaussian_bump(6000)
    res = extract_feature_lines(V, F)
    tri, _ = segment_by_lines(V, F, res.lines)
    inner = tri[np.argmin(np.linalg.norm(V[F].mean(1)[:, :2], axis=1))]
    lines = [np.unique(ln.edges) for ln in res.lines]
    planar = edit_region(V, F, tri, inner, "flatten", lines=lines, max_iterations=400)
    assert planar.diagnostics["conflicts"] == []
    th = np.arctan2(V[:, 1], V[:, 0])
    r = np.linalg.norm(V[:, :2], axis=1)
    X = V.copy()
    X[:, 2] += 0.05 * np.cos(2 * th) * np.exp(-(((r - 0.48) / 0.15) ** 2))  # a saddle-shaped rim
    hard = edit_region(X, F, tri, inner, "flatten", lines=lines, max_iterations=400)
    assert [i for i, _ in hard.diagnostics["conflicts"]] == [0]  # names the enclosing line
    soft = edit_region(X, F, tri, inner, "flatten", lines=lines, soften=hard.diagnostics["relaxation"]["soften"],
                       max_iterations=400)
    assert soft.converged


def test_flatten_after_planarizing_the_enclosing_line_has_no_conflict():
    """Zhou et al. §3.2: the enclosing lines are planarised (and the mesh deformed to follow)
    before flattening, so a saddle-shaped rim no longer conflicts with flat targets."""
    from core.editing.regions import planarize_enclosing_lines
    from core.lines.adjust import best_fit_plane

    V, F = shapes.gaussian_bump(6000)
    res = extract_feature_lines(V, F)
    tri, _ = segment_by_lines(V, F, res.lines)
    inner = tri[np.argmin(np.linalg.norm(V[F].mean(1)[:, :2], axis=1))]
    th, r = np.arctan2(V[:, 1], V[:, 0]), np.linalg.norm(V[:, :2], axis=1)
    X = V.copy()
    X[:, 2] += 0.05 * np.cos(2 * th) * np.exp(-(((r - 0.48) / 0.15) ** 2))  # a saddle-shaped rim
    Y, new, offset = planarize_enclosing_lines(X, F, tri, inner, res.lines)
    assert list(new) == [0] and new[0][0].all() and offset > 1  # the whole rim, ~2 h off its plane
    ln = res.lines[0]
    P = (1 - ln.t)[:, None] * Y[ln.edges[:, 0]] + ln.t[:, None] * Y[ln.edges[:, 1]]
    c, n = best_fit_plane(P)
    assert np.abs((P - c) @ n).max() <= 0.01 * res.h, np.abs((P - c) @ n).max() / res.h  # planar
    lines = [np.unique(ln.edges) for ln in res.lines]
    flat = edit_region(Y, F, tri, inner, "flatten", lines=lines, max_iterations=400)
    assert flat.converged and flat.diagnostics["conflicts"] == []
    assert planarize_enclosing_lines(Y, F, tri, inner, res.lines, tol=1e-3)[1] == {}  # already planar: untouched


def test_a_redo_with_another_factor_reuses_the_factorisation(bump):
    from core.linalg.cache import FactorCache

    V, F, tri, inner, ring_z, top = bump
    cache = FactorCache()
    first = edit_region(V, F, tri, inner, "scale", s=0.5, max_iterations=400, cache=cache)
    again = edit_region(V, F, tri, inner, "scale", s=2.0, max_iterations=400, cache=cache)
    cold = edit_region(V, F, tri, inner, "scale", s=2.0, max_iterations=400, cache=None)
    assert not first.diagnostics["factor_cached"] and again.diagnostics["factor_cached"]
    assert cache.hits == 1 and cache.misses == 1
    assert np.array_equal(again.X, cold.X)  # the same operator, so the same iterates
