import numpy as np
import pytest
from analytic import ellipsoid_principal_curvatures

from core import principal_curvatures
from core.errors import OptionError
from samples import shapes


def test_unit_sphere_is_convex_positive_and_flips_with_orientation():
    V, F = shapes.ellipsoid(6000, 1.0, 1.0, 1.0)
    f = principal_curvatures(V, F)
    assert np.allclose(f.k1, 1.0, atol=2e-3) and np.allclose(f.k2, 1.0, atol=2e-3)
    assert np.all(np.einsum("ij,ij->i", f.N, V) > 0.99)  # outward normals
    g = principal_curvatures(V, F[:, ::-1])
    assert np.allclose(g.k1, -1.0, atol=2e-3) and np.allclose(g.k2, -1.0, atol=2e-3)


def test_ellipsoid_curvatures_match_closed_form():
    V, F = shapes.ellipsoid(20000)
    R = shapes.random_rotation(5)
    f = principal_curvatures(V @ R.T, F)
    k1, k2 = ellipsoid_principal_curvatures(V)
    assert np.max(np.abs(f.k1 - k1)) < 2e-3 * np.max(k1)
    assert np.max(np.abs(f.k2 - k2)) < 2e-3 * np.max(k1)
    # principal directions are orthonormal and tangent
    assert np.allclose(np.einsum("ij,ij->i", f.d1, f.d2), 0, atol=1e-9)
    assert np.allclose(np.einsum("ij,ij->i", f.d1, f.N), 0, atol=1e-9)


def test_ellipsoid_extremality_matches_finite_differences_of_k1():
    """e1 = dk1/dd1: compare with the closed-form k1 differentiated along the fitted d1."""
    V, F = shapes.ellipsoid(20000)
    f = principal_curvatures(V, F)
    abc = np.array([1.0, 0.7, 0.5])

    def k1_at(P):
        P = P / np.linalg.norm(P / abc, axis=1, keepdims=True)  # back onto the ellipsoid
        return ellipsoid_principal_curvatures(P)[0]

    eps = 1e-4
    fd = (k1_at(V + eps * f.d1) - k1_at(V - eps * f.d1)) / (2 * eps)
    k1, k2 = ellipsoid_principal_curvatures(V)
    away = (k1 - k2) > 0.3  # away from the umbilics, where d1 is ill-defined
    err = np.abs(f.e1 - fd)[away]
    assert np.median(err) < 0.01 * np.median(np.abs(fd[away])) + 1e-3
    assert np.percentile(err, 99) < 0.05 * np.percentile(np.abs(fd[away]), 99)


@pytest.mark.parametrize("s", [1e-3, 1e3])
def test_curvature_scales_as_one_over_length(s):
    V, F = shapes.ellipsoid(3000)
    a = principal_curvatures(V, F)
    b = principal_curvatures(V * s, F)
    assert np.allclose(b.k1 * s, a.k1, rtol=1e-6, atol=1e-9)
    assert np.allclose(b.e1 * s * s, a.e1, rtol=1e-5, atol=1e-6 * np.abs(a.e1).max())


def test_too_small_neighbourhood_is_rejected():
    V, F = shapes.ellipsoid(500)
    with pytest.raises(OptionError, match="neighbours = 10"):
        principal_curvatures(V, F, neighbours=10)
