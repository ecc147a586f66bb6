"""Broken creases bridged into one line (creases.bridge_gaps): on an analytic roof whose ridge is
rounded over a few vertices, and on the shared rocker arm, a remeshed scan whose rims dip below
the crease angle here and there."""

import numpy as np

from core import extract_feature_lines
from core.lines.creases import (
    BRIDGE_LOW,
    _absorb_short,
    _snap_ends,
    crease_edges,
    crease_lines,
    dihedral_angles,
)
from core.mesh import prepare_mesh
from samples.meshfile import read_mesh
from samples.shapes import rounded_roof


def test_a_ridge_rounded_over_a_few_vertices_is_one_crease():
    V, F = rounded_roof()
    m = prepare_mesh(V, F)
    dih, convex = dihedral_angles(m)
    ridge = np.isclose(V[m.E[:, 0], 0], 0.0) & np.isclose(V[m.E[:, 1], 0], 0.0)
    assert ridge.sum() == 20 and 17.5 < dih[ridge].min() < 35.0  # the gap: below the threshold
    broken = crease_lines(m, angle=35.0, dihedral=(dih, convex), gap=0.0)[0]
    assert len(broken) == 2  # the pieces on their own
    lines = crease_lines(m, angle=35.0, dihedral=(dih, convex))[0]
    assert len(lines) == 1 and lines[0].kind == "ridge" and len(lines[0].points) == 21
    assert np.allclose(lines[0].points[:, 0], 0.0)  # the whole ridge, on its own vertices
    res = extract_feature_lines(V, F, creases=True)  # and through the extraction, with a gap of 0
    assert sum(ln.crease for ln in res.lines) == 1
    assert res.settings["crease_bridged_edges"] == int((ridge & (dih < 35.0)).sum()) == 2  # reported
    assert sum(ln.crease for ln in extract_feature_lines(V, F, creases=True, crease_gap=0.0).lines) == 2


def test_a_deep_dip_is_not_bridged():
    """Where the ridge is rounded to under BRIDGE_LOW of the threshold, it is no crease there."""
    V, F = rounded_roof(drop=1.0)
    m = prepare_mesh(V, F)
    dih, convex = dihedral_angles(m)
    ridge = np.isclose(V[m.E[:, 0], 0], 0.0) & np.isclose(V[m.E[:, 1], 0], 0.0)
    assert dih[ridge].min() < BRIDGE_LOW * 35.0
    assert len(crease_lines(m, angle=35.0, dihedral=(dih, convex))[0]) == 2


