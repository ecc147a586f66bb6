"""Sharp creases as exact feature lines along mesh edges.

A crease edge is an interior manifold edge whose dihedral angle (between its two face normals)
exceeds ``angle`` degrees, or one the caller marks sharp (Blender's *sharp edge*). It is convex
(a ridge) when the far corner of the second face lies below the first face's plane, else
concave (a valley). Crease edges of one kind are chained through every vertex where exactly two
crease edges meet; vertices where three or more meet (corners) or where the kind changes end
the chains, so lines meeting at a corner share that end point. The points are the chain's
vertices, each bound to a crease edge at t = 0 or 1, so they lie exactly on the mesh.

A crease whose edges dip below the threshold here and there (a remeshed scan's rim, where the
triangles do not follow the crease) would break into pieces. The gaps are bridged by hysteresis
(as Canny's edge detector links strong edges through weak ones; :func:`bridge_gaps`): the
cheapest path of same-kind edges sharper than ``BRIDGE_LOW`` x the threshold, at most
``BRIDGE_GAP`` h long, from a piece's free end onward in its own direction to another piece.

A piece shorter than 3 h that ends within 1 h of another line's end but not at it (a zig-zag
through a cluster of junctions) joins the longest line of its kind ending where it ends
(:func:`_absorb_short`), so lines meet at their corners or keep apart.

Isolated short chains (both ends free, no junction on them, shorter than ``min_length`` h) are
noise and dropped. An end still within 1 h of other lines' ends runs on to the vertex most of
them end at, along one or two mesh edges (:func:`_snap_ends`): the lines meet at that corner.
A single edge shorter than 1 h that no such path joins, ending within 1 h of a line it does not
touch, is a speck of the tessellation and is dropped (:func:`_without_specks`).
Smooth extremality lines are cut back to ``clearance`` h from every crease
(:func:`clear_of_creases`), so no wobbling copy runs beside an exact crease.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse import csgraph
from scipy.spatial import cKDTree

from ..mesh import TriMesh, face_normals_areas
from .feature_line import FeatureLine

__all__ = ["CREASE_ANGLE", "dihedral_angles", "crease_edges", "crease_lines", "clear_of_creases", "crease_noise",
           "auto_crease_angle", "bridge_gaps"]

CREASE_ANGLE = 35.0  # degrees
NOISY_P75 = 15.0  # degrees: above this typical dihedral angle a mesh is a scan or noisy, not a CAD part
NOISE_FACTOR = 3.0  # a crease must be this many times sharper than the typical edge
BRIDGE_LOW = 0.5  # a gap in a crease is bridged over edges at least this fraction of the threshold
BRIDGE_GAP = 5.0  # h: the longest bridge (its cost: length x (threshold / angle)^2 per edge)
BRIDGE_TURN = 60.0  # degrees: a bridge leaves a free end at most this far from the end's direction
STRAIGHT = 140.0  # degrees: two lines whose courses at a junction are this far apart are one line through it


def crease_noise(mesh: TriMesh, dihedral: tuple[np.ndarray, np.ndarray] | None = None) -> float:
    """The typical dihedral angle of the mesh (75th percentile over interior edges, degrees): near
    0 on CAD parts and smooth meshes, 10-20 on scans and coarse organic models, 25+ when noisy.
    ``dihedral``: ``dihedral_angles(mesh)`` when already computed."""
    dih, _ = dihedral_angles(mesh) if dihedral is None else dihedral
    inner = mesh.edge_faces[:, 1] >= 0
    return float(np.percentile(dih[inner], 75)) if inner.any() else 0.0


def auto_crease_angle(mesh: TriMesh, angle: float = CREASE_ANGLE,
                      dihedral: tuple[np.ndarray, np.ndarray] | None = None) -> tuple[float | None, float]:
    """(the crease threshold for this mesh, or None for no creases; its typical dihedral angle).

    Creases are exact lines only where the mesh is clean enough for an edge's angle to mean a
    crease: on a noisy mesh (typical angle above NOISY_P75) every edge is "sharp" and the smooth
    lines (with the noise settings) are the better answer. Otherwise the threshold is ``angle``,
    raised to NOISE_FACTOR times the typical angle on rough meshes."""
    noise = crease_noise(mesh, dihedral)
    if noise > NOISY_P75:
        return None, noise
    return max(angle, NOISE_FACTOR * noise), noise


def dihedral_angles(mesh: TriMesh) -> tuple[np.ndarray, np.ndarray]:
    """(k,) angle between the two face normals of every edge of ``mesh.E`` (degrees; 0 on
    boundary and non-manifold edges) and (k,) bool: the edge is convex."""
    V, F, E, ef = mesh.V, mesh.F, mesh.E, mesh.edge_faces
    inner = ef[:, 1] >= 0
    N = face_normals_areas(V, F)[0]
    dih = np.zeros(len(E))
    f0, f1 = ef[inner, 0], ef[inner, 1]
    dih[inner] = np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", N[f0], N[f1]), -1.0, 1.0)))
    # the corner of f1 that is not on the edge (its three indices sum to a + b + far): below
    # f0's plane -> convex
    a, b = E[inner, 0], E[inner, 1]
    far = F[f1].sum(axis=1) - a - b
    convex = np.zeros(len(E), bool)
    convex[inner] = np.einsum("ij,ij->i", N[f0], V[far] - V[a]) < 0
    return dih, convex


def crease_edges(mesh: TriMesh, angle: float = CREASE_ANGLE, sharp: np.ndarray | None = None,
                 dihedral: tuple[np.ndarray, np.ndarray] | None = None):
    """(k,) bool crease mask over ``mesh.E``, (k,) dihedral angles (degrees), (k,) bool convex."""
    V, E, ef = mesh.V, mesh.E, mesh.edge_faces
    dih, convex = dihedral_angles(mesh) if dihedral is None else dihedral
    inner = ef[:, 1] >= 0
    crease = inner & (dih > angle)
    if sharp is not None and len(sharp):
        n = len(V)
        s = np.sort(np.asarray(sharp, np.int64).reshape(-1, 2), axis=1)
        keys = E[:, 0] * n + E[:, 1]
        pos = np.clip(np.searchsorted(keys, s[:, 0] * n + s[:, 1]), 0, len(keys) - 1)
        hit = pos[keys[pos] == s[:, 0] * n + s[:, 1]]
        crease[hit[inner[hit]]] = True
    return crease, dih, convex


def bridge_gaps(mesh: TriMesh, crease: np.ndarray, dih: np.ndarray, convex: np.ndarray, angle: float, *,
                low: float = BRIDGE_LOW, gap: float = BRIDGE_GAP, turn: float = BRIDGE_TURN) -> np.ndarray:
    """(k,) bool: ``crease`` (a mask over ``mesh.E``) with the edges of its bridges added.

    Per kind (convex, concave), one multi-source Dijkstra from the crease vertices over the
    interior edges of that kind at least ``low`` x ``angle`` sharp (cost |e| (angle / theta_e)^2,
    limit ``gap`` h) gives every reached vertex its nearest crease piece. An edge whose two
    vertices have different pieces is where their regions meet; the path through it joins them.
    Only paths from a free end (a vertex with one crease edge) that leave it within ``turn``
    degrees of its own direction count, so a crease continues, and parallel pieces on a fillet
    get no rungs; each free end takes its cheapest such bridge, at most one."""
    out = crease.copy()
    for kind in (True, False):
        same = convex == kind
        out |= _bridges(mesh, crease & same, dih, same, angle, low, gap, turn)
    return out


def _bridges(mesh: TriMesh, strong: np.ndarray, dih: np.ndarray, same: np.ndarray, angle: float, low: float,
             gap: float, turn: float) -> np.ndarray:
    """(k,) bool: the bridge edges between the crease pieces ``strong`` of one kind."""
    n, E, V, h = mesh.n_vertices, mesh.E, mesh.V, mesh.h
    add = np.zeros(len(E), bool)
    ids = np.flatnonzero(strong)
    deg = np.bincount(E[ids].ravel(), minlength=n)
    cand = np.flatnonzero((mesh.edge_faces[:, 1] >= 0) & same & ~strong & (dih >= low * angle))
    if not (deg == 1).any() or not len(cand):
        return add
    _, piece = csgraph.connected_components(
        sp.coo_matrix((np.ones(len(ids)), (E[ids, 0], E[ids, 1])), shape=(n, n)), directed=False)
    a, b = E[cand, 0], E[cand, 1]
    w = np.linalg.norm(V[a] - V[b], axis=1) * (angle / dih[cand]) ** 2
    G = sp.csr_matrix((np.r_[w, w], (np.r_[a, b], np.r_[b, a])), shape=(n, n))
    dist, pred, src = csgraph.dijkstra(G, indices=np.flatnonzero(deg > 0), return_predecessors=True,
                                       limit=gap * h, min_only=True)
    sa, sb = src[a], src[b]
    cost = dist[a] + w + dist[b]
    meet = (sa >= 0) & (sb >= 0) & (cost <= gap * h)
    meet[meet] = piece[sa[meet]] != piece[sb[meet]]
    # a free end's direction: from its one crease neighbour to it
    nb = np.full(n, -1)
    nb[E[ids, 0]], nb[E[ids, 1]] = E[ids, 1], E[ids, 0]
    cos_turn = np.cos(np.radians(turn))

    def leaves_straight(end, other):
        """the chord from a free end to the other attachment within ``turn`` of the end's direction"""
        d, c = V[end] - V[nb[end]], V[other] - V[end]
        return np.einsum("ij,ij->i", d, c) >= cos_turn * np.linalg.norm(d, axis=1) * np.linalg.norm(c, axis=1)

    m = np.flatnonzero(meet)
    ea, eb = deg[sa[m]] == 1, deg[sb[m]] == 1
    ok = (ea | eb) & (~ea | leaves_straight(sa[m], sb[m])) & (~eb | leaves_straight(sb[m], sa[m]))
    order = np.argsort(cost[m[ok]], kind="stable")
    m, ea, eb = m[ok][order], ea[ok][order], eb[ok][order]
    used = np.zeros(n, bool)
    keys = E[:, 0] * n + E[:, 1]
    for i, end_a, end_b in zip(m, ea, eb, strict=True):  # a few per piece
        u, v = sa[i], sb[i]
        if (end_a and used[u]) or (end_b and used[v]):
            continue
        used[u] |= end_a
        used[v] |= end_b
        add[cand[i]] = True
        for x in (a[i], b[i]):  # back along the predecessors to each piece
            while pred[x] >= 0:
                p = pred[x]
                add[np.searchsorted(keys, min(x, p) * n + max(x, p))] = True
                x = p
    return add


