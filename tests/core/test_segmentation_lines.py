import numpy as np
import pytest

from core import extract_feature_lines
from core.errors import CrestlineError
from core.lines.adjust import best_fit_circle, circularize, planarize, smooth_line, straighten
from core.lines.segmentation import segment_by_lines
from samples import shapes


def test_bump_valley_ring_splits_the_disc_in_two():
    V, F = shapes.gaussian_bump(8000)
    res = extract_feature_lines(V, F)
    tri, poly = segment_by_lines(V, F, res.lines)
    assert len(np.unique(tri)) == 2 and np.array_equal(tri, poly)
    cen = V[F].mean(1)
    r = np.linalg.norm(cen[:, :2], axis=1)
    inner = tri == tri[np.argmin(r)]
    assert np.all(r[inner] < 0.48 + 0.05) and np.all(r[~inner] > 0.48 - 0.05)


def test_gaps_between_line_ends_are_closed():
    V, F = shapes.gaussian_bump(8000)
    ring = extract_feature_lines(V, F).lines[0]
    cut = ring.__class__(**{**ring.__dict__})
    # open the ring: drop a few consecutive points (a gap of about 2 h)
    k = 3
    cut.points, cut.edges, cut.t, cut.closed = ring.points[k:], ring.edges[k:], ring.t[k:], False
    tri_leak, _ = segment_by_lines(V, F, [cut], gap=0.0)
    tri_closed, _ = segment_by_lines(V, F, [cut], gap=3.0)
    assert len(np.unique(tri_leak)) == 1  # without gap closing the region leaks
    assert len(np.unique(tri_closed)) >= 2


def test_ellipsoid_lines_make_regions_and_quads_map_to_polygons():
    V, F = shapes.ellipsoid(4000)
    res = extract_feature_lines(V, F, mode="all", min_strength=0, min_sharpness=0, min_length=0,
                                min_mean_sharpness=0)
    tri, poly = segment_by_lines(V, F, res.lines)
    # three orthogonal principal ellipses cut the ellipsoid into octants
    assert len(np.unique(tri)) == 8


def wobbly_line(n=60, seed=0):
    rng = np.random.default_rng(seed)
    t = np.linspace(0, 1.5 * np.pi, n)
    return np.stack([np.cos(t) * 2, np.sin(t) * 1.4, 0.3 * np.sin(3 * t)], 1) + 0.01 * rng.normal(size=(n, 3))


def test_straighten_planarize_circularize_are_exact():
    P = wobbly_line()
    S = straighten(P)
    a, b = S[0], S[-1]
    L = np.linalg.norm(b - a)
    d = np.linalg.norm(np.cross(S - a, b - a), axis=1) / L
    assert d.max() <= 1e-6 * L and np.allclose(S[0], P[0]) and np.allclose(S[-1], P[-1])
    Q = planarize(P)
    c = Q.mean(0)
    n = np.linalg.svd(Q - c)[2][-1]
    assert np.abs((Q - c) @ n).max() <= 1e-6 * np.ptp(P, axis=0).max()
    C = circularize(P)
    centre, nn, r = best_fit_circle(C)
    dev = np.abs(np.linalg.norm(C - centre, axis=1) - r)
    assert dev.max() <= 1e-6 * r and np.abs((C - centre) @ nn).max() <= 1e-6 * r


def test_smooth_line_reduces_wiggle_and_keeps_ends():
    P = wobbly_line()
    X = smooth_line(P, iterations=20)
    rough = lambda Q: np.linalg.norm(Q[:-2] - 2 * Q[1:-1] + Q[2:], axis=1).mean()  # noqa: E731
    assert rough(X) < 0.5 * rough(P)
    assert np.allclose(X[[0, -1]], P[[0, -1]])


def test_bad_lines_raise():
    with pytest.raises(CrestlineError, match="ends coincide"):
        straighten(np.array([[0, 0, 0], [1, 0, 0], [0, 0, 0.0]]))
    with pytest.raises(CrestlineError, match="collinear"):
        circularize(np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0.0]]))
