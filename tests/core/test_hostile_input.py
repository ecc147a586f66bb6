"""Hostile input to every public core function: a named Crestline error or a correct result.

Each case states the outcome class: the error type and words of its message, or a result with
the property that makes it right (and the warning that says what was repaired)."""

import numpy as np
import pytest

import core
from core.errors import (
    CrestlineError,
    EmptyInputError,
    IndexRangeError,
    InputError,
    NoLinesError,
    NonFiniteError,
    OptionError,
)
from samples import shapes


@pytest.fixture(scope="module")
def bump():
    V, F = shapes.gaussian_bump(1500, 0.3, 0.25, 1.0)
    res = core.extract_feature_lines(V, F)
    tri, _ = core.segment_by_lines(V, F, res.lines)
    ln = max(res.lines, key=lambda ln: ln.length)
    return V, F, res, tri, ln


def _calls(V, F, bump):
    """Every public entry point, called on (V, F) with otherwise valid arguments from ``bump``."""
    V0, F0, res, tri, ln = bump
    E, t = ln.edges, ln.t
    c = np.zeros(len(t), np.int64)
    return {
        "extract": lambda: core.extract_feature_lines(V, F),
        "curvatures": lambda: core.principal_curvatures(V, F),
        "deform": lambda: core.deform_to_curves(V, F, position=ln.points + 0.01, rest=ln.points, edges=E, t=t,
                                                curve_of_point=c),
        "smooth": lambda: core.smooth_keeping_lines(V, F, idx=E, w=np.stack([1 - t, t], 1)),
        "segment": lambda: core.segment_by_lines(V, F, res.lines),
        "edit_feature": lambda: core.edit_feature(V, F, ln.points, "valley", "sharpen", max_iterations=2),
        "edit_region": lambda: core.edit_region(V, F, tri, 0, "invert", max_iterations=2),
        "restore": lambda: core.restore_curvature(V, F, V0, line_edges=E, line_t=t, max_iterations=2),
        "add_feature": lambda: core.add_feature(V, F, ln.points, "ridge", max_iterations=2),
    }


ENTRY_POINTS = ["extract", "curvatures", "deform", "smooth", "segment", "edit_feature", "edit_region", "restore",
                "add_feature"]


@pytest.mark.parametrize("name", ENTRY_POINTS)
def test_two_dimensional_vertices_are_refused_by_name(bump, name):
    V, F = bump[0], bump[1]
    with pytest.raises(InputError, match=r"\(n, 3\)"):
        _calls(V[:, :2], F, bump)[name]()


@pytest.mark.parametrize("name", ENTRY_POINTS)
def test_face_indices_out_of_range_are_refused(bump, name):
    V, F = bump[0], bump[1].copy()
    F[-1, 2] = len(V) + 3
    with pytest.raises(IndexRangeError, match=f"outside the {len(V)} vertices"):
        _calls(V, F, bump)[name]()


@pytest.mark.parametrize("name", ENTRY_POINTS)
def test_fractional_face_indices_are_refused_not_truncated(bump, name):
    V, F = bump[0], bump[1].astype(float)
    F[0, 0] += 0.5
    with pytest.raises(InputError, match="must be integers"):
        _calls(V, F, bump)[name]()


@pytest.mark.parametrize("name", ENTRY_POINTS)
def test_a_nan_vertex_is_named(bump, name):
    V, F = bump[0].copy(), bump[1]
    V[17] = np.nan
    with pytest.raises(NonFiniteError, match=r"1 of \d+ vertices have non-finite .*indices 17"):
        _calls(V, F, bump)[name]()


def test_no_vertices_and_one_triangle():
    with pytest.raises(EmptyInputError, match="no vertices"):
        core.extract_feature_lines(np.zeros((0, 3)), np.zeros((0, 3), int))
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    res = core.extract_feature_lines(V, [[0, 1, 2]])
    assert res.lines == []


def test_deform_without_points_says_there_are_no_lines(bump):
    V, F = bump[0], bump[1]
    with pytest.raises(NoLinesError, match="no feature curve points"):
        core.deform_to_curves(V, F, position=np.zeros((0, 3)), rest=np.zeros((0, 3)), edges=np.zeros((0, 2), int),
                              t=np.zeros(0), curve_of_point=np.zeros(0, int))


def test_smoothing_without_line_rows_is_plain_smoothing(bump):
    V, F = bump[0], bump[1]
    r = core.smooth_keeping_lines(V, F, idx=np.zeros((0, 2), int), w=np.zeros((0, 2)))
    assert np.isfinite(r.X).all() and np.abs(r.X - V).max() > 0


