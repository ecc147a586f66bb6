"""Noisy meshes: trace the lines on a feature-preserving smoothed copy, bind them to the input.

Noise shows as roughness that smoothing removes. The typical dihedral angle (75th percentile
over interior edges, ``creases.crease_noise``) is a few degrees on CAD parts, 10-20 on scans
and coarse organic models, whatever their smoothing, and 40-56 on the shared meshes with
sigma = 0.3 h normal noise, which the default smoothing (Auto: the bilateral normal filter or
the plain Laplacian, core.smoothing) takes back to 2-11. A mesh is noisy when its typical
angle is above ``NOISY_DIHEDRAL`` and one smoothing divides it by at least ``NOISE_DROP``
(measured: clean meshes 1.0-1.8, noisy ones 4.6-23).

Lines are then extracted on the smoothed copy. It has the input's topology, so every point's
binding (edge a-b, t) holds for the input as it is: the points are placed at
(1 - t) V[a] + t V[b] of the input positions, on its surface.

The copy keeps some roughness (its typical dihedral angle theta, radians), and a zero crossing
of the extremality that this roughness makes collects strength (int |k| ds) along its whole
length. So a traced line of the copy must be stronger than ``min_strength`` by
``ROUGHNESS_STRENGTH`` theta per h of its length (:func:`above_roughness`). Measured on the six
shared meshes with sigma = 0.3 h (precision / recall against the clean lines): Max Planck 0.84 /
0.89 -> 0.88 / 0.88, the others within 0.01 (fewer lines: rocker arm 57 -> 51, bumpy cube 79 ->
71, Max Planck 68 -> 60); 1.0 theta (filtered after the lines were placed) took the bunny's
recall to 0.64.

The copy's creases are approximate too: its noise leaves spurs of one or two edges at the
corners (a valley edge where three ridges meet) and cuts short pieces between them, and the
crease network's repairs (bridges, joins) are not run on it, since they would join its noise.
So open crease lines of the copy shorter than ``SPUR_LENGTH`` h are dropped
(:func:`without_spurs`): noisy fandisk 59 -> 47 lines (clean: 42), precision and recall unchanged.
An organic copy (Auto smoothed it with the plain Laplacian because its filtered normals bend
everywhere) has no creases at all with the default ``creases="auto"``: an edge above the
threshold there is noise the smoothing left (noisy bunny, whose clean mesh has no crease: 21
crease lines on the copy; precision 0.86 -> 0.93).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..mesh import TriMesh
from .creases import crease_noise
from .feature_line import polyline_length

__all__ = ["NOISY_DIHEDRAL", "NOISE_DROP", "ROUGHNESS_STRENGTH", "smoothed_if_noisy", "place_on", "above_roughness",
           "SPUR_LENGTH", "without_spurs"]

NOISY_DIHEDRAL = 20.0  # degrees: below this typical dihedral angle no mesh is taken for noisy
NOISE_DROP = 3.0  # ...and above it, one smoothing must divide the typical angle by this much
ROUGHNESS_STRENGTH = 0.25  # a copy's line needs this x theta more strength per h of its length
SPUR_LENGTH = 3.0  # h: the copy's open crease lines shorter than this are its noise


def smoothed_if_noisy(mesh: TriMesh, *, force: bool = False,
                      dihedral: tuple[np.ndarray, np.ndarray] | None = None) -> tuple[np.ndarray | None, dict]:
    """(the smoothed positions, or None when the mesh is not noisy; what was measured).

    ``force`` smooths whatever the measures say (the explicit "on" setting); ``dihedral``:
    ``creases.dihedral_angles(mesh)`` when already computed."""
    from ..smoothing.ridge_constrained import smooth_keeping_lines  # the smoothing imports lines

    before = crease_noise(mesh, dihedral)
    info = {"typical_dihedral_deg": before}
    if before <= NOISY_DIHEDRAL and not force:
        return None, info
    none = np.zeros((0, 2), np.int64)
    # the fixed 10 solves, not the cross-validated count: that minimises the positions' error, while
    # the lines come from third derivatives, which want the smoother copy (noisy shared bunny:
    # precision 0.84 against 0.87 with the 4 solves GCV picks)
    res = smooth_keeping_lines(mesh.V, mesh.F, idx=none, w=np.zeros((0, 2)), cross_validate=False)
    after = crease_noise(dataclasses.replace(mesh, V=res.X))
    info.update(smoothed_dihedral_deg=after, smoothing_method=res.method, organic=res.organic)
    if not force and after * NOISE_DROP > before:
        return None, info
    return res.X, info


def place_on(lines, V: np.ndarray) -> None:
    """Move the lines' points (in place) to their bindings on the positions V; update lengths."""
    for ln in lines:  # one record per line
        ln.points = (1.0 - ln.t)[:, None] * V[ln.edges[:, 0]] + ln.t[:, None] * V[ln.edges[:, 1]]
        ln.length = polyline_length(ln.points, ln.closed)


def above_roughness(lines, h: float, min_strength: float, roughness_deg: float) -> list:
    """The traced lines (crease lines pass) whose strength exceeds
    ``min_strength + ROUGHNESS_STRENGTH * theta * length / h``, theta = ``roughness_deg`` in
    radians: the strength the copy's roughness alone gives a line of that length (module docstring)."""
    per_h = ROUGHNESS_STRENGTH * np.radians(roughness_deg) / h
    return [ln for ln in lines if ln.crease or ln.strength >= min_strength + per_h * ln.length]


def without_spurs(lines, h: float) -> list:
    """The lines but the copy's open crease lines shorter than ``SPUR_LENGTH`` h (module docstring)."""
    return [ln for ln in lines if not (ln.crease and not ln.closed and ln.length < SPUR_LENGTH * h)]
