"""Feature lines against analytic truth (issue: feature lines, acceptance list)."""

import numpy as np
import pytest
from analytic import ABC, bump_valley_radius, ellipsoid_ridge_curves
from scipy.spatial import cKDTree

from core import extract_feature_lines
from core.errors import OptionError
from core.mesh import prepare_mesh
from samples import shapes

NO_FILTER = dict(min_strength=0, min_sharpness=0, min_length=0, min_mean_sharpness=0)
NOISE_SETTINGS = dict(neighbours=200, smoothing=30)  # documented in the README


def rotated_ellipsoid(n, seed=3):
    V, F = shapes.ellipsoid(n, *ABC)
    R = shapes.random_rotation(seed)
    return V, V @ R.T, F, R


def line_checks(res, R):
    """Per true curve: matched lines, distances of their points and the coverage."""
    truth = ellipsoid_ridge_curves(*ABC)
    out = {}
    used = set()
    for name, (kind, C, axis) in truth.items():
        tree = cKDTree(C)
        best = None
        for i, ln in enumerate(res.lines):
            if ln.kind != kind or i in used:
                continue
            P = ln.points @ R  # back to the ellipsoid's axes
            d, _ = tree.query(P)
            if best is None or d.mean() < best[1]:
                best = (i, d.mean(), P)
        assert best is not None, f"no {kind} line for the {name} curve"
        i, _, P = best
        used.add(i)
        # the distance to the true curve along the surface: the offset from its plane
        # (the curve is a plane section); chord-versus-surface sagitta is the mesh's, not the line's
        plane = np.abs(P[:, axis]) / res.h
        cover, _ = cKDTree(P).query(C)
        out[name] = (plane.mean(), plane.max(), np.max(cover) / res.h)
    return out


@pytest.fixture(scope="module")
def ellipsoid_100k():
    V0, V, F, R = rotated_ellipsoid(100_000)
    return extract_feature_lines(V, F, mode="all", **NO_FILTER), R


def test_ellipsoid_all_mode_10k_finds_exactly_the_six_lines():
    _, V, F, R = rotated_ellipsoid(10_000)
    res = extract_feature_lines(V, F, mode="all", **NO_FILTER)
    kinds = sorted(ln.kind for ln in res.lines)
    assert kinds == sorted(["ridge", "valley"] + ["max_hyperbolic"] * 2 + ["min_hyperbolic"] * 2)
    stats = line_checks(res, R)
    for name, (mean, mx, cover) in stats.items():
        assert mean <= 0.03 and mx <= 0.5 and cover <= 1.0, (name, mean, mx, cover)


def test_ellipsoid_all_mode_100k_accuracy(ellipsoid_100k):
    res, R = ellipsoid_100k
    assert len(res.lines) == 6
    closed = sorted(ln.closed for ln in res.lines)
    assert closed == [False] * 4 + [True] * 2
    for name, (mean, mx, cover) in line_checks(res, R).items():
        assert mean <= 0.01, (name, mean)
        assert mx <= 0.3, (name, mx)
        assert cover <= 1.0, (name, cover)  # every true curve covered within 1 h


def test_ellipsoid_salient_mode_is_the_one_ridge():
    V0, V, F, R = rotated_ellipsoid(10_000)
    res = extract_feature_lines(V, F)
    assert [ln.kind for ln in res.lines] == ["ridge"]
    ln = res.lines[0]
    assert ln.closed
    P = ln.points @ R
    assert np.max(np.abs(P[:, 2])) < 0.1 * res.h
    # every point is its own barycentric combination of its edge
    Q = (1 - ln.t)[:, None] * V[ln.edges[:, 0]] + ln.t[:, None] * V[ln.edges[:, 1]]
    assert np.allclose(Q, ln.points, atol=1e-12)
    assert np.all(ln.edges[:, 0] < ln.edges[:, 1]) and np.all((ln.t >= 0) & (ln.t <= 1))
    assert ln.length == pytest.approx(np.sum(np.linalg.norm(np.diff(P, axis=0, append=P[:1]), axis=1)))


def test_flipped_orientation_turns_the_ridge_into_a_valley():
    V0, V, F, R = rotated_ellipsoid(10_000)
    a = extract_feature_lines(V, F).lines
    b = extract_feature_lines(V, F[:, ::-1]).lines
    assert [ln.kind for ln in b] == ["valley"]
    d, _ = cKDTree(a[0].points).query(b[0].points)
    assert d.max() < 1e-9
    assert b[0].strength == pytest.approx(a[0].strength, rel=1e-9)