def test_shape_keeping_zero_without_lines_is_refused_not_collapsed():
    V, F = shapes.ellipsoid(800)
    for method in ("laplacian", "ridge"):
        with pytest.raises(OptionError, match="collapse to a point"):
            core.smooth_keeping_lines(V, F, idx=np.zeros((0, 2), int), w=np.zeros((0, 2)), method=method,
                                      **core.PAPER_PRESET)
    Vb, Fb = shapes.gaussian_bump(600)  # open mesh: the same refusal, not "singular"
    with pytest.raises(OptionError, match="collapse to a point"):
        core.smooth_keeping_lines(Vb, Fb, idx=np.zeros((0, 2), int), w=np.zeros((0, 2)), method="laplacian",
                                  **core.PAPER_PRESET)


def _with_degenerate_tail(V, F):
    """Two zero-area faces at the end of the list: one with a repeated corner, one collinear."""
    n = len(V)
    V2 = np.vstack([V, [[5.0, 5, 5], [6, 5, 5], [7, 5, 5]]])
    return V2, np.vstack([F, [[0, 0, 1], [n, n + 1, n + 2]]])


def test_degenerate_faces_at_the_end_keep_labels_aligned(bump):
    V, F, res, _, ln = bump
    V2, F2 = _with_degenerate_tail(V, F)
    tri, poly = core.segment_by_lines(V2, F2, res.lines)
    assert tri.shape == (len(F2),) and poly.shape == (len(F2),)
    assert (tri[-2:] == -1).all() and (tri[:-2] >= 0).all()
    r = core.edit_region(V2, F2, tri, int(tri.max()), "invert", max_iterations=5)
    assert np.isfinite(r.X).all() and any("zero-area" in w for w in r.warnings)
    c = np.zeros(len(ln.t), int)
    d = core.deform_to_curves(V2, F2, position=ln.points + [0, 0, 0.02], rest=ln.points, edges=ln.edges, t=ln.t,
                              curve_of_point=c, roi_regions=True)
    assert np.isfinite(d.X).all() and np.array_equal(d.X[-3:], V2[-3:])


@pytest.mark.parametrize("method", ["arap", "laplacian_cotan", "laplacian_uniform"])
def test_zero_area_faces_and_a_loose_vertex_do_not_make_the_solve_singular(bump, method):
    V, F, _, _, ln = bump
    V2, F2 = _with_degenerate_tail(V, F)
    V2 = np.vstack([V2, [[9.0, 9, 9]]])  # a loose vertex
    c = np.zeros(len(ln.t), int)
    d = core.deform_to_curves(V2, F2, position=ln.points + [0, 0, 0.02], rest=ln.points, edges=ln.edges, t=ln.t,
                              curve_of_point=c, method=method)
    assert np.isfinite(d.X).all() and d.handle_error < 0.1 * 0.02
    assert np.array_equal(d.X[-1], V2[-1])
    assert any("loose" in w for w in d.warnings) and any("zero-area" in w for w in d.warnings)


def test_curvature_edits_and_smoothing_leave_a_loose_vertex_alone(bump):
    V, F, _, _, ln = bump
    V2 = np.vstack([V, [[9.0, 9, 9]]])
    r = core.edit_feature(V2, F, ln.points, "valley", "sharpen", max_iterations=5)
    assert np.isfinite(r.X).all() and np.array_equal(r.X[-1], V2[-1])
    s = core.smooth_keeping_lines(V2, F, idx=ln.edges, w=np.stack([1 - ln.t, ln.t], 1))
    assert np.array_equal(s.X[-1], V2[-1])


def _deform(bump, **kw):
    V, F, _, _, ln = bump
    args = dict(position=ln.points + [0, 0, 0.02], rest=ln.points, edges=ln.edges, t=ln.t,
                curve_of_point=np.zeros(len(ln.t), int), method="laplacian_cotan")
    args.update(kw)
    return core.deform_to_curves(V, F, **args)


@pytest.mark.parametrize("case", ["t above 1", "t below 0", "t NaN", "not a mesh edge", "edge reversed"])
def test_bindings_that_cannot_be_trusted_are_projected(bump, case):
    _, _, _, _, ln = bump
    E, t = ln.edges.copy(), ln.t.copy()
    k = len(t) // 2
    if case == "t above 1":
        t[k] = 5.0
    elif case == "t below 0":
        t[k] = -4.0
    elif case == "t NaN":
        t[k] = np.nan
    elif case == "not a mesh edge":
        E[k] = [E[k, 0], E[k, 0] + 997]
    else:  # (b, a) with 1 - t: the same point, a valid binding
        E[k], t[k] = E[k, ::-1], 1 - t[k]
    r = _deform(bump, edges=E, t=t)
    assert r.n_projected == (0 if case == "edge reversed" else 1)
    assert r.handle_error < 0.1 * 0.02


def test_nan_curve_positions_are_named(bump):
    ln = bump[4]
    P = ln.points + 0.01
    P[3] = np.nan
    with pytest.raises(NonFiniteError, match="curve point positions"):
        _deform(bump, position=P)


def test_anchoring_every_vertex_says_so(bump):
    V = bump[0]
    with pytest.raises(CrestlineError, match="every vertex is pinned"):
        _deform(bump, anchors=np.arange(len(V)))


