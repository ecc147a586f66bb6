"""Ridge and valley lines: zero crossings of the extremalities traced across triangles.

Extremality (Zhou et al. 2011, eq. 1): e_max = <grad k1, d1>, e_min = <grad k2, d2>. Principal
directions have no sign, so inside every triangle the directions of its corners are flipped to
agree with the first corner before e is linearly interpolated; a triangle whose three pairwise
orientations cannot be made consistent (a direction-field singularity, i.e. an umbilic) carries
no line. A crossing on edge (a, b) sits at ``t = e_a / (e_a - e_b)``, ``p = (1 - t) V[a] + t V[b]``.

Each triangle with two crossings holds one segment. Its type comes from the gradient of the
interpolated e along the mean direction (Cazals & Pouget 2005): e decreasing => the curvature is
a maximum. For the max family that is an elliptic "ridge"; for the min family, e increasing
(a minimum of k2) is the elliptic "valley". Segments join across shared edges into polylines
when they share the family and type. Salient lines (Zhou et al. eq. 2-3) additionally need
|k1| > |k2| (ridge) or |k2| > |k1| (valley).

Measures per line: length, strength = int |k| ds (scale-free), sharpness =
int |d^2 k / ds^2| ds * (half the largest bounding-box side)^2 (CGAL Ridges_3's normalisation).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from scipy.sparse import csgraph

from ..errors import OptionError
from ..mesh import TriMesh, prepare_mesh
from ..mesh.neighbours import ring_neighbourhoods, spread_neighbourhoods
from ..progress import checkpoint, stage
from .creases import BRIDGE_GAP, CREASE_ANGLE, auto_crease_angle, clear_of_creases, crease_lines, dihedral_angles
from .curvature import (
    MAX_NEIGHBOURS,
    MIN_NEIGHBOURS,
    CurvatureField,
    curvature_field,
    extremality_scale,
    smooth_extremality,
)
from .facets import off_the_facets
from .feature_line import KINDS, FeatureLine
from .noisy import above_roughness, place_on, smoothed_if_noisy, without_spurs
from .wobble import STRAIGHTEN_PASSES, mean_wobble, smooth_along_edges

__all__ = ["FeatureLine", "FeatureLines", "KINDS", "extract_feature_lines", "trace_lines"]

MODES = ("salient", "ridges", "valleys", "both", "all")
@dataclass
class FeatureLines:
    """Result of :func:`extract_feature_lines`."""

    lines: list[FeatureLine]
    h: float
    curvature: CurvatureField | None = None
    warnings: list[str] = field(default_factory=list)
    timings: dict[str, float] = field(default_factory=dict)
    n_rejected: int = 0
    settings: dict = field(default_factory=dict)  # choices made for this mesh (creases, their angle)

    def count(self, kind: str) -> int:
        return sum(1 for ln in self.lines if ln.kind == kind)


def _family_segments(mesh: TriMesh, d: np.ndarray, e: np.ndarray):
    """Per-triangle segments of the zero set of one extremality field.

    Returns (faces, edge ids (s, 2), t along E (s, 2), decreasing (s,) bool).
    """
    F = mesh.F
    dF = np.take(np.nan_to_num(d), F, axis=0)  # (m, 3, 3)
    eF = np.take(e, F, axis=0)  # (m, 3)
    s = np.sign(np.einsum("mij,mj->mi", dF, dF[:, 0]))
    s[s == 0] = 1.0
    s12 = np.sign(np.einsum("mj,mj->m", dF[:, 1], dF[:, 2]))
    regular = (s12 == s[:, 1] * s[:, 2]) & np.all(np.isfinite(eF), axis=1)
    ep = eF * s
    pos = ep >= 0
    cross = pos != np.roll(pos, -1, axis=1)  # local edge j: corner j -> j+1
    two = regular & (cross.sum(1) == 2)
    f = np.nonzero(two)[0]
    cj = cross[f]
    # local edges of the two crossings, in increasing order
    jj = np.argsort(~cj, axis=1, kind="stable")[:, :2]
    ea = np.take_along_axis(ep[f], jj, axis=1)
    eb = np.take_along_axis(ep[f], (jj + 1) % 3, axis=1)
    tl = ea / (ea - eb)
    va = np.take_along_axis(F[f], jj, axis=1)
    eid = np.take_along_axis(mesh.face_edges[f], jj, axis=1)
    t = np.where(mesh.E[eid, 0] == va, tl, 1.0 - tl)
    # type: gradient of the interpolated e along the mean oriented direction
    P = np.take(mesh.V, F[f], axis=0)
    nrm = np.cross(P[:, 1] - P[:, 0], P[:, 2] - P[:, 0])
    area2 = np.einsum("ij,ij->i", nrm, nrm)
    grad = np.zeros((len(f), 3))
    for i in range(3):  # sum over the three corners: grad phi_i = n x (p_{i+2} - p_{i+1}) / |n|^2
        grad += ep[f, i, None] * np.cross(nrm, P[:, (i + 2) % 3] - P[:, (i + 1) % 3])
    grad /= area2[:, None]
    dbar = np.einsum("mij,mi->mj", dF[f], s[f])
    decreasing = np.einsum("ij,ij->i", grad, dbar) < 0
    return f, eid, t, decreasing


def _ordered_lines(G, comp, keep, nseg, nnode, node_p, node_e, node_t, node_cls, strength, sharp, length):
    """Order the nodes of every kept component along its polyline with a single DFS.

    Every node has degree <= 2. A virtual root is joined to one start node per kept line (an
    end of an open line, any node of a closed one); a depth-first traversal from it then lists
    each line contiguously and in order.
    """
    nn = G.shape[0]
    deg = np.diff(G.indptr)
    kept = np.nonzero(keep)[0]
    if len(kept) == 0:
        return []
    start = np.full(len(nseg), -1)
    ends = np.nonzero(deg == 1)[0]
    start[comp[ends[::-1]]] = ends[::-1]
    anyn = np.full_like(start, -1)
    anyn[comp[::-1]] = np.arange(nn)[::-1]
    closed = nseg == nnode
    start = np.where(closed | (start < 0), anyn, start)
    s = start[kept]
    root = nn
    Gc = sp.coo_matrix(G)
    nodes_kept = keep[comp]
    m = nodes_kept[Gc.row] & nodes_kept[Gc.col]
    rows = np.concatenate([Gc.row[m], np.full(len(s), root), s])
    cols = np.concatenate([Gc.col[m], s, np.full(len(s), root)])
    Gk = sp.csr_matrix((np.ones(len(rows)), (rows, cols)), shape=(nn + 1, nn + 1))
    order = csgraph.depth_first_order(Gk, root, directed=False, return_predecessors=False)[1:]
    cut = np.nonzero(np.diff(comp[order]))[0] + 1
    lines = []
    for seg in np.split(order, cut):  # one iteration per kept line
        c = comp[seg[0]]
        P = node_p[seg]
        cl = bool(closed[c])
        L = float(length[c])
        lines.append(FeatureLine(
            kind=KINDS[int(node_cls[seg[0]])], points=P, edges=node_e[seg], t=node_t[seg], closed=cl,
            strength=float(strength[c]), sharpness=float(sharp[c]), length=L,
        ))
    return lines


def trace_lines(
    mesh: TriMesh,
    fld: CurvatureField,
    *,
    mode: str = "salient",
    min_strength: float = 0.0,
    min_sharpness: float = 0.0,
    min_length: float = 0.0,
    min_mean_sharpness: float = 0.0,
) -> tuple[list[FeatureLine], int]:
    """Trace and filter the lines of a curvature field (see the module docstring).

    ``mode``: "salient" (default: salient ridges and valleys), "ridges", "valleys" (salient
    only), "both" (elliptic ridges and valleys, salient or not) or "all" (every extremality
    line, hyperbolic ones too). ``min_length`` is in units of h; strength and sharpness are
    scale-free, and so is the mean sharpness ``sharpness * half_box / length`` (the average of
    |d^2 k / ds^2| * half_box^3), which tells a crisp extremum from the noise zero crossings of a
    surface with (near) constant curvature along its lines, such as a torus. Returns the lines
    and the number of lines the filters rejected.
    """
    if mode not in MODES:
        raise OptionError(f"unknown mode {mode!r}; choose one of {', '.join(MODES)}")
    V, E = mesh.V, mesh.E
    half_box = 0.5 * mesh.bbox_size
    seg_f, seg_e, seg_t, seg_c = [], [], [], []
    for fam, (d, e) in enumerate(((fld.d1, fld.e1), (fld.d2, fld.e2))):
        if mode == "ridges" and fam == 1 or mode == "valleys" and fam == 0:
            continue
        f, eid, t, dec = _family_segments(mesh, d, e)
        elliptic = dec if fam == 0 else ~dec
        k_own = fld.k1 if fam == 0 else fld.k2
        k_oth = fld.k2 if fam == 0 else fld.k1
        if mode != "all":
            keep = elliptic
            if mode != "both":
                a, b = E[eid, 0], E[eid, 1]
                ko = ((1 - t) * k_own[a] + t * k_own[b]).mean(1)
                kt = ((1 - t) * k_oth[a] + t * k_oth[b]).mean(1)
                keep &= np.abs(ko) > np.abs(kt)
            f, eid, t, elliptic = f[keep], eid[keep], t[keep], elliptic[keep]
        cls = np.where(elliptic, fam, 2 + fam)  # index into KINDS
        seg_f.append(f)
        seg_e.append(eid)
        seg_t.append(t)
        seg_c.append(cls)
    if not seg_f or sum(len(x) for x in seg_f) == 0:
        return [], 0
    eid = np.concatenate(seg_e)
    t = np.concatenate(seg_t)
    cls = np.concatenate(seg_c)
    # graph: nodes are (edge, class) crossings, segments join them
    node_key = eid * 4 + cls[:, None]
    keys, node = np.unique(node_key.ravel(), return_inverse=True)
    node = node.reshape(-1, 2)
    nn = len(keys)
    node_edge = keys // 4
    node_cls = keys % 4
    node_t = np.zeros(nn)
    node_t[node.ravel()] = t.ravel()
    a, b = E[node_edge, 0], E[node_edge, 1]
    node_p = (1 - node_t)[:, None] * V[a] + node_t[:, None] * V[b]
    kfam = np.where((node_cls % 2 == 0)[:, None], np.stack([fld.k1[a], fld.k1[b]], 1),
                    np.stack([fld.k2[a], fld.k2[b]], 1))
    pfam = np.where((node_cls % 2 == 0)[:, None], np.stack([fld.P1[a], fld.P1[b]], 1),
                    np.stack([fld.P2[a], fld.P2[b]], 1))
    node_k = (1 - node_t) * kfam[:, 0] + node_t * kfam[:, 1]
    node_P = (1 - node_t) * pfam[:, 0] + node_t * pfam[:, 1]
    G = sp.coo_matrix((np.ones(len(node)), (node[:, 0], node[:, 1])), shape=(nn, nn))
    G = (G + G.T).tocsr()
    ncomp, comp = csgraph.connected_components(G, directed=False)
    # per-line measures from segments, vectorised
    seg_len = np.linalg.norm(node_p[node[:, 0]] - node_p[node[:, 1]], axis=1)
    seg_comp = comp[node[:, 0]]
    length = np.bincount(seg_comp, seg_len, ncomp)
    k_seg = 0.5 * (np.abs(node_k[node[:, 0]]) + np.abs(node_k[node[:, 1]]))
    p_seg = 0.5 * (np.abs(node_P[node[:, 0]]) + np.abs(node_P[node[:, 1]]))
    strength = np.bincount(seg_comp, seg_len * k_seg, ncomp)
    sharp = np.bincount(seg_comp, seg_len * p_seg, ncomp) * half_box**2
    nseg = np.bincount(seg_comp, minlength=ncomp)
    nnode = np.bincount(comp, minlength=ncomp)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean_sharp = np.where(length > 0, sharp * half_box / length, 0.0)
    keep = (length >= min_length * mesh.h) & (strength >= min_strength) & (sharp >= min_sharpness)
    keep &= (mean_sharp >= min_mean_sharpness) & (nseg > 0)
    lines = _ordered_lines(G, comp, keep, nseg, nnode, node_p, E[node_edge], node_t,
                           node_cls, strength, sharp, length)
    return lines, int(np.sum(~keep & (nseg > 0)))


def extract_feature_lines(
    vertices,
    faces,
    *,
    mode: str = "salient",
    neighbours: int = 40,
    smoothing: int = 0,
    min_strength: float = 1.0,
    min_sharpness: float = 5.0,
    min_length: float = 4.0,
    min_mean_sharpness: float = 30.0,
    creases: bool | str = "auto",
    crease_angle: float = CREASE_ANGLE,
    sharp_edges: np.ndarray | None = None,
    crease_clearance: float = 2.0,
    crease_gap: float = BRIDGE_GAP,
    denoise: bool | str = "auto",
    straighten: int = STRAIGHTEN_PASSES,
    keep_field: bool = False,
) -> FeatureLines:
    """Ridges and valleys of a mesh as polylines bound to its edges.

    Parameters
    ----------
    vertices : (n, 3) float; faces : (m, 3|4) int or a list of polygons.
    mode : "salient" | "ridges" | "valleys" | "both" | "all" (see :func:`trace_lines`).
    neighbours : K of the jet fits; raise it (60-100) on noisy meshes.
    smoothing : Laplacian passes on the extremalities (noise setting, Zhou et al. §2.1).
    min_strength, min_sharpness : scale-free thresholds (see the module docstring).
    min_length : minimum line length in units of the mean edge length h.
    min_mean_sharpness : minimum mean sharpness (see :func:`trace_lines`).
    creases : also return the sharp creases as exact lines along mesh edges (creases.py): edges
        with a dihedral angle above ``crease_angle`` degrees, and the (k, 2) ``sharp_edges``
        the caller marks; smooth lines are cut back to ``crease_clearance`` h from them. "auto"
        (default): only on meshes clean enough for it, with the threshold raised on rough ones
        (creases.auto_crease_angle); the choice is in ``settings``.
    crease_gap : a crease broken by less sharp edges (a remeshed scan's rim) is one line across
        gaps up to this many h (creases.bridge_gaps; 0: every piece on its own).
    denoise : trace the lines on a feature-preserving smoothed copy and bind them to the input
        (noisy.py): "auto" (default) when the mesh is noisy (its typical dihedral angle is high
        and smoothing removes most of it), True always, False never. ``settings`` says what
        was measured and whether it was done.
    straighten : passes that smooth every traced line along itself, its points kept on their
        edges (wobble.py; 0: the raw zero crossings). ``settings["wobble"]`` is the traced lines'
        length-weighted wobble after them, ``"wobble_traced"`` before.

    Returns
    -------
    FeatureLines whose ``.lines`` reference ``vertices`` by index.
    """
    t0 = time.perf_counter()
    mesh = prepare_mesh(vertices, faces)
    if not MIN_NEIGHBOURS <= neighbours <= MAX_NEIGHBOURS:
        raise OptionError(f"neighbours = {neighbours}: a degree-4 jet fit needs between {MIN_NEIGHBOURS} "
                          f"and {MAX_NEIGHBOURS} vertices")
    if creases not in (True, False, "auto"):
        raise OptionError(f"creases must be True, False or 'auto', not {creases!r}")
    if not (np.isfinite(crease_gap) and crease_gap >= 0.0):
        raise OptionError(f"crease_gap = {crease_gap}: give a gap of 0 (no bridging) or more mean edge lengths")
    if not 0.0 < crease_angle < 180.0:
        raise OptionError(f"crease_angle = {crease_angle}: give an angle between 0 and 180 degrees")
    if denoise not in (True, False, "auto"):
        raise OptionError(f"denoise must be True, False or 'auto', not {denoise!r}")
    if not (isinstance(straighten, int | np.integer) and straighten >= 0):
        raise OptionError(f"straighten must be a whole number of passes >= 0, not {straighten!r}")
    t_dn = time.perf_counter()
    # one pass over the edges serves the noise check, the creases and the facet kinks
    edge_angles = dihedral_angles(mesh)
    if denoise is not False:
        with stage(0.0, 0.1):  # the extraction's own progress starts at 0.1
            Vs, noise_info = smoothed_if_noisy(mesh, force=denoise is True, dihedral=edge_angles)
        t_dn = time.perf_counter() - t_dn
        if Vs is not None:
            # an organic copy has no creases (noisy.py), unless they are asked for
            no_marks = sharp_edges is None or not len(sharp_edges)
            copy_creases = False if creases == "auto" and noise_info["organic"] and no_marks else creases
            with stage(0.1, 1.0):
                res = extract_feature_lines(Vs, mesh.F, mode=mode, neighbours=neighbours, smoothing=smoothing,
                                            min_strength=min_strength, min_sharpness=min_sharpness,
                                            min_length=min_length, min_mean_sharpness=min_mean_sharpness,
                                            creases=copy_creases, crease_angle=crease_angle, sharp_edges=sharp_edges,
                                            crease_clearance=crease_clearance, denoise=False,
                                            # the filter's creases: bridging them joins its noise
                                            crease_gap=0.0,
                                            straighten=straighten, keep_field=keep_field)
            kept = without_spurs(above_roughness(res.lines, res.h, min_strength, noise_info["smoothed_dihedral_deg"]),
                                 res.h)
            res.n_rejected += len(res.lines) - len(kept)
            res.lines = kept  # judged on the copy, where they were traced
            place_on(res.lines, mesh.V)
            traced = [ln for ln in res.lines if not ln.crease]
            for ln in traced:  # and straightened on the mesh as it is
                smooth_along_edges(ln, mesh.V, straighten)
            res.settings["wobble"] = mean_wobble(traced)
            res.h = mesh.h
            angles = (f"typical edge angle {noise_info['typical_dihedral_deg']:.0f} deg, "
                      f"{noise_info['smoothed_dihedral_deg']:.0f} after smoothing")
            said = (f"the lines were traced on a feature-preserving smoothed copy ({angles}) and bound to the "
                    "mesh as it is" if denoise is True else
                    f"the mesh is noisy ({angles}): the lines were traced on a feature-preserving smoothed "
                    "copy and bound to the mesh as it is")
            if copy_creases is False and creases is not False:
                said += " (an organic shape: no sharp creases)"
            res.warnings = list(mesh.warnings) + [said] + [
                w for w in res.warnings if w not in mesh.warnings]
            res.settings = {**res.settings, "denoised": True, **{f"noise_{k}": v for k, v in noise_info.items()}}
            res.timings = {"noise_check": t_dn, **res.timings}
            return res
    else:
        noise_info, t_dn = {}, 0.0
    t1 = time.perf_counter()
    checkpoint(0.1)
    # creases first: the jet fits must not reach across them (a fit spanning a crease sees a
    # rounded corner and makes smooth lines beside it, and curvature on flat faces)
    settings = {"creases": bool(creases), "crease_angle": crease_angle if creases else None}
    dihedral = edge_angles if creases else None
    if creases == "auto":
        angle, noise = auto_crease_angle(mesh, crease_angle, dihedral)
        settings.update(creases=angle is not None, crease_angle=angle, typical_dihedral_deg=noise)
    walls, clines, on = None, [], None
    if settings["creases"]:
        clines, on, crease, bridged, joined = crease_lines(mesh, angle=settings["crease_angle"], sharp=sharp_edges,
                                                           min_length=min_length, dihedral=dihedral, gap=crease_gap)
        settings["crease_bridged_edges"] = int(np.count_nonzero(bridged))
        settings["crease_joined_ends"] = joined
        walls = np.zeros(mesh.n_vertices, bool)
        walls[mesh.E[crease].ravel()] = True
    t1c = time.perf_counter()
    spread = float32_spread(mesh, neighbours)
    if spread < 1.0:  # float32 positions on a dense mesh: the same k points over a wider radius
        nb = spread_neighbourhoods(mesh.V, mesh.vertex_normals(), neighbours, spread,
                                   labels=mesh.parts()[1])  # no neighbour across a gap
    else:
        nb = ring_neighbourhoods(mesh.V, mesh.adjacency(), neighbours, walls=walls)
    settings["float32_sample"] = spread
    t1b = time.perf_counter()
    with stage(0.4, 0.95):  # at 100k: prepare 0.1 of the time, neighbourhoods 0.3, fits 0.55
        fld = curvature_field(mesh, neighbours=neighbours, neighbourhood=nb)
    passes = smoothing
    fld = smooth_extremality(mesh, fld, passes)
    t2 = time.perf_counter()
    checkpoint(0.95)
    lines, rejected = trace_lines(mesh, fld, mode=mode, min_strength=min_strength,
                                  min_sharpness=min_sharpness, min_length=min_length,
                                  min_mean_sharpness=min_mean_sharpness)
    wobble_traced = mean_wobble(lines)
    for ln in lines:  # one pass per line
        smooth_along_edges(ln, mesh.V, straighten)
    if settings["creases"]:
        wanted = {"ridges": ("ridge",), "valleys": ("valley",)}.get(mode, ("ridge", "valley"))
        lines = clear_of_creases(lines, mesh.V, on, mesh.h, crease_clearance, min_length)
    # straightened and cut back from the creases: what is left of a line is judged
    lines, n_facet = off_the_facets(lines, mesh, edge_angles[0])
    if settings["creases"]:
        lines += [ln for ln in clines if ln.kind in wanted]
    t3 = time.perf_counter()
    warnings = list(mesh.warnings)
    if mesh.n_unreferenced:
        warnings.append(f"{mesh.n_unreferenced} vertices belong to no face: ignored")
    return FeatureLines(
        lines=lines, h=mesh.h, curvature=fld if keep_field else None, warnings=warnings,
        timings={"noise_check": t_dn, "prepare": t1 - t0 - t_dn, "creases": t1c - t1, "neighbours": t1b - t1c,
                 "fit": t2 - t1b, "trace": t3 - t2},
        n_rejected=rejected, settings={**settings, "smoothing": passes, "denoised": False,
                                       "wobble_traced": wobble_traced, "facet_lines": n_facet,
                                       "wobble": mean_wobble([ln for ln in lines if not ln.crease]),
                                       **{f"noise_{k}": v for k, v in noise_info.items()}},
    )


#: float32 rounding of the positions (eps32 |V|max / h) against the extremality's own scale
#: (median |e| h^2, scale-free, curvature.extremality_scale). A degree-4 jet's third derivatives
#: carry the rounding divided by about r^3 sqrt(k): measured with the positions rounded to
#: float32, ellipsoids of 200k vertices (ratio 0.14) keep their one salient ridge, 300k (0.26)
#: break it into 3 pieces and 400k (0.37) into 5. Above FLOAT32_RATIO the fits take their k
#: points from a sample of the vertices (mesh.neighbours.spread_neighbourhoods), which widens
#: the radius by 1/sqrt(fraction) and divides the ratio by fraction^1.5, down to FLOAT32_TARGET:
#: 400k (fraction 0.12) one closed line 0.011 h from the true ridge's plane, 1M (0.05) 0.018 h; the
#: former remedy, 10 extremality smoothing passes, left 0.07 h and broke the 1M ridge. The
#: fandisk (rounding 2.1e-5 h, but ratio 0.002) keeps its rings and its float64 lines edge for
#: edge. Below FLOAT32_ROUNDING (ellipsoids of 100k, 1.3e-5 h) nothing is measured at all.
FLOAT32_ROUNDING = 1.5e-5
FLOAT32_RATIO = 0.2
FLOAT32_TARGET = 0.015


def float32_spread(mesh: TriMesh, neighbours: int = 40) -> float:
    """The fraction of the vertices the jet fits sample their neighbours from: 1 (the rings)
    for float64 data or when the float32 rounding is small against the extremality's scale,
    else (FLOAT32_TARGET / ratio)^(2/3), at least 4 k / n."""
    V = mesh.V
    h = mesh.h
    rounding = float(np.finfo(np.float32).eps * np.abs(V).max()) / h if len(V) else 0.0
    if rounding < FLOAT32_ROUNDING or not np.array_equal(V, V.astype(np.float32)):
        return 1.0
    scale = extremality_scale(mesh, neighbours)
    if scale <= 0 or rounding < FLOAT32_RATIO * scale:
        return 1.0
    return float(max((FLOAT32_TARGET * scale / rounding) ** (2.0 / 3.0), 4.0 * neighbours / len(V)))