def test_torus_is_degenerate_and_gives_no_line():
    V, F = shapes.torus(10_000, 1.0, 0.4)
    V = V @ shapes.random_rotation(2).T
    assert extract_feature_lines(V, F).lines == []
    assert extract_feature_lines(V, F, mode="both").lines == []


def test_gaussian_bump_has_one_closed_valley_at_the_inflection_of_curvature():
    V, F = shapes.gaussian_bump(20_000, 0.3, 0.25)
    r_true = bump_valley_radius(0.3, 0.25)
    assert r_true == pytest.approx(0.480, abs=1e-3)
    res = extract_feature_lines(V, F)
    assert [(ln.kind, ln.closed) for ln in res.lines] == [("valley", True)]
    r = np.linalg.norm(res.lines[0].points[:, :2], axis=1)
    assert np.abs(r - r_true).max() < 0.5 * res.h


def test_noisy_ellipsoid_with_the_noise_settings():
    V, F = shapes.ellipsoid(10_000, *ABC)
    m = prepare_mesh(V, F)
    rng = np.random.default_rng(11)
    Vn = V + m.vertex_normals() * rng.normal(scale=0.1 * m.h, size=len(V))[:, None]
    res = extract_feature_lines(Vn, F, **NOISE_SETTINGS)
    truth = ellipsoid_ridge_curves(*ABC)["z0"][1]
    P = np.concatenate([ln.points for ln in res.lines])
    precision = np.mean(cKDTree(truth).query(P)[0] < 2 * m.h)
    recall = np.mean(cKDTree(P).query(truth)[0] < 2 * m.h)
    assert precision >= 0.9 and recall >= 0.9, (precision, recall)
    # and the default settings are measurably worse on the same mesh
    plain = extract_feature_lines(Vn, F)
    Pp = np.concatenate([ln.points for ln in plain.lines])
    assert np.mean(cKDTree(truth).query(Pp)[0] < 2 * m.h) < precision


@pytest.mark.parametrize("s", [1e-3, 1e3])
def test_scale_does_not_change_the_lines(s):
    _, V, F, _ = rotated_ellipsoid(10_000)
    a = extract_feature_lines(V, F, mode="all")
    b = extract_feature_lines(V * s, F, mode="all")
    assert len(a.lines) == len(b.lines) > 0
    for la, lb in zip(a.lines, b.lines, strict=True):
        assert la.kind == lb.kind and np.array_equal(la.edges, lb.edges)
        assert np.allclose(la.t, lb.t, atol=1e-6)
        assert lb.strength == pytest.approx(la.strength, rel=1e-6)
        assert lb.sharpness == pytest.approx(la.sharpness, rel=1e-5)
        assert lb.length == pytest.approx(la.length * s, rel=1e-9)


def test_boundaries_components_and_non_manifold_edges_do_not_crash():
    V1, F1 = shapes.gaussian_bump(3000)
    V2, F2 = shapes.ellipsoid(3000)
    V = np.vstack([V1, V2 + [3, 0, 0], [[0, 0, 2.0]]])
    F = np.vstack([F1, F2 + len(V1), [[F1[0, 0], F1[0, 1], len(V) - 1]]])  # a fin: non-manifold edge
    res = extract_feature_lines(V, F)
    assert any("non-manifold" in w for w in res.warnings)
    kinds = sorted(ln.kind for ln in res.lines)
    assert kinds == ["ridge", "valley"]  # the bump's valley and the ellipsoid's ridge


def test_unknown_mode_is_rejected():
    V, F = shapes.ellipsoid(500)
    with pytest.raises(OptionError, match="unknown mode 'ridgez'"):
        extract_feature_lines(V, F, mode="ridgez")