def test_regions_and_kinds_are_checked(bump):
    V, F, _, tri, ln = bump
    with pytest.raises(CrestlineError, match="region 99 does not exist"):
        core.edit_region(V, F, tri, 99, "invert")
    with pytest.raises(InputError, match="one label per triangle"):
        core.edit_region(V, F, tri[:-1], 0, "invert")
    with pytest.raises(OptionError, match="kind must be"):
        core.edit_feature(V, F, ln.points, "crease", "sharpen")
    with pytest.raises(NoLinesError, match="no points"):
        core.edit_feature(V, F, np.zeros((0, 3)), "ridge", "sharpen")


def _ridge_summary(res):
    return sorted((ln.kind, round(ln.length / res.h)) for ln in res.lines)


def test_inconsistent_winding_gives_the_lines_of_the_consistent_mesh():
    V, F = shapes.ellipsoid(3000)
    ref = core.extract_feature_lines(V, F)
    flip = np.random.default_rng(3).random(len(F)) < 0.5
    F2 = F.copy()
    F2[flip] = F2[flip][:, ::-1]
    res = core.extract_feature_lines(V, F2)
    assert [ln.kind for ln in res.lines] == [ln.kind for ln in ref.lines] == ["ridge"]
    assert np.allclose(res.lines[0].points, ref.lines[0].points)
    assert any(f"{int(flip.sum())} faces were wound against their neighbours" in w for w in res.warnings)


def test_a_moebius_band_is_reported_not_a_crash():
    t = np.linspace(0, 2 * np.pi, 61)[:-1]
    P = np.array([[(1 + s * np.cos(a / 2)) * np.cos(a), (1 + s * np.cos(a / 2)) * np.sin(a), s * np.sin(a / 2)]
                  for a in t for s in (-0.2, 0.2)])
    nn = len(t)
    F = []
    for i in range(nn):  # one quad strip, its last quad joined with a half twist
        j = (i + 1) % nn
        b0, b1 = (2 * j, 2 * j + 1) if j else (1, 0)
        F += [[2 * i, b0, 2 * i + 1], [2 * i + 1, b0, b1]]
    with pytest.raises(core.MeshError, match="non-orientable"):
        core.extract_feature_lines(P, F)


@pytest.mark.parametrize("scale", [1e-7, 1e7])
def test_scale_does_not_change_the_lines(scale):
    V, F = shapes.ellipsoid(3000)
    ref = core.extract_feature_lines(V, F)
    res = core.extract_feature_lines(V * scale, F)
    assert _ridge_summary(res) == _ridge_summary(ref)


def test_a_far_offset_keeps_the_lines():
    V, F = shapes.ellipsoid(3000)
    ref = core.extract_feature_lines(V, F)
    res = core.extract_feature_lines(V + 1e8, F)
    assert [ln.kind for ln in res.lines] == [ln.kind for ln in ref.lines]


def test_coincident_vertices_non_manifold_edges_and_holes():
    V, F = shapes.ellipsoid(2000)
    dup = np.vstack([V, V[:1]])  # a coincident copy of vertex 0, used by one extra face
    F2 = np.vstack([F, [[len(V), F[0, 1], F[0, 2]]]])  # that face makes the edge (F01, F02) non-manifold
    res = core.extract_feature_lines(dup, F2)
    assert any("non-manifold" in w for w in res.warnings)
    holed = F[np.linalg.norm(V[F].mean(1) - [0, 0, 0.5], axis=1) > 0.2]  # a hole at the top
    res = core.extract_feature_lines(V, holed)
    assert all(np.isfinite(ln.points).all() for ln in res.lines)


def test_mixed_polygons_and_many_islands():
    V, F = shapes.ellipsoid(2000)
    n = len(V)
    Vm = np.vstack([V, [[4.0, 0, 0], [5, 0, 0], [5, 1, 0], [4, 1, 0], [4.5, 0.5, 0.3]]])
    polys = [list(f) for f in F] + [[n, n + 1, n + 2, n + 3], [n + 1, n + 2, n + 4]]  # triangles, a quad, ...
    res = core.extract_feature_lines(Vm, polys)
    assert [ln.kind for ln in res.lines if not ln.crease] == ["ridge"]  # the pyramid's edges are creases
    tri, poly = core.segment_by_lines(Vm, polys, res.lines)
    assert len(poly) == len(polys) and len(tri) == len(F) + 3
    tet = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float) * 0.01
    tf = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    k = 1000
    Vi = np.vstack([V] + [tet + [3 + i % 40 * 0.05, i // 40 * 0.05, 0] for i in range(k)])
    Fi = np.vstack([F] + [tf + len(V) + 4 * i for i in range(k)])
    tri, poly = core.segment_by_lines(Vi, Fi, [])
    assert len(tri) == len(Fi) and tri.max() >= 1
