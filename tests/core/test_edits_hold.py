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


def _rocker_rim_moved(shared_meshes):
    """The rocker arm with its default lines, the longest (a rim ridge) moved 5 h along its mean
    normal: (mesh, rest points, edges, t, curve of each point, the moved points, their new
    positions with the rest, closed by curve)."""
    from core.lines.binding import stack_lines
    from samples.meshfile import read_mesh

    V, faces = read_mesh(shared_meshes / "c3d_rocker-arm.obj")
    m = prepare_mesh(V, faces)
    res = core.extract_feature_lines(m.V, m.F)
    P, E, t, cur = stack_lines(res.lines)
    sl = cur == int(np.argmax([ln.length for ln in res.lines]))
    N, A = face_normals_areas(m.V, m.F)
    vn = np.zeros_like(m.V)
    np.add.at(vn, m.F.ravel(), np.repeat(N * A[:, None], 3, 0))
    nrm = ((1 - t[sl])[:, None] * vn[E[sl, 0]] + t[sl][:, None] * vn[E[sl, 1]]).mean(0)
    Q = P.copy()
    Q[sl] += 5 * m.h * nrm / np.linalg.norm(nrm)
    return m, P, E, t, cur, sl, Q, np.array([ln.closed for ln in res.lines])


def test_unmoved_lines_bend_smoothly_where_their_points_share_vertices(shared_meshes):
    """The rocker arm's longest line (a rim ridge) moved 5 h along its mean normal: the valley
    beside it follows over its falloff. Its consecutive points sit on edges around common
    vertices; counting those as conflicts raised each group to its neighbour's value, one vertex
    further per pass, and left a 2.9 -> 1.2 h step between points 0.2 h apart: a spike 17.9 h
    high for a 5 h edit and 34 folded triangles. Now every pair of a line's points within 1 h of
    each other follows within the falloff's own slope, and nothing moves much further than 5 h."""
    from core.deform.junctions import JUNCTION_LENGTH, junction_displacements
    from core.lines.binding import edge_rows

    m, P, E, t, cur, sl, Q, closed = _rocker_rim_moved(shared_meshes)
    idx, w = edge_rows(E, t)
    jn = junction_displacements(P, Q, idx, w, sl, cur, closed, m.h)
    assert jn.n_lines >= 1
    from scipy.spatial import cKDTree

    pairs = cKDTree(P).query_pairs(m.h, output_type="ndarray")
    pairs = pairs[(cur[pairs[:, 0]] == cur[pairs[:, 1]]) & ~sl[pairs[:, 0]]]
    step = np.linalg.norm(jn.offset[pairs[:, 0]] - jn.offset[pairs[:, 1]], axis=1)
    slope = step / np.linalg.norm(P[pairs[:, 0]] - P[pairs[:, 1]], axis=1)
    # the cosine falloff of a 5 h move over L = 6 h is steepest at pi / 2 * 5 / 6 = 1.31 h per h
    assert slope.max() <= 1.1 * np.pi / 2 * 5 / JUNCTION_LENGTH, slope.max()  # measured 1.30 (it was 33)
    r = core.deform_to_curves(m.V, m.F, position=Q, rest=P, edges=E, t=t, curve_of_point=cur, method="arap",
                              closed=closed)
    assert r.quality["max_move_h"] < 6.0, r.quality["max_move_h"]  # measured 5.5 h (it was 17.9 h)