def test_float32_positions_at_400k_keep_the_salient_ridge_whole():
    """Blender stores positions as float32: at 400k vertices the rounding is 2.5e-5 h, which the
    third derivatives of the jet fit amplify (the rings' fits break the ridge into 5 pieces);
    the fits then take their neighbours from a sample of the vertices, over a wider radius."""
    V, F = shapes.ellipsoid(400_000, *ABC)
    res = extract_feature_lines(V.astype(np.float32).astype(np.float64), F)
    assert [ln.kind for ln in res.lines] == ["ridge"] and res.lines[0].closed
    assert 0.05 < res.settings["float32_sample"] < 0.3 and res.settings["smoothing"] == 0
    truth = ellipsoid_ridge_curves(*ABC)["z0"][1]
    d, _ = cKDTree(truth).query(res.lines[0].points)
    assert d.mean() <= 0.05 * res.h, d.mean() / res.h  # measured 0.019 h (float64 with rings: 0.014 h)
    plane = np.abs(res.lines[0].points[:, 2]).mean() / res.h  # the offset from the ridge's plane z = 0
    assert plane <= 0.03, plane  # measured 0.011 h
    assert extract_feature_lines(V, F).settings["float32_sample"] == 1.0  # float64 data keeps its rings


def test_spread_sample_has_no_pattern_of_the_vertex_order():
    """The sample the wide neighbourhoods come from is pseudo-random in the index: a grid's rows
    (the ellipsoid's vertex order) must not alias with it (a multiplicative hash did: neighbours
    150 h away). Every vertex's neighbours lie within the radius the fraction predicts."""
    from core.mesh.neighbours import sample_mask, spread_neighbourhoods

    V, F = shapes.ellipsoid(60_000, *ABC)
    m = prepare_mesh(V, F)
    for fraction in (0.1, 0.25):
        s = sample_mask(len(V), fraction)
        assert abs(s.mean() - fraction) < 0.01
        idx, valid = spread_neighbourhoods(m.V, m.vertex_normals(), 40, fraction)
        assert (idx[:, 0] == np.arange(len(V))).all() and valid.mean() > 0.97
        r = np.linalg.norm(m.V[idx] - m.V[:, None], axis=2).max(axis=1) / m.h
        expected = np.sqrt(40 / fraction / (2 * np.pi / np.sqrt(3)))  # a disc of 40 / fraction vertices
        assert np.percentile(r, 99) < 2 * expected, (np.percentile(r, 99), expected)


def test_unreferenced_vertices_are_ignored_and_said():
    """Vertices in no face (scans carry them) change nothing and cost nothing: the ring search's
    coverage counts only vertices on an edge (it used to grow all 8 rings everywhere, 2x slower)."""
    from core.mesh import prepare_mesh
    from core.mesh.neighbours import ring_neighbourhoods

    V, F = shapes.ellipsoid(4000, *ABC)
    W = np.vstack([V, np.random.default_rng(1).normal(size=(200, 3)) * 3])  # 5 % loose vertices
    a, b = extract_feature_lines(V, F), extract_feature_lines(W, F)
    assert [(x.kind, x.closed) for x in a.lines] == [(x.kind, x.closed) for x in b.lines]
    for x, y in zip(a.lines, b.lines, strict=True):
        assert np.array_equal(x.edges, y.edges) and np.allclose(x.points, y.points)
    assert "200 vertices belong to no face: ignored" in b.warnings and not a.warnings
    # the candidate rings stop growing as they do without the loose vertices
    m, mw = prepare_mesh(V, F), prepare_mesh(W, F)
    ia, _ = ring_neighbourhoods(m.V, m.adjacency(), 40, coverage=1.0, max_rings=8)
    ib, _ = ring_neighbourhoods(mw.V, mw.adjacency(), 40, coverage=1.0, max_rings=8)
    assert np.array_equal(np.sort(ia, 1), np.sort(ib[: len(V)], 1))


def test_jet_fits_stay_on_their_side_of_a_crease():
    """A roof (two planes meeting at 90 degrees): with the crease as a wall the fits off the
    crease see a plane (curvature 0), so the only line is the exact crease."""
    from core.lines.curvature import curvature_field
    from core.mesh import prepare_mesh
    from core.mesh.neighbours import ring_neighbourhoods

    n = 41
    x, y = np.meshgrid(np.linspace(-1, 1, n), np.linspace(-1, 1, n))
    V = np.column_stack([x.ravel(), y.ravel(), 1.0 - np.abs(x.ravel())])
    idx = np.arange(n * n).reshape(n, n)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel(), idx[1:, 1:].ravel(), idx[1:, :-1].ravel()
    F = np.vstack([np.column_stack([a, b, c]), np.column_stack([a, c, d])])
    res = extract_feature_lines(V, F)
    assert [(ln.kind, ln.crease) for ln in res.lines] == [("ridge", True)]
    m = prepare_mesh(V, F)
    walls = np.isclose(m.V[:, 0], 0.0)
    fld = curvature_field(m, neighbourhood=ring_neighbourhoods(m.V, m.adjacency(), 40, walls=walls))
    off = ~walls & np.isfinite(fld.k1)
    assert off.sum() > 0.9 * (~walls).sum() and np.abs(fld.k1[off]).max() < 1e-8
    blurred = curvature_field(m)  # without walls the fits near the crease see a rounded roof
    assert np.nanmax(np.abs(blurred.k1[~walls])) > 1.0


