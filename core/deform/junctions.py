"""Where feature lines meet, the moved line decides and the unmoved line bends to meet it.

An unmoved line whose points come within ``radius`` h of a moved point (lines that share a
corner, cross, or end near each other), or whose constraint row shares a mesh vertex with a
moved point's row, has a junction there. Keeping such points as anchors would contradict the
moved point (two rows on one vertex asking for different positions: the surface tears). Instead
every point of the unmoved line takes the displacement of its junction's moved point, scaled by
a falloff along the line's own arc length s from the junction:

    d(s) = d_junction * (1 + cos(pi * s / L)) / 2   for s < L,   0 beyond,

with L = ``length`` h; the nearest junction (along the line) wins. So lines that met before the
edit still meet after it, and the rest of the unmoved line stays where it was. Anchor rows of the
moved lines themselves that share a vertex with a handle row follow that handle the same way.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial

import numpy as np
from scipy.spatial import cKDTree

from ..linalg.cache import SameInputs
from ..linalg.rows import row_norms

__all__ = ["JUNCTION_RADIUS", "JUNCTION_LENGTH", "Junctions", "junction_displacements"]

JUNCTION_RADIUS = 3.0  # h: an unmoved point this close to a moved one is at a junction (measured on the
#: shared fandisk: at 1.5 h the smooth fillet lines 2.4-3.3 h beside a moved crease stay anchored and the
#: cotangent Laplacian folds 10 triangles between them; at 3 h neither method folds)
JUNCTION_LENGTH = 6.0  # h: the unmoved line bends back to its place over this arc length
_NEAR = SameInputs()  # the nearest moved point of every point, while the moved set is the same (live preview)


@dataclass
class Junctions:
    offset: np.ndarray  # (p, 3) displacement added to the anchors' targets (0 for the others)
    n_points: int  # anchor points that follow a moved line
    n_lines: int  # unmoved lines that bend at a junction
    n_shared: int  # anchor rows that shared a vertex with a handle row


def _arc_length(P: np.ndarray, closed: bool) -> tuple[np.ndarray, float]:
    seg = np.linalg.norm(np.diff(P, axis=0), axis=1)
    s = np.r_[0.0, np.cumsum(seg)]
    total = s[-1] + (float(np.linalg.norm(P[-1] - P[0])) if closed else 0.0)
    return s, total


def _along(s: np.ndarray, sj: np.ndarray, total: float, closed: bool) -> tuple[np.ndarray, np.ndarray]:
    """(distance along the line from every point to its nearest junction, that junction's index;
    of equally near junctions the first). The nearest is the next junction below or above s
    (or, on a closed line, the first or last: around the loop), found by binary search in the
    sorted junctions: O(p log j), no (p, j) table."""
    order = np.argsort(sj, kind="stable")
    ss = sj[order]
    group = np.searchsorted(ss, ss, side="left")  # sorted slot -> first slot of its equal values
    pos = np.searchsorted(ss, s, side="left")
    last = len(ss) - 1
    cand = [group[np.maximum(pos - 1, 0)], group[np.minimum(pos, last)]]
    if closed:
        cand += [np.zeros_like(pos), np.full_like(pos, group[last])]
    cand = np.stack(cand)  # (c, p) sorted slots
    d = np.abs(s[None, :] - ss[cand])
    if closed:
        d = np.minimum(d, total - d)
    idx = np.where(d == d.min(axis=0), order[cand], len(sj))  # ties: the smallest junction index
    pick = np.argmin(idx, axis=0)
    cols = np.arange(len(s))
    return d[pick, cols], idx[pick, cols]


def _falloff_plan(rest, curves, anchor, is_j, closed, h, length) -> tuple[np.ndarray, np.ndarray]:
    """(p,) falloff and (p,) junction point of every point: for the anchors of a line with
    junctions the cosine falloff of the arc length to its nearest junction along the line and
    that junction, for the others 0 and the point itself. The moved points' positions do not
    enter, so the live preview reuses the plan while the moved set is the same."""
    pts_all, fall_all, src_all = [], [], []
    for c in np.unique(curves[is_j]):  # one pass per line that meets a moved one
        pts = np.flatnonzero((curves == c) & anchor)
        cl = bool(closed[c]) if closed is not None and c < len(closed) else False
        s, total = _arc_length(rest[pts], cl and len(pts) == int((curves == c).sum()))
        jl = np.flatnonzero(is_j[pts])
        dist, k = _along(s, s[jl], total, cl)
        pts_all.append(pts)
        fall_all.append(np.where(dist < length * h,
                                 0.5 * (1.0 + np.cos(np.pi * np.minimum(dist / (length * h), 1.0))), 0.0))
        src_all.append(pts[jl][k])
    fall, src = np.zeros(len(rest)), np.arange(len(rest))  # as full arrays: the offsets are one gather
    if pts_all:
        pts = np.concatenate(pts_all)
        fall[pts], src[pts] = np.concatenate(fall_all), np.concatenate(src_all)
    return fall, src


_PLANS = [SameInputs() for _ in range(4)]  # one falloff plan per junction pass (live preview)


def _falloff_along_lines(rest, curves, anchor, is_j, src, closed, h, length, plan_cache=None):
    """(p, 3) offsets: every anchor of a line with junctions takes its nearest junction's source
    displacement (along the line) times the cosine falloff."""
    args = (rest, curves, anchor, is_j, closed, h, length)
    fall, j = _falloff_plan(*args) if plan_cache is None else plan_cache.get(args, partial(_falloff_plan, *args))
    return fall[:, None] * src[j]


@dataclass(frozen=True)
class _Entries:
    """The non-zero entries of the constraint rows: (vertex, row) of each, and those on a vertex
    that another row also uses (the only entries that can conflict) with compact row numbers."""

    rv: np.ndarray  # (e,) vertex of every entry
    rr: np.ndarray  # (e,) its row
    rows: np.ndarray  # (r,) the rows with an entry on a shared vertex
    sv: np.ndarray  # (s,) vertex of every shared entry, numbered 0 .. nv - 1 among the shared vertices
    sr: np.ndarray  # (s,) its row, as an index into ``rows``
    nv: int  # shared vertices


def _row_vertices(idx: np.ndarray, w: np.ndarray) -> _Entries:
    """The ``_Entries`` of the constraint rows ``idx``, ``w`` (p, k)."""
    used = w != 0
    rv, rr = idx[used], np.repeat(np.arange(len(idx)), used.sum(axis=1))
    first = np.full(int(idx.max()) + 1, len(idx), np.int64)
    np.minimum.at(first, rv, rr)
    last = np.full(len(first), -1, np.int64)
    np.maximum.at(last, rv, rr)
    shared = first[rv] != last[rv]
    rows, sr = np.unique(rr[shared], return_inverse=True)
    verts, sv = np.unique(rv[shared], return_inverse=True)
    return _Entries(rv, rr, rows, sv.reshape(-1), sr.reshape(-1), len(verts))


_ROW_VERTICES = SameInputs()


def _shares_vertex_with_moved(idx: np.ndarray, w: np.ndarray, moved: np.ndarray) -> bool:
    """Whether an anchor's constraint row shares a mesh vertex with a moved point's row (the only
    way an anchor conflicts with a handle when no anchor lies within the junction radius)."""
    e = _ROW_VERTICES.get((idx, w), lambda: _row_vertices(idx, w))
    rv, rr = e.rv, e.rr
    on_moved = np.zeros(int(idx.max()) + 1, bool)
    on_moved[rv[moved[rr]]] = True
    return bool(np.any(on_moved[rv] & ~moved[rr]))


def _largest_per_vertex(rv: np.ndarray, rr: np.ndarray, size: np.ndarray, n: int) -> np.ndarray:
    """(n,) the row asking the largest displacement of every vertex among the entries (rv, rr)
    (-1 where none)."""
    order = np.argsort(size[rr], kind="stable")
    best = np.full(n, -1, np.int64)
    best[rv[order]] = rr[order]
    return best


def _vertex_conflicts(e: _Entries, moved, disp, offset, h, curves):
    """Anchor rows that share a vertex with a row asking for a larger, different displacement:
    (p,) bool, and the displacement each should take (that of the vertex's largest row).

    Rows of the same unmoved line do not conflict: consecutive points of a traced line often
    sit on edges around one vertex, and their falloffs differ by the falloff's slope, not by a
    contradiction (counting them raised each group of such points to its neighbour's value, one
    vertex further per pass: a stair that stopped after the last pass with a 2.9 -> 1.2 h step
    between two points 0.2 h apart, which tore the rocker arm). A moved row still drags the anchor rows
    of its own line that share its vertex."""
    p = len(moved)
    out, target = np.zeros(p, bool), np.zeros((p, 3))
    R, rv, rr = e.rows, e.sv, e.sr  # a row alone on its vertices never conflicts: only the shared entries
    if not len(R):
        return out, target
    mv = moved[R]
    want = np.where(mv[:, None], disp[R], offset[R])
    size = row_norms(want)
    cur = curves[R]
    n = e.nv
    b1 = _largest_per_vertex(rv, rr, size, n)[rv]
    other = cur[rr] != cur[b1]  # entries whose line is not that of their vertex's largest row
    b2 = _largest_per_vertex(rv[other], rr[other], size, n)[rv]  # the largest row of another line
    b = np.where(other | mv[b1], b1, b2)
    has = b >= 0
    b = np.where(has, b, rr)
    bad = has & (~mv[rr]) & (size[b] > size[rr]) & (row_norms(want[b] - want[rr]) > 1e-6 * h)
    out[R[rr[bad]]] = True
    target[R[rr[bad]]] = want[b[bad]]
    return out, target


def junction_displacements(rest: np.ndarray, position: np.ndarray, idx: np.ndarray, w: np.ndarray,
                           moved: np.ndarray, curve_of_point: np.ndarray, closed: np.ndarray | None, h: float, *,
                           radius: float = JUNCTION_RADIUS, length: float = JUNCTION_LENGTH,
                           passes: int = 4) -> Junctions:
    """Displacements that make the anchors agree with the moved points (see the module docstring).

    ``idx``, ``w`` (p, k) are the points' constraint rows, ``moved`` (p,) the handles, ``closed``
    (c,) which curves are closed (default: none). A line that bends can meet a third line at a
    shared vertex (a corner); that line then bends too: up to ``passes`` rounds."""
    p = len(rest)
    if not moved.any() or moved.all():
        return Junctions(np.zeros((p, 3)), 0, 0, 0)
    disp = position - rest
    hi = np.flatnonzero(moved)
    curves = np.asarray(curve_of_point, np.int64)
    anchor = ~moved
    near_d, near_k = _NEAR.get((rest, moved, float(radius * h)),
                               lambda: cKDTree(rest[hi]).query(rest, distance_upper_bound=radius * h))
    is_j = anchor & np.isfinite(near_d)
    if not is_j.any() and not _shares_vertex_with_moved(idx, w, moved):
        return Junctions(np.zeros((p, 3)), 0, 0, 0)  # no unmoved point near a moved one: nothing bends
    src = np.zeros((p, 3))
    src[is_j] = disp[hi[near_k[is_j]]]
    offset = np.zeros((p, 3))
    shared = np.zeros(p, bool)
    entries = _ROW_VERTICES.get((idx, w), lambda: _row_vertices(idx, w))
    can_conflict = len(entries.rows) > 0
    for k in range(passes):  # pass 0 always runs: it adds the rows that share a vertex with a handle
        if can_conflict:
            conf, target = _vertex_conflicts(entries, moved, disp, offset, h, curves)
        else:  # no mesh vertex carries two rows: nothing conflicts, one pass
            conf, target = np.zeros(p, bool), src
        shared |= conf & ~is_j
        c = np.flatnonzero(conf)  # new: a conflict that is not a junction with that same source
        new = ~(is_j[c] & (row_norms(src[c] - target[c]) <= 1e-6 * h))
        if k > 0 and not new.any():
            break
        is_j |= conf
        src[conf] = target[conf]
        offset = _falloff_along_lines(rest, curves, anchor, is_j, src, closed, h, length,
                                      _PLANS[k] if k < len(_PLANS) else None)
        if not can_conflict:
            break
    moved_curve = np.zeros(curves.max() + 1, bool)
    moved_curve[curves[moved]] = True
    follow = row_norms(offset) > 0
    bent = np.unique(curves[follow])
    return Junctions(offset, int(follow.sum()), int((~moved_curve[bent]).sum()), int(shared.sum()))
