"""Broken creases bridged into one line (creases.bridge_gaps): on an analytic roof whose ridge is
rounded over a few vertices, and on the shared rocker arm, a remeshed scan whose rims dip below
the crease angle here and there."""

import numpy as np

from core import extract_feature_lines
from core.lines.creases import BRIDGE_LOW, crease_edges, crease_lines, dihedral_angles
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
    at least BRIDGE_LOW of the threshold sharp."""
    V, faces = read_mesh(shared_meshes / "c3d_rocker-arm.obj")
    m = prepare_mesh(V, faces)
    dih, convex = dihedral_angles(m)
    n = len(m.V)
    keys = m.E[:, 0] * n + m.E[:, 1]

    def covered(lines):
        on = np.zeros(len(m.E), bool)
        for ln in lines:
            vid = np.where(ln.t == 0, ln.edges[:, 0], ln.edges[:, 1])
            pairs = np.sort(np.stack([vid[:-1], vid[1:]], 1), axis=1)
            if ln.closed:
                pairs = np.vstack([pairs, np.sort([vid[-1], vid[0]])])
            pos = np.searchsorted(keys, pairs @ [n, 1])
            assert (keys[pos] == pairs @ [n, 1]).all()  # consecutive points: one mesh edge apart
            assert (convex[pos] == (ln.kind == "ridge")).all()  # convex: ridges, concave: valleys
            on[pos] = True
        return on

    res = extract_feature_lines(m.V, m.F)
    angle = res.settings["crease_angle"]
    on = covered([ln for ln in res.lines if ln.crease])
    assert (dih[on] >= BRIDGE_LOW * angle).all()
    sharp = dih > 40.0
    assert on[sharp].mean() >= 0.75, on[sharp].mean()
    unbridged = crease_lines(m, angle=angle, dihedral=(dih, convex), gap=0.0)[0]
    assert covered(unbridged)[sharp].mean() < 0.6  # the pieces on their own (0.47 measured)
    assert crease_edges(m, angle, None, (dih, convex))[0].sum() < on.sum()