def _chains(E: np.ndarray, kind: np.ndarray, n: int):
    """Chains of crease edges (k', 2) with kinds (k',): list of (vertex order, edge rows, closed)."""
    deg = np.bincount(E.ravel(), minlength=n)
    kinds_at = np.zeros((n, 2), np.int64)
    np.add.at(kinds_at, (E.ravel(), np.repeat(kind.astype(np.int64), 2)), 1)
    through = (deg == 2) & (kinds_at.max(axis=1) == 2)  # two crease edges of one kind meet here
    # edge adjacency through "through" vertices: the two edges at such a vertex are one chain
    inc = np.argsort(E.ravel(), kind="stable")  # half-edge slots sorted by vertex
    vs = E.ravel()[inc]
    first = np.searchsorted(vs, np.arange(n))
    tv = np.flatnonzero(through)
    e1, e2 = inc[first[tv]] // 2, inc[first[tv] + 1] // 2
    k = len(E)
    A = sp.coo_matrix((np.ones(len(e1)), (e1, e2)), shape=(k, k))
    nc, comp = csgraph.connected_components(A, directed=False)
    order = np.argsort(comp, kind="stable")
    bounds = np.r_[0, np.cumsum(np.bincount(comp, minlength=nc))]
    out = []
    for c in range(nc):  # one walk per chain (a handful per part), in C through csgraph
        rows = order[bounds[c]:bounds[c + 1]]
        Ec = E[rows]
        verts, loc = np.unique(Ec, return_inverse=True)
        loc = loc.reshape(-1, 2)
        m = len(verts)
        G = sp.coo_matrix((np.ones(len(loc)), (loc[:, 0], loc[:, 1])), shape=(m, m))
        G = (G + G.T).tocsr()
        dloc = np.asarray(G.sum(axis=1)).ravel()
        ends = np.flatnonzero(dloc == 1)
        closed = len(ends) == 0
        walk = csgraph.depth_first_order(G, int(ends[0]) if len(ends) else 0, directed=False,
                                         return_predecessors=False)
        out.append((verts[walk], rows, closed))
    return out, deg


