"""Curvature edits of a region bounded by feature lines (Zhou et al. 2011, §3.2).

The region's interior vertices are the unknowns; everything else, the enclosing lines' edge
vertices included, is pinned, so the rest of the mesh stays untouched. Targets come from the
tensor estimator on the current shape: flatten (0, 0), scale (s k1, s k2), invert
(-k2, -k1): convex <-> concave, with kmax' = -kmin.
"""

from __future__ import annotations

import numpy as np

from ..errors import CrestlineError, InputError, OptionError
from ..mesh import grow_rings, interior_vertices, vertices_of
from ..mesh.cleaning import solver_mesh
from ..validation import as_triangles, as_vertices
from .engine import OptimizeResult, optimize_on, targets_on

__all__ = ["REGION_OPS", "region_targets", "edit_region", "planarize_enclosing_lines"]

REGION_OPS = ("flatten", "scale", "invert")


def region_targets(k1: np.ndarray, k2: np.ndarray, op: str, s: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Target (kmax, kmin) from the current ones; kmax >= kmin is kept."""
    if op == "flatten":
        return np.zeros_like(k1), np.zeros_like(k2)
    if op == "scale":
        if s == 0:
            raise OptionError("scale factor 0 flattens: use flatten")
        a, b = s * k1, s * k2
        return np.maximum(a, b), np.minimum(a, b)
    if op == "invert":
        return -k2, -k1
    raise OptionError(f"op must be one of {', '.join(REGION_OPS)}, not {op!r}")


def planarize_enclosing_lines(X: np.ndarray, F: np.ndarray, face_region: np.ndarray, region: int | list[int],
                              lines: list, *, tol: float = 1e-6, iterations: int = 20):
    """Zhou et al. §3.2: before flattening, project the line points that bound the region (those
    on an edge with a vertex of the region) onto their common best-fit plane and deform the mesh
    (ARAP, constrained by those points only) to follow. ``lines``: records with ``edges`` (p, 2)
    and ``t`` (p,) on this mesh.

    Returns (X', {line index: (point mask, new positions of those points)}, the largest offset in
    h); X' is X and the dict empty when the boundary is already planar within ``tol`` h.
    """
    from ..deform.job import deform_to_curves
    from ..lines.adjust import best_fit_plane
    from ..lines.binding import edge_rows, stack_lines

    X = as_vertices(X)
    F = as_triangles(F, len(X))
    face_region = _face_labels(face_region, len(F))
    h = float(np.mean(np.linalg.norm(X[F[:, 0]] - X[F[:, 1]], axis=1)))
    in_region = vertices_of(F, np.isin(face_region, _region_list(region, face_region)), len(X))
    pts, on_border = [], []
    for ln in lines:
        ei, ew = edge_rows(ln.edges, ln.t)
        pts.append(ew[:, :1] * X[ei[:, 0]] + ew[:, 1:] * X[ei[:, 1]])  # where the line is on X
        on_border.append(in_region[ei].any(axis=1))
    if not any(b.any() for b in on_border):
        raise CrestlineError("no feature line borders the region")
    P = np.concatenate([p[b] for p, b in zip(pts, on_border, strict=True)])
    if len(P) < 3:
        raise CrestlineError("the region's border has fewer than 3 line points: no plane fits them")
    c, nrm = best_fit_plane(P)
    offset = float(np.abs((P - c) @ nrm).max() / h)
    if offset <= tol:
        return X, {}, offset
    moved = {}
    position = []
    for i, (p, b) in enumerate(zip(pts, on_border, strict=True)):
        q = p.copy()
        q[b] -= np.outer((p[b] - c) @ nrm, nrm)
        position.append(q)
        if b.any():
            moved[i] = (b, q[b])
    # only the border points constrain the deformation: anchoring the lines' other points next
    # to moved ones (where lines meet at a corner) shears single triangles into fold-overs
    b = np.concatenate(on_border)
    _, edges, t, cur = stack_lines(lines)
    res = deform_to_curves(X, F, position=np.concatenate(position)[b], rest=np.concatenate(pts)[b], edges=edges[b],
                           t=t[b], curve_of_point=cur[b], method="arap", iterations=iterations)
    return res.X, moved, offset


def edit_region(X: np.ndarray, F: np.ndarray, face_region: np.ndarray, region: int | list[int], op: str, *,
                s: float = 1.0, reference: np.ndarray | None = None, band: int = 1, k_conf: float = 0.1,
                lines: list[np.ndarray] | None = None, soften: list[int] | None = None,
                conflict_ratio: float = 1e-2, **options) -> OptimizeResult:
    """Change the curvature of the faces labelled ``region`` (an int or a list) and optimise.

    ``face_region`` (m,) labels triangles (core.segmentation.segment_by_lines). Vertices all of
    whose faces lie in the region are free; the others are pinned. The targets apply to the
    region's vertices more than ``band`` rings from its border: the band lets the surface turn
    at the enclosing line (an inverted bump meets its rim in a crease), which a curvature target
    there would forbid. ``k_conf`` defaults lower than the engine's: with the border pinned, a
    stiffer conformal term keeps an inverted bump ~10 % shallower than its mirror image.

    Conflicts: ``lines`` (one vertex-index array per enclosing line) lets the result name them.
    When the energy cannot fall below ``conflict_ratio`` of its start, the pins of the lines
    that absorb the largest reaction forces are reported in ``diagnostics["conflicts"]`` (line,
    force) and the offered relaxation in ``diagnostics["relaxation"]``: soften those lines'
    pins (``soften=[...]``: a soft positional term, Zhou et al. eq. 6, instead of hard pins).
    """
    sm = solver_mesh(X, F, f"the region {op}")
    face_region = _face_labels(face_region, len(sm.keep))[sm.keep]
    X, F = sm.X, sm.F
    regions = _region_list(region, face_region)
    inside = np.isin(face_region, regions)
    if not inside.any():
        raise CrestlineError(f"region {regions.tolist()} has no faces")
    n = len(X)
    in_region = vertices_of(F, inside, n)
    free = interior_vertices(F, inside, n)
    if not free.any():
        raise CrestlineError("the region has no interior vertex to move")
    k1, k2 = targets_on(X, sm, where=in_region)
    a, b = region_targets(k1, k2, op, s)
    weight = (in_region & ~grow_rings(F, ~free, band)).astype(float) if band > 0 else in_region.astype(float)
    a = np.where(in_region, a, k1)
    b = np.where(in_region, b, k2)
    pinned = ~free
    soft_idx = None
    if soften and lines is not None:
        soft_idx = np.unique(np.concatenate([np.asarray(lines[i], np.int64) for i in soften]))
        pinned[soft_idx] = False
    res = optimize_on(X, sm, a, b, weight=weight, pinned=np.nonzero(pinned)[0], soft=soft_idx,
                      reference=reference, k_conf=k_conf, **options)
    res.diagnostics["conflicts"] = []
    if lines is not None and res.energies[-1] > conflict_ratio * res.energies[0]:
        forces = [float(res.pin_force[np.asarray(v, np.int64)].sum()) for v in lines]
        top = max(forces) if forces else 0.0
        res.diagnostics["conflicts"] = [(i, f) for i, f in enumerate(forces) if top > 0 and f >= 0.25 * top]
        res.diagnostics["relaxation"] = {"soften": [i for i, _ in res.diagnostics["conflicts"]]}
    return res


def _face_labels(face_region, m: int) -> np.ndarray:
    """(m,) int64 region label per input triangle (-1: none)."""
    lab = np.asarray(face_region)
    if lab.shape != (m,):
        raise InputError(f"face_region: expected one label per triangle ({m}), got shape {lab.shape}")
    if lab.size and not np.issubdtype(lab.dtype, np.integer):
        raise InputError(f"face_region: region labels must be integers, got {lab.dtype}")
    return lab.astype(np.int64, copy=False)


def _region_list(region, face_region: np.ndarray) -> np.ndarray:
    """The requested region labels, each an existing region."""
    regions = np.atleast_1d(np.asarray(region))
    if regions.size == 0:
        raise CrestlineError("no region given: choose a region (select its faces, or give its index)")
    if not np.issubdtype(regions.dtype, np.integer):
        raise InputError(f"region must be an integer label, got {regions.dtype}")
    count = int(face_region.max()) + 1 if len(face_region) else 0
    missing = regions[(regions < 0) | (regions >= count)]
    if len(missing):
        raise CrestlineError(f"region {int(missing[0])} does not exist: the mesh has {count} regions (0..{count - 1})")
    return regions
