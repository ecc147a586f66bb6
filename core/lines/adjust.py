"""Adjustments of a feature line's points: straighten, planarise, circularise, smooth.

Each takes the (n, 3) points of one line and returns new points; the deformation then makes
the surface follow (Zhou et al. 2011, Fig. 1: an elliptical, non-planar line set made planar
and circular).
"""

from __future__ import annotations

import numpy as np

from ..errors import CrestlineError
from ..validation import as_points

__all__ = ["straighten", "planarize", "circularize", "smooth_line", "best_fit_plane", "best_fit_circle"]


def _check(P: np.ndarray, k: int) -> np.ndarray:
    P = as_points(np.asarray(P, np.float64).reshape(-1, 3), "line points")
    if len(P) < k:
        raise CrestlineError(f"the line has {len(P)} points; this adjustment needs at least {k}")
    return P


def straighten(P: np.ndarray, *, closed: bool = False) -> np.ndarray:
    """Points on the segment from the first to the last point, spaced as along the line."""
    P = _check(P, 2)
    if closed:
        raise CrestlineError("a closed line cannot be straightened: delete a point to open it first")
    a, b = P[0], P[-1]
    if np.linalg.norm(b - a) == 0:
        raise CrestlineError("the line's ends coincide (a closed line): it cannot be straightened")
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(P, axis=0), axis=1))])
    return a + (s / s[-1])[:, None] * (b - a)


def best_fit_plane(P: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(centroid, unit normal) of the least-squares plane through P (PCA)."""
    c = P.mean(axis=0)
    _, _, vt = np.linalg.svd(P - c, full_matrices=False)
    return c, vt[-1]


def planarize(P: np.ndarray) -> np.ndarray:
    """Orthogonal projection of the points onto their best-fit plane."""
    P = _check(P, 3)
    c, n = best_fit_plane(P)
    return P - np.outer((P - c) @ n, n)


def best_fit_circle(P: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """(centre, unit normal, radius): the algebraic (Kasa) circle fit in the best-fit plane."""
    c, n = best_fit_plane(P)
    u = np.cross(n, [1.0, 0, 0] if abs(n[0]) < 0.9 else [0, 1.0, 0])
    u /= np.linalg.norm(u)
    v = np.cross(n, u)
    x, y = (P - c) @ u, (P - c) @ v
    A = np.column_stack([x, y, np.ones_like(x)])
    sol, *_ = np.linalg.lstsq(A, x * x + y * y, rcond=None)
    cx, cy = sol[0] / 2, sol[1] / 2
    r = float(np.sqrt(max(sol[2] + cx * cx + cy * cy, 0.0)))
    return c + cx * u + cy * v, n, r


def circularize(P: np.ndarray) -> np.ndarray:
    """Points moved onto the best-fit circle (in the best-fit plane), keeping their angles."""
    P = _check(P, 3)
    sv = np.linalg.svd(P - P.mean(axis=0), compute_uv=False)
    if sv[1] <= 1e-9 * sv[0]:
        raise CrestlineError("the line's points are collinear: no circle fits them")
    centre, n, r = best_fit_circle(P)
    d = P - centre
    d -= np.outer(d @ n, n)
    nrm = np.linalg.norm(d, axis=1)
    if np.any(nrm == 0):
        raise CrestlineError("a point sits at the circle's centre: its direction is undefined")
    return centre + r * d / nrm[:, None]


def smooth_line(P: np.ndarray, *, closed: bool = False, iterations: int = 10, factor: float = 0.5) -> np.ndarray:
    """Laplacian smoothing along the polyline (ends fixed on open lines), Taubin-style
    (lambda/mu) so the line does not shrink."""
    P = _check(P, 3)
    lam, mu = factor, -factor / (1 - 0.1 * factor)
    X = P.copy()
    for _ in range(iterations):
        for f in (lam, mu):
            if closed:
                d = 0.5 * (np.roll(X, 1, axis=0) + np.roll(X, -1, axis=0)) - X
            else:
                d = np.zeros_like(X)
                d[1:-1] = 0.5 * (X[:-2] + X[2:]) - X[1:-1]
            X = X + f * d
    return X
