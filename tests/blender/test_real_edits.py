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

FANDISK = Path(__file__).resolve().parents[3] / "shared" / "meshes" / "libigl_fandisk.off"


@pytest.fixture
def fandisk_edit():
    if not FANDISK.exists():
        pytest.skip("../shared/meshes is not present")
    V, faces = read_mesh(FANDISK)
    m = prepare_mesh(V, faces)
    ob = mesh_object("Fandisk", m.V, m.F)
    assert bpy.ops.mesh.crestline_extract() == {"FINISHED"}
    fo = bpy.data.objects["Fandisk Features"]
    cv = fo.data
    o = np.empty(len(cv.curves) + 1, np.int32)
    cv.curve_offset_data.foreach_get("value", o)
    crease = curve_attr(cv, "crest_crease", dtype=bool)
    P = curve_attr(cv, "position", 3).astype(float)
    lengths = [np.linalg.norm(np.diff(P[o[i]:o[i + 1]], axis=0), axis=1).sum() if crease[i] else 0 for i in
               range(len(crease))]
    c = int(np.argmax(lengths))
    sl = slice(o[c], o[c + 1])
    N, A = face_normals_areas(m.V, m.F)
    vn = np.zeros_like(m.V)
    np.add.at(vn, m.F.ravel(), np.repeat(N * A[:, None], 3, 0))
    e = curve_attr(cv, "crest_edge", 2, dtype=np.int32)
    t = curve_attr(cv, "crest_t")
    nrm = ((1 - t[sl])[:, None] * vn[e[sl, 0]] + t[sl][:, None] * vn[e[sl, 1]]).mean(0)
    nrm /= np.linalg.norm(nrm)
    Q = P.copy()
    Q[sl] += 5 * m.h * nrm
    cv.attributes["position"].data.foreach_set("vector", Q.astype(np.float32).ravel())
    # lines that touch the moved one (share a corner) before the edit
    near = [i for i in range(len(crease)) if i != c and
            np.min(np.linalg.norm(P[o[i]:o[i + 1], None] - P[None, sl], axis=2)) < 0.1 * m.h]
    assert len(near) >= 2
    bpy.context.view_layer.objects.active = ob
    return ob, m, sl, near, o, e, t


def _key(ob):
    kb = ob.data.shape_keys.key_blocks["Crestline"]
    X = np.empty(len(kb.data) * 3, np.float32)
    kb.data.foreach_get("co", X)
    return X.reshape(-1, 3).astype(float)


@pytest.mark.parametrize("method", ["arap", "laplacian_cotan"])
def test_moving_a_crease_of_the_fandisk_holds(fandisk_edit, method, capsys):
    ob, m, sl, near, o, e, t = fandisk_edit
    assert bpy.ops.mesh.crestline_deform(method=method) == {"FINISHED"}
    report = capsys.readouterr().out
    assert "fold-overs 0" in report and "largest move" in report and "handle error" in report
    X = _key(ob)
    N0, N1 = face_normals_areas(m.V, m.F)[0], face_normals_areas(X, m.F)[0]
    assert int((np.einsum("ij,ij->i", N0, N1) < 0).sum()) == 0
    assert np.linalg.norm(X - m.V, axis=1).max() <= 1.5 * 5 * m.h
    assert corner_angles(X, m.F).min() > 0.5
    on = (1 - t)[:, None] * X[e[:, 0]] + t[:, None] * X[e[:, 1]]
    fo = bpy.data.objects["Fandisk Features"]
    target = curve_attr(fo.data, "position", 3).astype(float)
    assert np.linalg.norm(on[sl] - target[sl], axis=1).max() <= 0.05 * m.h  # handle error
    for i in near:  # the lines that met the moved line still meet it
        gap = np.min(np.linalg.norm(on[o[i]:o[i + 1], None] - on[None, sl], axis=2))
        assert gap <= 0.1 * m.h, (i, gap / m.h)