def test_the_rocker_arms_broken_rims_are_bridged(shared_meshes):
    """Of the rocker arm's 394 edges sharper than 40 degrees, 46 % were on a crease line: its
    rims zig-zag across the triangles and the crease breaks into pieces shorter than the minimum
    length. Bridged, 76 % are (measured), and every bridge runs on edges of the line's own kind
    at least BRIDGE_LOW of the threshold sharp; only the joins of line ends to a corner may be
    flatter or of the other kind."""
    V, faces = read_mesh(shared_meshes / "c3d_rocker-arm.obj")
    m = prepare_mesh(V, faces)
    dih, convex = dihedral_angles(m)
    n = len(m.V)
    keys = m.E[:, 0] * n + m.E[:, 1]

    def covered(lines, joins=None):
        """Edges on the lines; each must be of its line's kind and at least BRIDGE_LOW of the
        threshold sharp, except (with ``joins``, a list to fill) the one or two edges by which
        an end runs on to another line's end at a corner (_snap_ends)."""
        on = np.zeros(len(m.E), bool)
        for ln in lines:
            vid = _vertex_ids(ln)
            pairs = np.sort(np.stack([vid[:-1], vid[1:]], 1), axis=1)
            if ln.closed:
                pairs = np.vstack([pairs, np.sort([vid[-1], vid[0]])])
            pos = np.searchsorted(keys, pairs @ [n, 1])
            assert (keys[pos] == pairs @ [n, 1]).all()  # consecutive points: one mesh edge apart
            ok = (convex[pos] == (ln.kind == "ridge")) & (dih[pos] >= BRIDGE_LOW * angle)  # convex: ridges
            k = len(pos)
            seg = np.arange(k)
            join = np.zeros(k, bool)
            if joins is not None and not ln.closed:
                join = ((seg < 2) & (vid[0] in ends_of_others(ln, lines))) | \
                       ((seg >= k - 2) & (vid[-1] in ends_of_others(ln, lines)))
            assert (ok | join).all(), (ln.kind, dih[pos][~ok])
            if joins is not None:
                joins.extend(pos[~ok])
            on[pos] = True
        return on

    def ends_of_others(ln, lines):
        return {v for o in lines if o is not ln and not o.closed for v in _vertex_ids(o)[[0, -1]]}

    res = extract_feature_lines(m.V, m.F)
    angle = res.settings["crease_angle"]
    joins = []
    on = covered([ln for ln in res.lines if ln.crease], joins)
    assert 10 <= len(joins) <= 40, len(joins)  # ends joined to a corner through a flat or other-kind edge
    assert len(joins) / 2 <= res.settings["crease_joined_ends"] <= 40  # reported (one or two edges each)
    sharp = dih > 40.0
    assert on[sharp].mean() >= 0.75, on[sharp].mean()
    unbridged = crease_lines(m, angle=angle, dihedral=(dih, convex), gap=0.0)[0]
    unjoined = []
    assert covered(unbridged, unjoined)[sharp].mean() < 0.6  # the pieces on their own (0.47 measured)
    assert unjoined == []  # no bridging, no joins (the noisy copy's creases: repairs would join its noise)
    assert crease_edges(m, angle, None, (dih, convex))[0].sum() < on.sum()
    # the network rule: one- and two-edge pieces in clusters of junctions are absorbed into the
    # line they branch from, and ends near another line's end run on to it (88 short lines
    # ended within 1 h of another's end; 55 after the absorption, 26 with the joins, 25 without
    # the one-edge speck no crease path reaches, measured) ...
    assert _short_ends_near_other_ends(res.lines, m.h) <= 30
    # ... and each of those lines touches the line whose end is near: the pieces of a cluster of
    # junctions, meeting at a shared vertex (a ridge and a valley one edge each, say)
    assert _short_ends_near_other_ends(res.lines, m.h, untouched=True) == 0


def _vertex_ids(ln):
    """The mesh vertex of every point of a crease line (its points sit on vertices)."""
    return np.where(ln.t == 0, ln.edges[:, 0], ln.edges[:, 1])


def _short_ends_near_other_ends(lines, h, untouched=False):
    """How many ends of lines shorter than 3 h lie within 1 h of another line's end, not at it
    (``untouched``: of another line that shares no point with it)."""
    ends = [(i, ln.points[j]) for i, ln in enumerate(lines) if not ln.closed for j in (0, -1)]
    owner, P = np.array([i for i, _ in ends]), np.array([p for _, p in ends])

    def touch(a, b):
        return bool((np.linalg.norm(lines[a].points[:, None] - lines[b].points[None], axis=2) == 0).any())

    count = 0
    for i, p in ends:
        if lines[i].length < 3 * h:
            d = np.linalg.norm(P - p, axis=1)
            near = owner[(d > 0) & (d < h) & (owner != i)]
            count += bool(len(near)) if not untouched else any(not touch(i, o) for o in near)
    return count


def test_a_short_piece_beside_a_line_end_joins_the_line_of_its_kind():
    """Two junctions half an h apart: a ridge A ends at vertex 2, a ridge piece S (1.5 h) runs on
    to vertex 3, a valley C and a ridge B (2.5 h each) end at 3's neighbour 4. S's end lies 0.5 h
    from B's and C's: S becomes the end of A (the longest line of its kind that ends where S
    ends), never of the valley C, and B, of its kind but not ending where S ends, stays apart."""
    V = np.array([[-2.0, 0, 0], [-1, 0, 0], [0, 0, 0], [1.5, 0, 0], [1.5, 0.5, 0], [4, 0.5, 0], [1.5, 3, 0]])
    A = (np.array([0, 1, 2]), np.array([0, 1]), False)
    S = (np.array([2, 3]), np.array([2]), False)
    B = (np.array([4, 5]), np.array([3]), False)
    C = (np.array([4, 6]), np.array([4]), False)
    out = _absorb_short([A, S, B, C], [True, True, True, False], V, 3.0, 1.0)
    assert len(out) == 3
    assert [list(v) for v, _, _ in out] == [[0, 1, 2, 3], [4, 5], [4, 6]]
    assert list(out[0][1]) == [0, 1, 2]  # its edge rows too
    # without the near end (B and C far away) the piece is no conflict and stays a line
    V[4:] += [0, 5, 0]
    assert len(_absorb_short([A, S, B, C], [True, True, True, False], V, 3.0, 1.0)) == 4


