"""Closed-form truths for the analytic test surfaces (independent of core)."""

import numpy as np
from scipy.optimize import minimize_scalar

ABC = (1.0, 0.7, 0.5)


def ellipsoid_principal_curvatures(P, a=1.0, b=0.7, c=0.5):
    """k1 >= k2 (convex-positive) at points P on x^2/a^2 + y^2/b^2 + z^2/c^2 = 1."""
    x, y, z = P.T
    D = x**2 / a**4 + y**2 / b**4 + z**2 / c**4
    K = 1 / ((a * b * c) ** 2 * D**2)
    H = (a * a + b * b + c * c - (P**2).sum(1)) / (2 * (a * b * c) ** 2 * D**1.5)
    r = np.sqrt(np.maximum(H * H - K, 0))
    return H + r, H - r


def ellipse(axis_u, axis_v, ru, rv, n=20000, t0=0.0, t1=2 * np.pi):
    """Points of the ellipse ru cos t e_u + rv sin t e_v, t in [t0, t1)."""
    t = np.linspace(t0, t1, n, endpoint=False)
    P = np.zeros((n, 3))
    P[:, axis_u] = ru * np.cos(t)
    P[:, axis_v] = rv * np.sin(t)
    return P


def ellipsoid_ridge_curves(a=1.0, b=0.7, c=0.5, n=20000):
    """The 6 extremality lines of the triaxial ellipsoid: name -> (kind, points, plane axis)."""
    ux = a * np.sqrt((a * a - b * b) / (a * a - c * c))
    uz = c * np.sqrt((b * b - c * c) / (a * a - c * c))
    tu = np.arctan2(uz / c, ux / a)  # parameter angle of the umbilic on the y = 0 ellipse (x = a cos t)
    xz = lambda t0, t1: ellipse(0, 2, a, c, n // 4, t0, t1)  # noqa: E731
    return {
        "z0": ("ridge", ellipse(0, 1, a, b, n), 2),
        "x0": ("valley", ellipse(1, 2, b, c, n), 0),
        "+a": ("min_hyperbolic", xz(-tu, tu), 1),
        "-a": ("min_hyperbolic", xz(np.pi - tu, np.pi + tu), 1),
        "+c": ("max_hyperbolic", xz(tu, np.pi - tu), 1),
        "-c": ("max_hyperbolic", xz(np.pi + tu, 2 * np.pi - tu), 1),
    }


def bump_valley_radius(height=0.3, sigma=0.25):
    """Radius where the radial (min) curvature of z = height exp(-r^2 / 2 sigma^2) is minimal."""
    def kr(r):
        e = np.exp(-r * r / (2 * sigma**2))
        f1 = -height * r / sigma**2 * e
        f2 = height * (r * r / sigma**4 - 1 / sigma**2) * e
        return -f2 / (1 + f1 * f1) ** 1.5  # convex-positive with the normal pointing up

    return minimize_scalar(kr, bounds=(0.3, 0.7), method="bounded", options={"xatol": 1e-10}).x


def planar_grid(k: int = 40):
    """A unit-spaced planar grid of k x k quads, each split into two triangles: (V, F), with
    (k + 1)^2 vertices, vertex (x, y) at index x (k + 1) + y."""
    x, y = np.meshgrid(np.arange(k + 1.0), np.arange(k + 1.0), indexing="ij")
    V = np.stack([x.ravel(), y.ravel(), np.zeros(x.size)], 1)
    g = (np.arange(k)[:, None] * (k + 1) + np.arange(k)[None, :]).ravel()
    F = np.concatenate([np.stack([g, g + k + 1, g + k + 2], 1), np.stack([g, g + k + 2, g + 1], 1)])
    return V, F