def _open_triangles(face_edges: np.ndarray, crease: np.ndarray, dih: np.ndarray) -> np.ndarray:
    """``crease`` less the least sharp edge of every triangle whose three edges are all creases: a
    crease runs along two of them (a zig-zag across a band of thin triangles), and the loop of
    three would make a detour line one or two edges long beside it."""
    tri = face_edges[crease[face_edges].all(axis=1)]
    if not len(tri):
        return crease
    out = crease.copy()
    out[tri[np.arange(len(tri)), np.argmin(dih[tri], axis=1)]] = False
    return out


def _open_length(V: np.ndarray, verts: np.ndarray) -> float:
    """Length of the polyline through V[verts] (not closed)."""
    return float(np.linalg.norm(np.diff(V[verts], axis=0), axis=1).sum())


def _without_detours(chains, V: np.ndarray, short: float):
    """The chains less the detours: open chains shorter than ``short`` whose two ends both lie on
    one other chain (a second way, one or two edges long, beside a crease through a band of
    thin triangles; a deformation would pull the two ways apart)."""
    test = [c for c, (v, _, closed) in enumerate(chains) if not closed and _open_length(V, v) < short]
    if not test:
        return chains
    verts = np.concatenate([v for v, _, _ in chains])  # (vertex, chain) pairs, sorted by vertex
    owner = np.repeat(np.arange(len(chains)), [len(v) for v, _, _ in chains])
    order = np.argsort(verts, kind="stable")
    verts, owner = verts[order], owner[order]

    def through(v):
        return set(owner[np.searchsorted(verts, v):np.searchsorted(verts, v, side="right")].tolist())

    drop = {c for c in test if (through(chains[c][0][0]) & through(chains[c][0][-1])) - {c}}  # a few
    return [ch for c, ch in enumerate(chains) if c not in drop]


