"""The main job on a CAD part through the operators, default options: extract, move the
longest line that runs along sharp edges by 5 h along its normal, deform (ARAP and cotangent
Laplacian): no fold-over, bounded moves, handles met, junctions kept, figures reported."""

import bpy

from pathlib import Path

import numpy as np
import pytest
from helpers import curve_attr, mesh_object

from core.mesh import corner_angles, face_normals_areas, prepare_mesh
from samples.meshfile import read_mesh

MESHES = Path(__file__).resolve().parents[3] / "shared" / "meshes"
FANDISK = MESHES / "libigl_fandisk.off"


def _on_sharp_edges(m, e, t, sl, angle=40.0):
    """Every consecutive pair of the curve's points (at vertices) is a mesh edge sharper than ``angle``."""
    from core.lines.creases import dihedral_angles

    dih, _ = dihedral_angles(m)
    n = len(m.V)
    sharp = set((m.E[dih > angle] @ [n, 1]).tolist())
    vid = np.where(t[sl] < 0.5, e[sl, 0], e[sl, 1]).astype(np.int64)
    pairs = np.sort(np.stack([vid[:-1], vid[1:]], 1), axis=1)
    return len(pairs) > 0 and all(int(k) in sharp for k in pairs @ [n, 1])


def _edit(path, move, min_touching=2, angle=40.0):
    """Extract with the defaults, take the longest crease line on edges sharper than ``angle``
    degrees and ``move`` its points (P, line slice, mean normal, h) -> new P, as the user would
    in Edit Mode."""
    if not path.exists():
        pytest.skip("../shared/meshes is not present")
    V, faces = read_mesh(path)
    m = prepare_mesh(V, faces)
    ob = mesh_object("Part", m.V, m.F)
    assert bpy.ops.mesh.crestline_extract() == {"FINISHED"}
    fo = bpy.data.objects["Part Features"]
    cv = fo.data
    o = np.empty(len(cv.curves) + 1, np.int32)
    cv.curve_offset_data.foreach_get("value", o)
    crease = curve_attr(cv, "crest_crease", dtype=bool)
    P = curve_attr(cv, "position", 3).astype(float)
    e = curve_attr(cv, "crest_edge", 2, dtype=np.int32)
    t = curve_attr(cv, "crest_t")
    lengths = [np.linalg.norm(np.diff(P[o[i]:o[i + 1]], axis=0), axis=1).sum()
               if crease[i] and _on_sharp_edges(m, e, t, slice(o[i], o[i + 1]), angle) else 0
               for i in range(len(crease))]
    c = int(np.argmax(lengths))
    assert lengths[c] > 4 * m.h
    sl = slice(o[c], o[c + 1])
    N, A = face_normals_areas(m.V, m.F)
    vn = np.zeros_like(m.V)
    np.add.at(vn, m.F.ravel(), np.repeat(N * A[:, None], 3, 0))
    nrm = ((1 - t[sl])[:, None] * vn[e[sl, 0]] + t[sl][:, None] * vn[e[sl, 1]]).mean(0)
    nrm /= np.linalg.norm(nrm)
    Q = move(P, sl, nrm, m.h)
    cv.attributes["position"].data.foreach_set("vector", Q.astype(np.float32).ravel())
    # lines that touch the moved one (share a corner) before the edit
    near = [i for i in range(len(crease)) if i != c and
            np.min(np.linalg.norm(P[o[i]:o[i + 1], None] - P[None, sl], axis=2)) < 0.1 * m.h]
    assert len(near) >= min_touching
    bpy.context.view_layer.objects.active = ob
    return ob, m, sl, near, o, e, t


def along_normal(P, sl, nrm, h):
    Q = P.copy()
    Q[sl] += 5 * h * nrm
    return Q


