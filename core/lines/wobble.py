"""Traced lines without the triangle pattern: smoothing a polyline along itself, on its edges.

A traced line has one point per mesh edge it crosses, at the zero of the linearly interpolated
extremality. Those zeros carry the fit's noise (float32 rounding amplified by the jet's third
derivatives, scan noise), so the line wobbles across its strip of triangles. Each pass here
moves every interior point towards the mean of its two neighbours (the ends of an open line
stay), then back onto its own edge (a, b), where the edge crosses the line through q along the
polyline's tangent (edges within 30 degrees of the tangent leave their point where it is;
t is clamped to [0, 1]). The points keep their edges (the binding stays exact, the line stays
on the surface); only t changes. A pass is Taubin's (1995) pair of steps q = p + s (mean of
the neighbours - p) with s = 0.5 then -0.53: a zig-zag (the shortest wavelength) goes at once,
while a curve of radius R sampled every s moves by about 0.01 s^2 / R (plain smoothing:
s^2 / 4R per step).

Wobble of a polyline: its length over the length of its own smoothed version (1 for a line
that follows its curve, more for one that zig-zags).
"""

from __future__ import annotations

import numpy as np

from .feature_line import polyline_length

__all__ = ["STRAIGHTEN_PASSES", "mean_wobble", "smooth_along_edges", "wobble"]

STRAIGHTEN_PASSES = 4
TAUBIN_LAMBDA, TAUBIN_MU = 0.5, -0.53  # Taubin (1995): the zig-zag goes, a curve does not shrink


def _smoothed(P: np.ndarray, closed: bool, step: float = 0.5) -> np.ndarray:
    """p_i + step ((p_{i-1} + p_{i+1}) / 2 - p_i); the ends of an open line stay."""
    if closed:
        return P + step * (0.5 * (np.roll(P, 1, axis=0) + np.roll(P, -1, axis=0)) - P)
    Q = P.copy()
    Q[1:-1] += step * (0.5 * (P[:-2] + P[2:]) - P[1:-1])
    return Q


def _tangents(P: np.ndarray, closed: bool) -> np.ndarray:
    """Unit central-difference tangents (one-sided at the ends of an open line)."""
    if closed:
        d = np.roll(P, -1, axis=0) - np.roll(P, 1, axis=0)
    else:
        d = np.empty_like(P)
        d[1:-1] = P[2:] - P[:-2]
        d[0], d[-1] = P[1] - P[0], P[-1] - P[-2]
    return d / np.maximum(np.linalg.norm(d, axis=1), 1e-300)[:, None]


def wobble(P: np.ndarray, closed: bool, passes: int = 4) -> float:
    """Length of the polyline P over the length of P smoothed ``passes`` times with plain
    steps of 0.5 (free in space: a yardstick, not the straightening), >= 1 in practice."""
    if len(P) < 3:
        return 1.0
    Q = P
    for _ in range(passes):
        Q = _smoothed(Q, closed)
    return polyline_length(P, closed) / max(polyline_length(Q, closed), 1e-300)


def smooth_along_edges(line, V: np.ndarray, passes: int = STRAIGHTEN_PASSES) -> None:
    """Smooth a traced line (in place: ``t``, ``points``, ``length``) along itself, every point
    kept on its edge (see the module docstring). Lines of fewer than 3 points stay."""
    if len(line.points) < 3 or passes < 1:
        return
    A, B = V[line.edges[:, 0]], V[line.edges[:, 1]]
    AB = B - A
    den = np.maximum(np.einsum("ij,ij->i", AB, AB), 1e-300)
    P, t = line.points, line.t
    for step in (TAUBIN_LAMBDA, TAUBIN_MU) * passes:
        Q = _smoothed(P, line.closed, step)
        T = _tangents(P, line.closed)
        # the edge crosses the smoothed curve where it meets the line through q along the tangent
        nrm = AB - np.einsum("ij,ij->i", AB, T)[:, None] * T
        nn = np.einsum("ij,ij->i", nrm, nrm)
        ok = nn > 0.25 * den  # edges at more than 30 degrees to the line
        tt = np.einsum("ij,ij->i", Q - A, nrm) / np.maximum(nn, 1e-300)
        t = np.where(ok, np.clip(tt, 0.0, 1.0), t)
        P = (1.0 - t)[:, None] * A + t[:, None] * B  # the binding's own formula
    line.t, line.points = t, P
    line.length = polyline_length(P, line.closed)


def mean_wobble(lines) -> float:
    """The length-weighted mean wobble of the lines (1.0 when there are none)."""
    lines = [ln for ln in lines if len(ln.points) >= 3]
    if not lines:
        return 1.0
    return float(np.average([wobble(ln.points, ln.closed) for ln in lines], weights=[ln.length for ln in lines]))
