"""Constraints from (edited) feature curves: which points are handles, anchors or free.

Input is what the feature object stores per point: the current position, ``crest_rest``,
``crest_edge`` (a, b) and ``crest_t``, plus the curve each point belongs to. A point is bound
only when ``binding.valid_bindings`` trusts its binding (a mesh edge, 0 <= t <= 1, the bound
point at its rest position). Every other point (drawn, subdivided, extruded or hand-edited in
Edit Mode) is projected onto the rest surface and bound to that triangle with barycentric
weights: from its rest position when that lies on the surface (within ``REST_ON_SURFACE`` h;
the point then moves the surface by its displacement, like a bound one), else from where it
is (a drawn point pulls the surface to itself).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import cKDTree

from ..errors import CrestlineError
from ..linalg.cache import SameInputs
from ..linalg.rows import row_norms
from ..lines.binding import bind_to_surface, edge_rows, valid_bindings
from ..validation import as_indices, as_points
from .junctions import JUNCTION_LENGTH, junction_displacements

__all__ = ["CurveConstraints", "constraints_from_curves", "REST_ON_SURFACE", "SPECK_LENGTH"]

REST_ON_SURFACE = 1.0  # h: an unbound point's rest this close to the surface is projected from there
#: h: an unmoved line shorter than this within ``junction_length`` of a moved point holds nothing. Its
#: few points cannot keep a shape; they only pin the surface where a moved line pulls it. Measured on
#: the shared rocker arm (its longest rim moved 5 h): 15 folded triangles with ARAP (17 with the
#: cotangent Laplacian) around two such specks (0.7 and 1.1 h long, crease pieces of a junction
#: cluster 3.5-5 h from the rim); none when they hold nothing. The same length as the network
#: rule's short pieces (lines.creases).
SPECK_LENGTH = 3.0
_SPECKS = SameInputs()  # the points of such lines, while the moved set is the same (live preview)


@dataclass
class CurveConstraints:
    idx: np.ndarray  # (p, 3) vertex indices (unused slots repeat a vertex with weight 0)
    w: np.ndarray  # (p, 3) weights
    targets: np.ndarray  # (p, 3)
    moved: np.ndarray  # (p,) bool: handle (moved) vs anchor
    fixed: np.ndarray  # (f,) vertex indices pinned at rest
    n_projected: int = 0
    n_moved: int = 0  # moved points before dropping rows that touch only pinned vertices
    projected: np.ndarray = field(default_factory=lambda: np.zeros(0, bool))  # (p_input,) per input point
    n_follow: int = 0  # anchor points that follow a moved line at a junction
    warnings: list[str] = field(default_factory=list)


def constraints_from_curves(
    V: np.ndarray,
    F: np.ndarray,
    position: np.ndarray,
    rest: np.ndarray,
    edges: np.ndarray,
    t: np.ndarray,
    curve_of_point: np.ndarray,
    *,
    h: float,
    free_unmoved_lines: bool = False,
    anchors: np.ndarray | None = None,
    roi_distance: float = 0.0,
    moved_tol: float = 1e-4,
    closed: np.ndarray | None = None,
    junction_length: float = JUNCTION_LENGTH,
    mesh_keys: np.ndarray | None = None,
    mesh_key: str | None = None,
) -> CurveConstraints:
    """Constraint rows for the deformation.

    ``moved_tol``, ``roi_distance`` and ``junction_length`` are in units of h. With
    ``roi_distance > 0`` only the vertices within that distance of a moved point are free; the
    rest are pinned. Unmoved lines that meet a moved one bend to meet it over
    ``junction_length`` (junctions.py; 0: they hold still, contradicting rows and all), and
    unmoved lines shorter than SPECK_LENGTH h within that distance of a moved point hold nothing.
    ``closed`` (c,) marks closed curves (for arc lengths along them). ``mesh_key``: a content
    key of (V, F) (and so of ``mesh_keys``), when the caller has one: the cached binding rows are
    then matched by it instead of by comparing the mesh arrays (0.5 ms an edit at 31k).
    """
    n = len(V)
    position = as_points(position, "curve point positions")
    p = len(position)
    rest = as_points(rest, "curve point rest positions", p)
    edges = np.asarray(edges).reshape(-1, 2).astype(np.int64) if p else np.zeros((0, 2), np.int64)
    if len(edges) != p:
        raise CrestlineError(f"curve point edges: expected {p} rows, got {len(edges)}")
    t = np.asarray(t, float).ravel()
    if len(t) != p:
        raise CrestlineError(f"curve point t: expected {p} values, got {len(t)}")
    curve_of_point = as_indices(curve_of_point, 2**62, "curve_of_point")  # labels: integral, >= 0
    if len(curve_of_point) != p:
        raise CrestlineError(f"curve_of_point: expected {p} values, got {len(curve_of_point)}")
    if p and (edges.max() >= n or edges.min() < 0):
        bad = int(np.sum((edges >= n).any(axis=1) | (edges < 0).any(axis=1)))
        raise CrestlineError(f"{bad} curve points reference vertices the mesh does not have (it has {n}): the mesh "
                             "was edited after extraction; run Extract Feature Lines again")
    warnings: list[str] = []
    mesh = (mesh_key,) if mesh_key is not None else (V, F, mesh_keys)
    rows = _ROWS.get((*mesh, edges, t, rest, float(h)), lambda: _binding_rows(V, F, edges, t, rest, h, mesh_keys))
    moved = row_norms(position - rest) > moved_tol * h
    far = rows.far
    idx, w = (rows.idx.copy(), rows.w.copy()) if len(far) else (rows.idx, rows.w)  # read-only unless rows change
    # a bound point asks its surface point to move by its own displacement: target =
    # C V + (position - rest). Equal to ``position`` when rest == C V, and immune to the float32
    # rounding of stored rest positions and t (a pure translation stays exact).
    on = rows.on_surface
    if rows.all_on_surface:
        targets = rows.surface + (position - rest)
    else:
        targets = position.copy()
        targets[on] = rows.surface[on] + (position[on] - rest[on])
    nproj = int((~rows.bound).sum())
    if nproj:
        dist = rows.rest_distance
        if len(far):  # drawn points pull the surface to where they are
            _, fp, bp, dp = bind_to_surface(V, F, position[far])
            idx[far], w[far] = fp, bp
            targets[far] = position[far]
            moved[far] = True
            dist = np.concatenate([dist, dp])
        warnings.append(f"{nproj} curve points had no valid mesh binding (drawn, subdivided or edited in Edit Mode) "
                        f"and were projected onto the surface (farthest {dist.max() / h:.1f} h away)")
    n_follow = 0
    if junction_length > 0 and p:
        jn = junction_displacements(rest, position, idx, w, moved, curve_of_point, closed, h, length=junction_length)
        targets += jn.offset
        n_follow = jn.n_points
        if jn.n_points:
            warnings.append(f"{jn.n_points} points of {jn.n_lines} unmoved lines that meet a moved line follow it "
                            f"(bending back over {junction_length:g} h); {jn.n_shared} of them shared a mesh vertex "
                            "with a moved point")
    keep = np.ones(p, dtype=bool)
    if junction_length > 0 and p and moved.any() and not free_unmoved_lines:
        speck = _SPECKS.get((rest, moved, curve_of_point, None if closed is None else np.asarray(closed, bool),
                             float(h), float(junction_length)),
                            lambda: _specks_near(rest, moved, curve_of_point, closed, h, junction_length))
        if speck.any():
            keep &= ~speck
            n_specks = len(np.unique(curve_of_point[speck]))
            warnings.append(f"{n_specks} unmoved lines shorter than {SPECK_LENGTH:g} h near the moved lines hold "
                            "nothing (a few points cannot keep a shape; pinned, they would crease the surface "
                            "the moved lines pull)")
    if free_unmoved_lines and p:
        moved_curve = np.zeros(curve_of_point.max() + 1, dtype=bool)
        moved_curve[curve_of_point[moved]] = True
        keep &= moved_curve[curve_of_point]
    fixed = np.zeros(n, dtype=bool)
    if anchors is not None and len(anchors):
        fixed[as_indices(anchors, n, "anchor vertices")] = True
    if roi_distance > 0 and np.any(moved):
        centres = np.concatenate([position[moved], rest[moved]])
        d, _ = cKDTree(centres).query(V, distance_upper_bound=roi_distance * h)
        fixed |= ~np.isfinite(d)
    # a constraint that only touches pinned vertices carries no information
    if fixed.any() or len(far):
        keep &= np.any(~fixed[idx] & (w != 0), axis=1)
    else:
        keep &= rows.weighted
    if keep.all():
        return CurveConstraints(idx=idx, w=w, targets=targets, moved=moved, fixed=np.flatnonzero(fixed),
                                n_projected=nproj, n_moved=int(moved.sum()), projected=~rows.bound, n_follow=n_follow,
                                warnings=warnings)
    return CurveConstraints(idx=idx[keep], w=w[keep], targets=targets[keep], moved=moved[keep],
                            fixed=np.nonzero(fixed)[0], n_projected=nproj, n_moved=int(moved.sum()),
                            projected=~rows.bound, n_follow=n_follow, warnings=warnings)


def _specks_near(rest: np.ndarray, moved: np.ndarray, curve: np.ndarray, closed: np.ndarray | None, h: float,
                 reach: float) -> np.ndarray:
    """(p,) bool: the points of the unmoved curves shorter than SPECK_LENGTH h (rest arc length,
    points consecutive per curve) with a point within ``reach`` h of a moved point."""
    labels, c = np.unique(curve, return_inverse=True)
    same = c[1:] == c[:-1]
    seg = np.where(same, row_norms(np.diff(rest, axis=0)), 0.0)
    length = np.bincount(c[1:], seg, len(labels))
    if closed is not None and len(closed):  # the closing segment of a closed curve (closed: by curve label)
        first = np.r_[0, np.flatnonzero(~same) + 1]
        last = np.r_[first[1:] - 1, len(c) - 1]
        lab = labels[c[first]]
        loop = (lab < len(closed)) & np.asarray(closed, bool)[np.minimum(lab, len(closed) - 1)]
        length += np.bincount(c[first], np.where(loop, row_norms(rest[last] - rest[first]), 0.0), len(labels))
    moved_curve = np.bincount(c, moved, len(labels)) > 0
    short = (length < SPECK_LENGTH * h) & ~moved_curve
    cand = short[c]
    if not cand.any():
        return cand
    d, _ = cKDTree(rest[moved]).query(rest[cand], distance_upper_bound=reach * h)
    near = np.zeros(len(labels), bool)
    near[c[cand][np.isfinite(d)]] = True
    return near[c]


@dataclass
class _BindingRows:
    """What the constraints take from the bindings and the rest surface alone (no positions)."""

    bound: np.ndarray  # (p,) bool: trusted binding (binding.valid_bindings)
    idx: np.ndarray  # (p, 3) rows: edge (a, b, a) for bound points, the projected triangle for the others
    w: np.ndarray  # (p, 3) their weights (0 for the far points, set per call)
    on_surface: np.ndarray  # (p,) bool: target = surface + (position - rest)
    surface: np.ndarray  # (p, 3) C V of those rows
    far: np.ndarray  # (f,) unbound points whose rest is off the surface: projected from their position
    rest_distance: np.ndarray  # (u - f,) how far the unbound, on-surface rests were from it
    all_on_surface: bool  # on_surface everywhere
    weighted: np.ndarray  # (p,) bool: the row has a non-zero weight (every row but far ones)


_ROWS = SameInputs()  # the last bindings' rows: the live preview repeats them on every edit


def _binding_rows(V, F, edges, t, rest, h, mesh_keys) -> _BindingRows:
    """Rows of the bound points, and of the unbound points projected onto the rest surface from
    their rest position when that lies on it (within ``REST_ON_SURFACE`` h)."""
    p = len(rest)
    bound = valid_bindings(V, F, edges, t, rest, h=h, mesh_keys=mesh_keys)
    idx = np.zeros((p, 3), np.int64)
    w = np.zeros((p, 3))
    ei, ew = edge_rows(edges[bound], t[bound])
    idx[bound, :2], w[bound, :2] = ei, ew
    idx[bound, 2] = ei[:, 0]
    surface = np.zeros((p, 3))
    surface[bound] = ew[:, :1] * V[ei[:, 0]] + ew[:, 1:] * V[ei[:, 1]]
    on_surface = bound.copy()
    ui = np.flatnonzero(~bound)
    far, dist = np.zeros(0, np.int64), np.zeros(0)
    if len(ui):
        _, fr, br, dr = bind_to_surface(V, F, rest[ui])
        on = np.isfinite(dr) & (dr <= REST_ON_SURFACE * h)
        idx[ui[on]], w[ui[on]] = fr[on], br[on]
        surface[ui[on]] = np.einsum("ij,ijk->ik", br[on], V[fr[on]])
        on_surface[ui[on]] = True
        far, dist = ui[~on], dr[on]
    out = _BindingRows(bound, idx, w, on_surface, surface, far, dist, bool(on_surface.all()), np.any(w != 0, axis=1))
    for a in (out.bound, out.idx, out.w, out.on_surface, out.surface, out.far, out.rest_distance, out.weighted):
        a.flags.writeable = False  # shared between calls
    return out