def rotated(deg):
    """The line turned by ``deg`` about its mean normal through its centre (R in a view along it)."""
    def move(P, sl, nrm, h):
        a = np.radians(deg)
        K = np.array([[0, -nrm[2], nrm[1]], [nrm[2], 0, -nrm[0]], [-nrm[1], nrm[0], 0]])
        R = np.eye(3) + np.sin(a) * K + (1 - np.cos(a)) * K @ K
        Q = P.copy()
        c = P[sl].mean(0)
        Q[sl] = (P[sl] - c) @ R.T + c
        return Q
    return move


def _key(ob):
    kb = ob.data.shape_keys.key_blocks["Crestline"]
    X = np.empty(len(kb.data) * 3, np.float32)
    kb.data.foreach_get("co", X)
    return X.reshape(-1, 3).astype(float)


@pytest.mark.parametrize("method", ["arap", "laplacian_cotan"])
@pytest.mark.parametrize("move", ["normal", "rotate +10", "rotate -10"])
def test_editing_a_crease_of_the_fandisk_holds(method, move, capsys):
    """The fandisk's longest crease (56 h): moved 5 h, or turned by 10 degrees, which brings its
    end 4.8 h towards the parallel line 4.8 h away across a side wall (plain ARAP buckled that
    wall into 10 fold-overs at +10 degrees; the smooth rotations spread the squeeze)."""
    mv = along_normal if move == "normal" else rotated(float(move.split()[1]))
    check_edit(_edit(FANDISK, mv), method, capsys)


@pytest.mark.parametrize("method", ["arap", "laplacian_cotan"])
@pytest.mark.parametrize("move", ["normal", "rotate +10", "rotate -10"])
def test_editing_a_crease_of_the_rocker_arm_holds(method, move, capsys):
    """The rocker arm (a remeshed scan of a CAD part): its longest crease line (20 h round the
    pin's end; it bridges the gaps where the rim's edges dip below the crease angle, so its edges
    are sharper than the bridges' 20 degrees), turned by 10 degrees with the default options, or
    moved 5 h along its mean normal. That pulls the rim a quarter of its length off the pin, and
    a short crease 4.8 h away (beyond the junction radius) holds still: with the defaults the
    squeeze between them folds triangles (ARAP 9, Laplacian 17) and the report says so, naming
    that line and the remedy; with Free Unmoved Lines, the remedy, the edit holds."""
    mv = along_normal if move == "normal" else rotated(float(move.split()[1]))
    edit = _edit(MESHES / "c3d_rocker-arm.obj", mv, min_touching=0, angle=20.0)
    if move == "normal":
        assert bpy.ops.mesh.crestline_deform(method=method) == {"FINISHED"}
        report = capsys.readouterr().out
        assert "triangles folded over (near curve" in report and "free unmoved lines" in report, report
        check_edit(edit, method, capsys, free_unmoved=True)
    else:
        check_edit(edit, method, capsys)


def check_edit(edit, method, capsys, **options):
    ob, m, sl, near, o, e, t = edit
    assert bpy.ops.mesh.crestline_deform(method=method, **options) == {"FINISHED"}
    report = capsys.readouterr().out
    assert "fold-overs 0" in report and "largest move" in report and "handle error" in report
    X = _key(ob)
    N0, N1 = face_normals_areas(m.V, m.F)[0], face_normals_areas(X, m.F)[0]
    assert int((np.einsum("ij,ij->i", N0, N1) < 0).sum()) == 0
    assert np.linalg.norm(X - m.V, axis=1).max() <= 1.5 * 5 * m.h
    assert corner_angles(X, m.F).min() > 0.5
    on = (1 - t)[:, None] * X[e[:, 0]] + t[:, None] * X[e[:, 1]]
    fo = bpy.data.objects["Part Features"]
    target = curve_attr(fo.data, "position", 3).astype(float)
    assert np.linalg.norm(on[sl] - target[sl], axis=1).max() <= 0.05 * m.h  # handle error
    for i in near:  # the lines that met the moved line still meet it
        gap = np.min(np.linalg.norm(on[o[i]:o[i + 1], None] - on[None, sl], axis=2))
        assert gap <= 0.1 * m.h, (i, gap / m.h)