def faceted_tube(sides=24, per_side=8, levels=40, radius=1.0, height=2.0):
    """An open tube of ``sides`` flat facets, each ``per_side`` edges wide: (V, F, (k,) bool
    whether each vertex sits on a facet corner)."""
    i = np.arange(sides * per_side)
    k, f = i // per_side, (i % per_side) / per_side
    ang = 2 * np.pi * np.arange(sides + 1) / sides
    corner = np.stack([np.cos(ang), np.sin(ang)], 1) * radius
    ring = (1 - f)[:, None] * corner[k] + f[:, None] * corner[k + 1]
    z = np.linspace(0, height, levels)
    V = np.column_stack([np.tile(ring, (levels, 1)), np.repeat(z, len(ring))])
    n = len(ring)
    a = np.arange(n)[None, :] + n * np.arange(levels - 1)[:, None]
    b = a - a % n + (a + 1) % n
    F = np.concatenate([np.stack([a, b, a + n], -1).reshape(-1, 3), np.stack([b, b + n, a + n], -1).reshape(-1, 3)])
    return V, F, np.tile(i % per_side == 0, levels)


def test_facet_kinks_are_the_facet_corners_and_carry_no_lines():
    """A cylinder of flat facets bends only at the facet corners: those edges are the kinks, and
    once the fits resolve the facets no traced line runs along them (a 48-sided boss gave 48)."""
    from core.lines.creases import dihedral_angles
    from core.lines.facets import kink_edges

    V, F, on_corner = faceted_tube()
    m = prepare_mesh(V, F)
    dih, _ = dihedral_angles(m)
    kink = kink_edges(m, dih)
    vertical = m.V[m.E[:, 0], 2] != m.V[m.E[:, 1], 2]
    corner_edges = on_corner[m.E[:, 0]] & on_corner[m.E[:, 1]] & vertical  # along a facet corner
    assert np.array_equal(kink, corner_edges & (m.edge_faces[:, 1] >= 0))
    res = extract_feature_lines(V, F)
    assert res.lines == [] and res.settings["facet_lines"] > 0, (len(res.lines), res.settings["facet_lines"])
    Vs, Fs = shapes.ellipsoid(20_000)
    ms = prepare_mesh(Vs, Fs)
    assert not kink_edges(ms, dihedral_angles(ms)[0]).any()  # a smooth surface has no kinks


def test_float32_wide_fits_do_not_reach_across_a_gap():
    """The wide neighbourhoods of float32 meshes come from a k-d tree, which does not see the
    mesh: a second layer 3.6 h outside the big ellipsoid's tip (a copy of its cap, facing the same
    way, as a shell or a cloth over it would) lent the tip's fits its vertices and broke the
    ridge there. Candidates from another connected part are not used; the nearest usable ones
    take their place."""
    V, F = shapes.ellipsoid(400_000, *ABC)
    cap = V[:, 0] > 0.97
    fc = F[cap[F].all(axis=1)]
    keep = np.unique(fc)
    remap = np.full(len(V), -1)
    remap[keep] = np.arange(len(keep)) + len(V)
    Vc = np.vstack([V, V[keep] * 1.01]).astype(np.float32).astype(np.float64)
    res = extract_feature_lines(Vc, np.vstack([F, remap[fc]]))
    assert res.settings["float32_sample"] < 1.0
    inner = [ln for ln in res.lines if np.all(np.sum((ln.points / ABC) ** 2, axis=1) < 1.005)]
    assert [(ln.kind, ln.closed) for ln in inner] == [("ridge", True)], [(ln.kind, ln.closed) for ln in inner]
    plane = np.abs(inner[0].points[:, 2]).mean() / res.h
    assert plane <= 0.03, plane