def test_short_unmoved_lines_near_a_moved_line_hold_nothing():
    """Points on grid vertices: a moved line (20 h), beside it 4 h away an unmoved line of 10 h
    and a speck of 2 h, and 15 h away another speck. Only the near speck's rows go (with a
    warning); the long unmoved line and the far speck still hold; with the junctions off
    (junction_length 0) nothing is dropped."""
    from analytic import planar_grid

    from core.deform.constraints import SPECK_LENGTH, constraints_from_curves

    V, F = planar_grid(40)
    k = 41  # vertices a side
    h = float(np.mean(np.linalg.norm(V[F[:, 0]] - V[F[:, 1]], axis=1)))
    lines = [[(10 + i, 20) for i in range(21)],  # moved
             [(10 + i, 24) for i in range(11)],  # unmoved, 10 h long, 4 h away
             [(33, 23), (34, 23), (35, 23)],  # a speck 2 h long, 3 h from the moved line's end
             [(20, 36), (21, 36)]]  # a speck 16 h away
    vid = np.array([x * k + y for ln in lines for x, y in ln])
    cur = np.repeat(np.arange(len(lines)), [len(ln) for ln in lines])
    E = np.stack([vid, np.where(vid + 1 < len(V), vid + 1, vid - 1)], 1)
    E = np.sort(E, axis=1)
    t = (E[:, 1] == vid).astype(float)
    rest = V[vid]
    pos = rest.copy()
    pos[cur == 0, 2] += 3.0
    assert 2.0 * h < SPECK_LENGTH * h
    c = constraints_from_curves(V, F, pos, rest, E, t, cur, h=h)
    held = np.isin(np.arange(len(V)), c.idx[c.w != 0])
    line_vertices = [vid[cur == j] for j in range(len(lines))]
    assert held[line_vertices[0]].all() and held[line_vertices[1]].all() and held[line_vertices[3]].all()
    assert not held[line_vertices[2]].any()
    assert any("1 unmoved lines shorter than" in w for w in c.warnings), c.warnings
    c0 = constraints_from_curves(V, F, pos, rest, E, t, cur, h=h, junction_length=0.0)
    assert len(c0.targets) == len(vid)


def test_moving_the_rocker_arms_rim_folds_no_triangle_beside_its_junction_specks(shared_meshes):
    """The rocker arm's longest line (a rim ridge) moved 5 h along its mean normal, defaults:
    two crease specks (0.7 and 1.1 h long) 3.5-5 h from the rim held the surface still where
    the rim pulls it, and ARAP folded 15 triangles there (the cotangent Laplacian 17). Now they
    hold nothing: no fold with either method, and the rim follows its curve."""
    m, P, E, t, cur, sl, Q, closed = _rocker_rim_moved(shared_meshes)
    for method in ("arap", "laplacian_cotan"):
        r = core.deform_to_curves(m.V, m.F, position=Q, rest=P, edges=E, t=t, curve_of_point=cur, method=method,
                                  closed=closed)
        assert r.quality["foldovers"] == 0, (method, r.quality["foldovers"])
        on = (1 - t[sl])[:, None] * r.X[E[sl, 0]] + t[sl][:, None] * r.X[E[sl, 1]]
        assert np.linalg.norm(on - Q[sl], axis=1).mean() < 0.5 * m.h, method
        assert any("shorter than" in w for w in r.warnings), r.warnings


def test_fold_overs_counted_on_the_moving_triangles_only_are_all_of_them(bumps):
    """The fold-over count tests only triangles with a vertex that can move (a region of
    interest pins the rest exactly): a move that folds gives the same count and the same
    triangles as an independent test of every face."""
    V, F, res, P, E, t, cur = bumps
    pos = P.copy()
    pos[cur == 0, 0] += 0.5  # far enough sideways to fold the surface beside the line
    for roi in (0.0, 4.0):
        r = core.deform_to_curves(V, F, position=pos, rest=P, edges=E, t=t, curve_of_point=cur,
                                  method="laplacian_uniform", roi_distance=roi)
        N0, N1 = face_normals_areas(V, F)[0], face_normals_areas(r.X, F)[0]
        folded = np.flatnonzero(np.einsum("ij,ij->i", N0, N1) < 0)
        assert len(folded) > 0, roi
        assert r.quality["foldovers"] == len(folded) and np.array_equal(np.sort(r.quality["folded_faces"]), folded)