def _end_pairs(chains, V: np.ndarray, near: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(owner, vid, pairs): the chain and the vertex of every open chain's two ends, in chain
    order and first end first (end 2j is a chain's first, 2j + 1 its last), and the pairs (k, 2)
    of ends of different chains within ``near`` of each other but not at one vertex."""
    ends = [(c, v[x]) for c, (v, _, closed) in enumerate(chains) if not closed for x in (0, -1)]
    if len(ends) < 2:
        return np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros((0, 2), np.int64)
    owner, vid = np.array(ends).T
    pairs = cKDTree(V[vid]).query_pairs(near, output_type="ndarray")
    return owner, vid, pairs[(vid[pairs[:, 0]] != vid[pairs[:, 1]]) & (owner[pairs[:, 0]] != owner[pairs[:, 1]])]


def _near_ends(chains, length: np.ndarray, V: np.ndarray, short: float, near: float) -> set[int]:
    """The open chains shorter than ``short`` (``length``: each chain's) with an end within
    ``near`` of another chain's end but not at it (the network rule: lines meet at their corners
    or keep apart)."""
    owner, _, pairs = _end_pairs(chains, V, near)
    c = owner[pairs.ravel()]
    return {int(x) for x in c[length[c] < short]}


def _absorb_short(chains, kinds: list[bool], V: np.ndarray, short: float, near: float):
    """The chains with each short one that breaks the network rule (:func:`_near_ends`) appended to
    the longest open chain of its kind that ends where it ends, shortest first, until none can
    be: the one- or two-edge pieces where a crease zig-zags through a cluster of junctions
    become part of the line they branch from instead of specks beside its end."""
    chains, length = list(chains), [_open_length(V, v) for v, _, _ in chains]
    alive = [True] * len(chains)
    at: dict[int, set[int]] = {}  # vertex -> the open chains ending there
    for c, (v, _, closed) in enumerate(chains):
        for x in () if closed else (v[0], v[-1]):
            at.setdefault(int(x), set()).add(c)
    while True:
        live = [c for c in range(len(chains)) if alive[c]]
        near_ends = _near_ends([chains[c] for c in live], np.array([length[c] for c in live]), V, short, near)
        todo = sorted((live[c] for c in near_ends), key=length.__getitem__)
        merged = False
        for s in todo:  # a few per part
            if not alive[s] or length[s] >= short:
                continue
            vs, rs, _ = chains[s]
            cands = [(length[c], c, e) for e in (0, -1) for c in at.get(int(vs[e]), ())
                     if c != s and kinds[c] == kinds[s]]
            if not cands:
                continue
            _, c, e = max(cands)
            vc, rc, _ = chains[c]
            a = vc if vc[-1] == vs[e] else vc[::-1]
            verts = np.concatenate([a, (vs if e == 0 else vs[::-1])[1:]])
            closed = bool(verts[0] == verts[-1])
            for y in (vc[0], vc[-1], vs[0], vs[-1]):
                at[int(y)] -= {c, s}
            chains[c] = (verts[:-1] if closed else verts, np.concatenate([rc, rs]), closed)
            length[c] += length[s]
            alive[s] = False
            for y in () if closed else (verts[0], verts[-1]):
                at.setdefault(int(y), set()).add(c)
            merged = True
        if not merged:
            return [ch for c, ch in enumerate(chains) if alive[c]]


def _short_path(G: sp.csr_matrix, V: np.ndarray, a: int, b: int, limit: float, via: np.ndarray
                ) -> list[int] | None:
    """On the vertex adjacency G (``TriMesh.adjacency``): the vertices after a of the mesh edge
    (a, b), or else of the shortest path of two edges from a to b through a vertex allowed by
    ``via`` (n,) bool, when at most ``limit`` long; None otherwise."""
    na = G.indices[G.indptr[a]:G.indptr[a + 1]]
    if (na == b).any():
        return [b] if np.linalg.norm(V[a] - V[b]) <= limit else None
    mid = np.intersect1d(na, G.indices[G.indptr[b]:G.indptr[b + 1]], assume_unique=True)
    mid = mid[via[mid]]
    if not len(mid):
        return None
    length = np.linalg.norm(V[mid] - V[a], axis=1) + np.linalg.norm(V[mid] - V[b], axis=1)
    k = int(np.argmin(length))
    return [int(mid[k]), b] if length[k] <= limit else None


def _snap_ends(chains, mesh: TriMesh, via: np.ndarray, short: float, near: float):
    """(chains, how many ends were joined): the chains with the ends that break the network rule
    (a line shorter than ``short`` ending within ``near`` of another line's end but not at it)
    joined: the ends closer than ``near``
    to each other (at least one of them a short line's) form a corner, whose vertex is the one
    most of them end at (then: the end of the longest line), and every other end there runs on
    to it along one or two edges of ``mesh`` (through a crease vertex, ``via`` (n,) bool), as lines
    meet at the corner of a CAD part: the join is no crease of the line's own, so it may be
    flat or of the other kind. Ends that no such path reaches stay where they are, and so does
    the second end of a line whose first end ran on to the same corner (it would close on
    itself), or a path back along the line itself."""
    V = mesh.V
    owner, vid, pairs = _end_pairs(chains, V, near)
    length = np.array([_open_length(V, v) for v, _, _ in chains])
    pairs = pairs[(length[owner[pairs]] < short).any(axis=1)]
    if not len(pairs):
        return chains, 0
    G = mesh.adjacency()
    links = sp.coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(len(vid), len(vid)))
    # ends at one vertex belong to one corner
    order = np.argsort(vid, kind="stable")
    same = np.flatnonzero(vid[order][1:] == vid[order][:-1])
    links = links + sp.coo_matrix((np.ones(len(same)), (order[same], order[same + 1])), shape=links.shape)
    _, corner = csgraph.connected_components(links, directed=False)
    chains = list(chains)
    snapped: dict[int, int] = {}  # chain -> the corner vertex one of its ends ran on to
    joined = 0
    for k in np.unique(corner[np.unique(pairs)]):  # a few per part
        members = np.flatnonzero(corner == k)
        verts, counts = np.unique(vid[members], return_counts=True)
        best = {v: (cnt, max(length[owner[members[vid[members] == v]]])) for v, cnt in zip(verts, counts, strict=True)}
        target = int(max(best, key=best.get))
        at_corner = {owner[i] for i in members if vid[i] == target}
        nearest: dict[int, int] = {}  # chain -> its end in this corner nearest the corner's vertex
        for i in members:
            c = int(owner[i])
            if c in at_corner or snapped.get(c) == target:  # joined here already: its other end stays
                continue
            d = np.linalg.norm(V[vid[i]] - V[target])
            if c not in nearest or d < np.linalg.norm(V[vid[nearest[c]]] - V[target]):
                nearest[c] = i
        for c, i in nearest.items():
            v, rows, closed = chains[c]
            path = _short_path(G, V, int(vid[i]), target, 1.5 * near, via)
            if path is None or np.isin(path, v).any():  # none, or back along the line itself
                continue
            chains[c] = (np.r_[v, path] if i % 2 else np.r_[path[::-1], v], rows, closed)  # odd: a last end
            snapped[c] = target
            joined += 1
    return _without_specks(chains, V, near), joined


def _without_specks(chains, V: np.ndarray, near: float):
    """The chains less the specks: open chains of one edge shorter than ``near`` with an end
    within ``near`` of another chain's end, not at it, that share no vertex with that chain (left
    over by the joins: a single sharp edge of a tessellation beside a corner that no crease path
    reaches)."""
    owner, _, pairs = _end_pairs(chains, V, near)
    drop = set()
    for a, b in np.vstack([pairs, pairs[:, ::-1]]):  # a few
        s, o = chains[owner[a]][0], chains[owner[b]][0]
        if len(s) == 2 and np.linalg.norm(V[s[1]] - V[s[0]]) < near and not np.isin(s, o).any():
            drop.add(int(owner[a]))
    return [ch for c, ch in enumerate(chains) if c not in drop]


def _end_direction(V: np.ndarray, verts: np.ndarray, reach: float) -> np.ndarray:
    """Unit direction from the chain's first vertex to its vertex ``reach`` along it (or its
    last): the course of the line there, not the zig-zag of its first edge."""
    s = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(V[verts], axis=0), axis=1))]
    d = V[verts[min(int(np.searchsorted(s, reach)), len(verts) - 1)]] - V[verts[0]]
    return d / max(float(np.linalg.norm(d)), 1e-300)


def _through_junctions(chains, kinds: np.ndarray, deg: np.ndarray, V: np.ndarray, reach: float, branch: float):
    """Join the chains that continue each other through a junction (three or more crease edges)
    where the rest are short branches (the zig-zag of a crease across a band of triangles): at
    each junction, repeatedly the two same-kind chain ends left whose courses (over ``reach``)
    are the most nearly opposite, while at least STRAIGHT degrees apart; when a chain of
    ``branch`` or longer is left over, the junction is a corner and every chain ends there.
    Returns the joined chains (vertex order, edge rows, closed)."""
    lengths = [_open_length(V, v) for v, _, _ in chains]
    ends = {}  # junction vertex -> [(chain, which end, direction)]
    for c, (verts, _, closed) in enumerate(chains):
        if closed:
            continue
        for e, vv in ((0, verts), (1, verts[::-1])):
            if deg[vv[0]] >= 3:
                ends.setdefault(int(vv[0]), []).append((c, e, _end_direction(V, vv, reach)))
    link = {}  # (chain, end) -> (chain, end)
    cos_max = np.cos(np.radians(STRAIGHT))
    for group in ends.values():  # a few per crease network
        D = np.array([d for _, _, d in group])
        cos = D @ D.T
        ck = np.array([kinds[c] for c, _, _ in group])
        cc = np.array([c for c, _, _ in group])
        cos[(ck[:, None] != ck[None, :]) | (cc[:, None] == cc[None, :])] = 1.0
        pairs, left = [], set(range(len(group)))
        while len(left) > 1:
            i, j = np.unravel_index(np.argmin(cos), cos.shape)
            if cos[i, j] > cos_max:
                break
            pairs.append((i, j))
            left -= {int(i), int(j)}
            cos[[i, j], :] = 1.0
            cos[:, [i, j]] = 1.0
        if any(lengths[group[i][0]] >= branch for i in left):
            continue  # a long line ends here too: a corner of the part, where every line ends
        for i, j in pairs:
            link[group[i][:2]] = group[j][:2]
            link[group[j][:2]] = group[i][:2]
    if not link:
        return chains
    out, seen = [], np.zeros(len(chains), bool)
    for start in range(len(chains)):
        if seen[start] or ((start, 0) in link and (start, 1) in link):
            continue  # joined runs are walked from an unlinked end; pure cycles below
        out.append(_walk(chains, link, seen, start, 1 if (start, 0) in link else 0))
    for start in np.flatnonzero(~seen):  # runs closed through junctions
        verts, rows, _ = _walk(chains, link, seen, int(start), 0)
        out.append((verts[:-1], rows, True))
    return out


def _walk(chains, link, seen, start: int, e: int):
    """Concatenate the chains joined to ``start``, entering it at its end ``e`` (unlinked, or the
    run is a cycle): (vertex order, edge rows, closed)."""
    c = start  # enter chain c at its end e
    verts, rows = [], []
    while True:
        seen[c] = True
        cv, cr, closed = chains[c]
        vv = cv if e == 0 else cv[::-1]
        verts.append(vv if not verts else vv[1:])
        rows.append(cr)
        nxt = link.get((c, 1 - e))
        if nxt is None or seen[nxt[0]]:
            break
        c, e = nxt
    return np.concatenate(verts), np.concatenate(rows), bool(closed and len(rows) == 1)


def crease_lines(mesh: TriMesh, *, angle: float = CREASE_ANGLE, sharp: np.ndarray | None = None,
                 min_length: float = 4.0, dihedral: tuple[np.ndarray, np.ndarray] | None = None,
                 gap: float = BRIDGE_GAP):
    """Crease lines of ``mesh`` as FeatureLine records (kind "ridge" or "valley", crease=True).

    ``strength`` is sum(theta_e |e|) / h (theta in radians: the crease's integrated turning,
    comparable to a smooth line's integral of |k|); ``sharpness`` the mean dihedral angle in
    degrees. ``gap``: the longest gap (h) bridged in a broken crease (:func:`bridge_gaps`; 0:
    none, and no ends joined at corners either, :func:`_snap_ends`). Lines run on through
    junctions where only short branches leave, and detours one or two edges long beside a line
    are left out. Returns (lines, (n,) bool crease vertices, (k,) bool crease edges of
    ``mesh.E``, bridges included, (k,) bool the bridges' edges, the number of ends joined)."""
    n = mesh.n_vertices
    strong, dih, convex = crease_edges(mesh, angle, sharp, dihedral)
    crease = bridge_gaps(mesh, strong, dih, convex, angle, gap=gap) if gap > 0 else strong
    crease = _open_triangles(mesh.face_edges, crease, dih)
    bridged = crease & ~strong
    ids = np.flatnonzero(crease)
    on = np.zeros(n, bool)
    if not len(ids):
        return [], on, crease, bridged, 0
    E = mesh.E[ids]
    chains, deg = _chains(E, convex[ids], n)
    V, h = mesh.V, mesh.h
    chains = _through_junctions(chains, np.array([convex[ids[r[0]]] for _, r, _ in chains]), deg, V, 2.0 * h, 3.0 * h)
    chains = _without_detours(chains, V, 3.0 * h)
    chains = _absorb_short(chains, [bool(convex[ids[r[0]]]) for _, r, _ in chains], V, 3.0 * h, h)
    kept = []
    for verts, rows, closed in chains:
        # isolated: two free ends and no junction on the way (a short piece absorbed at a junction stays)
        free_ends = (not closed) and deg[verts[0]] == 1 and deg[verts[-1]] == 1 and bool((deg[verts] < 3).all())
        if not (free_ends and _open_length(V, verts) < min_length * h):
            kept.append((verts, rows, closed))
    chains, joined = kept, 0
    if gap > 0:  # the network's repairs go together: no bridges (a noisy copy's creases), no joins
        via = np.zeros(n, bool)
        via[mesh.E[crease]] = True
        chains, joined = _snap_ends(kept, mesh, via, 3.0 * h, h)
    lines = []
    for verts, rows, closed in chains:  # one record per chain
        seg = np.linalg.norm(np.diff(V[verts], axis=0), axis=1)
        length = float(seg.sum() + (np.linalg.norm(V[verts[-1]] - V[verts[0]]) if closed else 0.0))
        on[verts] = True
        # point i at vertex verts[i], bound to the chain edge (verts[i], verts[i + 1]) (the last: to
        # the edge before it), stored as (a < b) with t = 0 at a and 1 at b
        nxt = np.r_[verts[1:], verts[-2] if not closed else verts[0]]
        pe = np.sort(np.stack([verts, nxt], 1), axis=1)
        t = (pe[:, 1] == verts).astype(float)
        theta = np.radians(dih[ids[rows]])
        elen = np.linalg.norm(V[E[rows, 0]] - V[E[rows, 1]], axis=1)
        lines.append(FeatureLine(kind="ridge" if convex[ids[rows[0]]] else "valley", points=V[verts].copy(),
                                 edges=pe, t=t, closed=bool(closed), strength=float(np.sum(theta * elen) / h),
                                 sharpness=float(np.degrees(theta).mean()), length=length, crease=True))
    return lines, on, crease, bridged, joined


def clear_of_creases(lines, V: np.ndarray, crease_vertices: np.ndarray, h: float, clearance: float,
                     min_length: float):
    """Cut the smooth lines where they come within ``clearance`` h of a crease vertex; keep the
    pieces at least ``min_length`` h long (their strength and sharpness are the parent's)."""
    if not crease_vertices.any() or not lines:
        return list(lines)
    tree = cKDTree(V[crease_vertices])
    out = []
    for ln in lines:  # one pass per line
        far = tree.query(ln.points, distance_upper_bound=clearance * h)[0] > clearance * h
        if far.all():
            out.append(ln)
            continue
        cut = np.flatnonzero(np.diff(np.r_[0, far.astype(np.int8), 0]))
        for s, e in zip(cut[::2], cut[1::2], strict=True):  # the runs of far points
            P = ln.points[s:e]
            length = float(np.linalg.norm(np.diff(P, axis=0), axis=1).sum()) if len(P) > 1 else 0.0
            if len(P) >= 2 and length >= min_length * h:
                out.append(type(ln)(kind=ln.kind, points=P, edges=ln.edges[s:e], t=ln.t[s:e], closed=False,
                                    strength=ln.strength, sharpness=ln.sharpness, length=length,
                                    salient=ln.salient))
    return out
