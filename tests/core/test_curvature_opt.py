"""The curvature-optimisation engine: exact gradients, scale behaviour, a sphere grown by
halving its curvatures, soft point constraints and cancellation."""

import numpy as np
import pytest

from core.editing.engine import optimize_curvature, target_curvatures
from core.editing.tensor import CurvatureTopology, curvature_energy, tensor_curvatures
from samples import shapes


@pytest.mark.parametrize("smooth", [False, True])
def test_curvature_energy_gradient_matches_finite_differences(smooth):
    V, F = shapes.ellipsoid(500)
    topo = CurvatureTopology.build(F, len(V))
    rng = np.random.default_rng(0)
    X = V + 0.01 * rng.normal(size=V.shape)
    a, b, w = np.full(len(X), 2.0), np.full(len(X), 0.5), rng.random(len(X))
    E, G = curvature_energy(X, topo, a, b, w, smooth=smooth)
    h = 1e-5
    for v in rng.choice(len(X), 6, replace=False):
        for c in range(3):
            D = np.zeros_like(X)
            D[v, c] = 1.0
            fd = (curvature_energy(X + h * D, topo, a, b, w, smooth=smooth)[0]
                  - curvature_energy(X - h * D, topo, a, b, w, smooth=smooth)[0]) / (2 * h)
            assert abs(fd - G[v, c]) <= 1e-5 * max(abs(fd), 1e-3), (v, c, fd, G[v, c])


def test_tensor_curvatures_of_a_sphere_and_their_scaling():
    V, F = shapes.ellipsoid(4000, 1.0, 1.0, 1.0)
    topo = CurvatureTopology.build(F, len(V))
    k1, k2, A = tensor_curvatures(V, topo)
    # the one-ring estimator is noisy per vertex on an irregular mesh, unbiased on average
    assert abs(np.mean(0.5 * (k1 + k2)) - 1.0) < 0.01 and np.median(np.abs(k1 - 1)) < 0.15
    assert abs(A.sum() - 4 * np.pi) < 0.01 * 4 * np.pi
    j1, j2, _ = tensor_curvatures(2.0 * V, topo)
    assert np.allclose(j1, 0.5 * k1, rtol=1e-12) and np.allclose(j2, 0.5 * k2, rtol=1e-12)


def test_unedited_targets_cost_nothing_and_nothing_moves():
    V, F = shapes.ellipsoid(1500)
    k1, k2 = target_curvatures(V, F)
    r = optimize_curvature(V, F, k1, k2, pinned=[0], max_iterations=5)
    assert r.energies[0] < 1e-8 and np.abs(r.X - V).max() < 1e-9


def test_sphere_grows_to_radius_two_when_its_curvatures_are_halved():
    """Acceptance: targets kappa = 1/2 (the estimator's values halved), one vertex pinned
    (with it the translation; the centroid is measured): radius 2 within 1e-3."""
    V, F = shapes.ellipsoid(5000, 1.0, 1.0, 1.0)
    k1, k2 = target_curvatures(V, F)
    r = optimize_curvature(V, F, 0.5 * k1, 0.5 * k2, pinned=[0], max_iterations=300)
    R = np.linalg.norm(r.X - r.X.mean(0), axis=1)
    assert r.converged, r.message
    assert abs(R.mean() - 2.0) < 1e-3 and R.std() < 1e-3
    assert r.foldovers == 0 and r.worst_angle_deg >= 0.5 * r.diagnostics["worst_angle_before_deg"]
    assert r.pin_force[0] >= 0 and np.all(r.pin_force[1:] == 0)


def test_cancel_keeps_the_original_shape():
    V, F = shapes.ellipsoid(1500, 1.0, 1.0, 1.0)
    k1, k2 = target_curvatures(V, F)
    r = optimize_curvature(V, F, 0.5 * k1, 0.5 * k2, pinned=[0], progress=lambda it, E: it >= 3)
    assert r.cancelled and np.array_equal(r.X, V)


def test_targets_on_a_vertex_subset_match_the_whole_mesh():
    V, F = shapes.gaussian_bump(3000)
    where = np.linalg.norm(V[:, :2], axis=1) < 0.5
    k1, k2 = target_curvatures(V, F)
    j1, j2 = target_curvatures(V, F, where=where)
    assert np.allclose(j1[where], k1[where], rtol=0, atol=1e-12) and np.allclose(j2[where], k2[where], atol=1e-12)
    assert np.all(j1[~where] == 0)


def test_soft_points_hold_a_line_on_its_edges():
    """points=(C, P): points on the edges of a small polar cap held softly while the sphere grows
    (by translation it can keep them)."""
    from core.lines.binding import edge_rows, rows_matrix

    V, F = shapes.ellipsoid(2000, 1.0, 1.0, 1.0)
    k1, k2 = target_curvatures(V, F)
    E = F[V[F].mean(1)[:, 2] > 0.97][:, :2]
    C = rows_matrix(*edge_rows(E, np.full(len(E), 0.3)), len(V))
    r = optimize_curvature(V, F, 0.5 * k1, 0.5 * k2, points=(C, C @ V), max_iterations=300)
    h = float(np.mean(np.linalg.norm(V[F[:, 0]] - V[F[:, 1]], axis=1)))
    assert r.diagnostics["point_drift_h"] == pytest.approx(np.linalg.norm(C @ r.X - C @ V, axis=1).max() / h, rel=0.05)
    assert r.diagnostics["point_drift_h"] < 0.5  # held, although everything else doubles in size
    assert np.linalg.norm(r.X - r.X.mean(0), axis=1).max() > 1.5