def test_a_short_line_ending_beside_a_corner_runs_on_to_it():
    """A ridge A ends at vertex 2, where a valley C ends too; a short piece S ends at vertex 3,
    one mesh edge (0.5 h) from that corner: S runs on along that edge and ends at vertex 2 (the
    vertex most ends share), so the three meet at one point; S keeps its own crease edges. A
    piece whose way to the corner would pass a vertex on no crease, or that the corner is too far
    from, stays as it is, and no line doubles back along itself."""
    from types import SimpleNamespace

    from core.mesh import TriMesh

    def graph(E, V):  # the two things _snap_ends asks of a mesh
        return SimpleNamespace(V=V, adjacency=lambda: TriMesh.adjacency(SimpleNamespace(E=E, n_vertices=len(V))))

    V = np.array([[-2.0, 0, 0], [-1, 0, 0], [0, 0, 0], [0.5, 0, 0], [2.0, 0, 0], [0, -2, 0], [0.25, 0.4, 0],
                  [3.0, 0.0, 0], [0.5, 2.0, 0]])
    E = np.array([[0, 1], [1, 2], [2, 3], [3, 4], [2, 5], [2, 6], [6, 3], [4, 7], [3, 8]])
    mesh = graph(E, V)
    A = (np.array([0, 1, 2]), np.array([0, 1]), False)
    C = (np.array([5, 2]), np.array([4]), False)
    S = (np.array([3, 4]), np.array([3]), False)
    via = np.ones(len(V), bool)
    out, joined = _snap_ends([A, C, S], mesh, via, 3.0, 1.0)
    assert joined == 1
    assert [list(v) for v, _, _ in out] == [[0, 1, 2], [5, 2], [2, 3, 4]]
    assert list(out[2][1]) == [3]  # the join is no crease edge of S's own
    # too far: S's end 1.5 h from the corner
    far = V.copy()
    far[3:5] += [1.0, 0, 0]
    got, joined = _snap_ends([A, C, S], graph(E, far), via, 3.0, 1.0)
    assert joined == 0
    assert list(got[2][0]) == [3, 4]
    # a piece ending 0.47 h from the corner with no edge to it, but two through vertex 6
    S2 = (np.array([8, 3]), np.array([8]), False)
    V2 = V.copy()
    V2[3] = [0.47, 0.0, 0.0]
    mesh2 = graph(np.delete(E, 2, axis=0), V2)  # no edge (2, 3)
    got = _snap_ends([A, C, S2], mesh2, via, 3.0, 1.0)[0]
    assert list(got[2][0]) == [8, 3, 6, 2]  # through vertex 6, on a crease
    no_via = via.copy()
    no_via[6] = False
    assert list(_snap_ends([A, C, S2], mesh2, no_via, 3.0, 1.0)[0][2][0]) == [8, 3]  # 6 on no crease: stays
    # ... unless it is a speck: one edge shorter than 1 h that touches neither line
    V4 = V2.copy()
    V4[8] = [0.6, 0.6, 0.0]
    assert [list(v) for v, _, _ in _snap_ends([A, C, S2], graph(np.delete(E, 2, axis=0), V4), no_via, 3.0, 1.0)[0]] \
        == [[0, 1, 2], [5, 2]]
    # a one-edge piece with both ends by the corner joins with the nearer end only
    T = (np.array([3, 6]), np.array([6]), False)
    got = _snap_ends([A, C, T], mesh, via, 3.0, 1.0)[0]
    assert list(got[2][0]) in ([3, 6, 2], [2, 3, 6])
    assert len(set(got[2][0])) == len(got[2][0])
