"""mesh.crestline_smooth headless on a shared mesh with noise, undo, per-line weights."""

import bpy

from pathlib import Path

import numpy as np
import pytest
from helpers import curve_attr, mesh_object

from core.mesh import prepare_mesh
from samples.meshfile import read_mesh

MESHES = Path(__file__).resolve().parents[3] / "shared" / "meshes"
FANDISK = MESHES / "libigl_fandisk.off"


def key(ob, name):
    kb = ob.data.shape_keys.key_blocks[name]
    co = np.empty(len(kb.data) * 3, np.float32)
    kb.data.foreach_get("co", co)
    return co.reshape(-1, 3)


@pytest.fixture
def noisy_fandisk():
    if not FANDISK.exists():
        pytest.skip("../shared/meshes is not present")
    V, faces = read_mesh(FANDISK)
    m = prepare_mesh(V, faces)
    rng = np.random.default_rng(0)
    Vn = V + m.vertex_normals() * rng.normal(scale=0.2 * m.h, size=len(V))[:, None]
    ob = mesh_object("Fandisk", Vn, np.array(faces))
    assert bpy.ops.mesh.crestline_extract(neighbours=200, smoothing=30) == {"FINISHED"}
    return ob, bpy.data.objects["Fandisk Features"], Vn, m.h


def test_smooth_operator_writes_shape_key_and_undo_restores(noisy_fandisk, capsys):
    ob, fo, Vn, h = noisy_fandisk
    bpy.context.view_layer.objects.active = ob
    bpy.ops.ed.undo_push(message="before smoothing")
    assert bpy.ops.mesh.crestline_smooth("EXEC_DEFAULT", True) == {"FINISHED"}
    assert "smoothed (Feature-Preserving (Auto))" in capsys.readouterr().out  # a CAD part: the filter
    X = key(ob, "Crestline Smooth")
    assert np.allclose(key(ob, "Basis"), Vn, atol=1e-6)  # the user's mesh is untouched
    # smoother: the mean umbrella length drops
    E = np.array([e.vertices[:] for e in ob.data.edges])
    def rough(P):
        d = np.zeros_like(P)
        np.add.at(d, E[:, 0], P[E[:, 1]] - P[E[:, 0]])
        np.add.at(d, E[:, 1], P[E[:, 0]] - P[E[:, 1]])
        deg = np.bincount(E.ravel(), minlength=len(P))[:, None]
        return np.linalg.norm(d / deg, axis=1).mean()
    assert rough(X) < 0.7 * rough(Vn)
    bpy.ops.ed.undo()
    assert bpy.data.objects["Fandisk"].data.shape_keys is None


def test_selected_lines_and_per_line_weights(noisy_fandisk):
    ob, fo, Vn, h = noisy_fandisk
    bpy.context.view_layer.objects.active = ob
    with pytest.raises(RuntimeError, match="no curve of the feature object is selected"):
        bpy.ops.mesh.crestline_smooth(smooth_lines="selected")
    bpy.context.view_layer.objects.active = fo
    bpy.ops.object.mode_set(mode="EDIT")
    bpy.ops.curves.select_all(action="DESELECT")
    cv = fo.data
    offs = np.empty(len(cv.curves) + 1, np.int32)
    cv.curve_offset_data.foreach_get("value", offs)
    sel = np.zeros(len(cv.points), bool)
    sel[offs[0]:offs[1]] = True
    cv.attributes[".selection"].data.foreach_set("value", sel)
    assert bpy.ops.curves.crestline_set_smooth_weights(weight=5.0, detail=1.0) == {"FINISHED"}
    w = curve_attr(cv, "crest_smooth_weight")
    lam = curve_attr(cv, "crest_smooth_lambda")
    assert w[0] == 5.0 and lam[0] == 1.0 and np.all(np.isnan(w[1:]))
    bpy.ops.object.mode_set(mode="OBJECT")
    bpy.context.view_layer.objects.active = ob
    assert bpy.ops.mesh.crestline_smooth(smooth_lines="selected") == {"FINISHED"}


def _extract_then_smooth(name, V, F, capsys):
    """A mesh object from (V, F), its lines extracted, then Smooth Keeping Features with the
    defaults: (the object, what the smoothing reported)."""
    ob = mesh_object(name, V, F)
    assert bpy.ops.mesh.crestline_extract() == {"FINISHED"}
    bpy.context.view_layer.objects.active = ob
    capsys.readouterr()
    assert bpy.ops.mesh.crestline_smooth() == {"FINISHED"}
    return ob, capsys.readouterr().out


def test_auto_on_a_noisy_scan_reports_the_cross_validated_solves(capsys):
    """An organic mesh: Auto runs the plain Laplacian with the solve count cross-validation
    picked (4 on the shared bunny with 0.3 h noise), says so, and lands closer to the clean
    surface than the fixed 10 solves of the Plain Laplacian method."""
    path = MESHES / "libigl_bunny.off"
    if not path.exists():
        pytest.skip("../shared/meshes is not present")
    from samples.metrics import crease_band, denoise_errors, noisy

    V, faces = read_mesh(path)
    m = prepare_mesh(V, faces)
    Vn, h = noisy(m.V, m.F, 0.3)
    ob, out = _extract_then_smooth("Bunny", Vn, m.F, capsys)
    assert "Plain Laplacian (Auto), " in out and " solves by cross-validation" in out, out
    auto = key(ob, "Crestline Smooth").astype(float)
    assert bpy.ops.mesh.crestline_smooth(smooth_method="laplacian") == {"FINISHED"}
    plain = key(ob, "Crestline Smooth").astype(float)
    band = crease_band(m.V, m.F)
    a, p = (denoise_errors(X, m.V, m.F, band, h)["rms_h"] for X in (auto, plain))
    assert a < 0.95 * p, (a, p)


def test_a_filter_result_that_folds_thin_triangles_is_reported(capsys):
    """The analytic rounded box (long thin triangles) with 0.1 h noise: Auto's report says the
    plain Laplacian ran because the feature-preserving filter folded thin triangles; the named
    Feature-Preserving method still writes its result, with a warning that counts the folds."""
    from samples import shapes
    from samples.metrics import noisy

    m = prepare_mesh(*shapes.rounded_box(20000))
    Vn, _ = noisy(m.V, m.F, 0.1)
    _, out = _extract_then_smooth("Box", Vn, m.F, capsys)
    assert "Plain Laplacian (Auto)" in out and "filter folded" in out, out
    assert bpy.ops.mesh.crestline_smooth(smooth_method="bilateral") == {"FINISHED"}
    out = capsys.readouterr().out
    assert "Feature-Preserving" in out and "triangles folded" in out, out
