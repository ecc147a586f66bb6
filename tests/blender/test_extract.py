"""mesh.crestline_extract in headless Blender."""

import bpy

import numpy as np
import pytest
from helpers import bulk_mesh_object, curve_attr, delete_curve_points, mesh_object
from mathutils import Euler

from samples import shapes

ALL = dict(mode="all", min_strength=0, min_sharpness=0, min_length=0, min_mean_sharpness=0)


def mesh_vertices(ob):
    co = np.empty(len(ob.data.vertices) * 3, np.float32)
    ob.data.vertices.foreach_get("co", co)
    return co.reshape(-1, 3).astype(np.float64)


def curve_offsets(cv):
    offs = np.empty(len(cv.curves) + 1, np.int32)
    cv.curve_offset_data.foreach_get("value", offs)
    return offs


def assert_attributes_match_points(ob, fo):
    V = mesh_vertices(ob)
    cv = fo.data
    P = curve_attr(cv, "position", 3)
    rest = curve_attr(cv, "crest_rest", 3)
    ab = curve_attr(cv, "crest_edge", 2, np.int32)
    t = curve_attr(cv, "crest_t")
    Q = (1 - t)[:, None] * V[ab[:, 0]] + t[:, None] * V[ab[:, 1]]
    assert np.allclose(Q, rest, atol=1e-5) and np.allclose(P, rest, atol=1e-5)
    assert np.all(ab[:, 0] < ab[:, 1])


@pytest.fixture
def egg():
    V, F = shapes.ellipsoid(5000)
    return mesh_object("Egg", V @ shapes.random_rotation(4).T, F)


def test_feature_object_contract(egg):
    bpy.ops.mesh.crestline_extract(**ALL)
    fo = bpy.data.objects["Egg Features"]
    cv = fo.data
    assert fo.type == "CURVES" and fo.parent == egg and cv.surface == egg
    assert len(cv.curves) == 6
    kinds = curve_attr(cv, "crest_kind", dtype=np.int8)
    assert sorted(kinds) == [0, 1, 2, 2, 3, 3]
    mats = [m.name for m in cv.materials]
    mi = curve_attr(cv, "material_index", dtype=np.int32)
    assert [mats[i] for i in mi[kinds == 0]] == ["Crestline Ridge"]
    warm, cool = cv.materials["Crestline Ridge"].diffuse_color, cv.materials["Crestline Valley"].diffuse_color
    assert warm[0] > warm[2] and cool[2] > cool[0]
    cyc = curve_attr(cv, "cyclic", dtype=bool)
    assert sorted(cyc) == [False] * 4 + [True] * 2
    assert cv["crest_mesh_topology"].startswith("5000:")
    assert_attributes_match_points(egg, fo)


def test_rerun_replaces_the_feature_object(egg):
    bpy.ops.mesh.crestline_extract(**ALL)
    bpy.ops.mesh.crestline_extract()
    feats = [o for o in bpy.data.objects if o.type == "CURVES"]
    assert [o.name for o in feats] == ["Egg Features"]
    assert len(feats[0].data.curves) == 1
    assert len(bpy.data.hair_curves) == 1  # the old datablock is gone too


def test_object_transform_does_not_change_local_result(egg):
    bpy.ops.mesh.crestline_extract(**ALL)
    a = curve_attr(bpy.data.objects["Egg Features"].data, "position", 3)
    egg.scale = (3.0, 3.0, 0.2)
    egg.rotation_euler = Euler((0.3, 1.1, -0.4))
    egg.location = (5, -2, 1)
    bpy.context.view_layer.update()
    bpy.ops.mesh.crestline_extract(**ALL)
    b = curve_attr(bpy.data.objects["Egg Features"].data, "position", 3)
    assert np.array_equal(a, b)


def test_topology_modifier_warns_but_runs(egg):
    egg.modifiers.new("Subdivision", "SUBSURF")
    assert bpy.ops.mesh.crestline_extract() == {"FINISHED"}  # warning only: not an error
    assert len(bpy.data.objects["Egg Features"].data.curves) == 1


def test_works_from_mesh_edit_mode(egg):
    bpy.ops.object.mode_set(mode="EDIT")
    assert bpy.ops.mesh.crestline_extract() == {"FINISHED"}
    bpy.ops.object.mode_set(mode="OBJECT")
    assert len(bpy.data.objects["Egg Features"].data.curves) == 1


def test_empty_mesh_is_a_clear_error():
    mesh_object("Empty", np.zeros((0, 3)), np.zeros((0, 3), int))
    with pytest.raises(RuntimeError, match="has no faces"):
        bpy.ops.mesh.crestline_extract()


def test_delete_in_edit_mode_then_save_and_reload_keeps_attributes_consistent(egg, tmp_path):
    bpy.ops.mesh.crestline_extract(**ALL)
    fo = bpy.data.objects["Egg Features"]
    cv = fo.data
    n_curves, n_points = len(cv.curves), len(cv.points)
    offs = curve_offsets(cv)
    sel = np.zeros(n_points, bool)
    sel[offs[1]:offs[2]] = True  # a whole curve
    sel[offs[0] + 3:offs[0] + 8] = True  # and five points of another
    delete_curve_points(fo, sel)
    removed = int(sel.sum())
    path = tmp_path / "features.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    bpy.ops.wm.open_mainfile(filepath=str(path))
    ob, fo = bpy.data.objects["Egg"], bpy.data.objects["Egg Features"]
    assert len(fo.data.curves) == n_curves - 1
    assert len(fo.data.points) == n_points - removed
    assert len(curve_attr(fo.data, "crest_kind", dtype=np.int8)) == n_curves - 1
    assert_attributes_match_points(ob, fo)


@pytest.mark.parametrize("choice", ["auto", "off", "on"])
def test_noisy_mesh_choice_is_reported(choice, capsys):
    """A noisy ellipsoid: Auto traces on a smoothed copy and says so; As It Is does not; the
    points sit on the noisy mesh either way."""
    from samples.metrics import noisy

    V, F = shapes.ellipsoid(3000)
    Vn, _ = noisy(V, F, 0.3)
    ob = mesh_object("Noisy", Vn, F)
    assert bpy.ops.mesh.crestline_extract(denoise=choice) == {"FINISHED"}
    out = capsys.readouterr().out
    assert ("smoothed copy" in out) == (choice != "off"), out
    assert ("the mesh is noisy" in out) == (choice == "auto"), out  # "on" says what it did, not why
    assert_attributes_match_points(ob, bpy.data.objects["Noisy Features"])


def test_float32_ellipsoid_of_400k_gives_its_ridge_through_the_operator(capsys):
    """Blender keeps positions in float32: a 400k ellipsoid built as a Blender mesh gives the
    one closed salient ridge near the true curve (the rings' fits broke it into 5 pieces), and
    the report says the fits sampled their neighbours."""
    V, F = shapes.ellipsoid(400_000, 1.0, 0.7, 0.5)  # the ridge is the ellipse z = 0
    bulk_mesh_object("Big", V, F)
    assert bpy.ops.mesh.crestline_extract() == {"FINISHED"}
    assert "% of the vertices" in capsys.readouterr().out
    cv = bpy.data.objects["Big Features"].data
    assert list(curve_attr(cv, "crest_kind", dtype=np.int8)) == [0]
    assert list(curve_attr(cv, "cyclic", dtype=bool)) == [True]
    h = np.linalg.norm(V[F[:, 0]] - V[F[:, 1]], axis=1).mean()
    plane = np.abs(curve_attr(cv, "position", 3)[:, 2]).mean() / h  # offset from the ridge's plane z = 0
    assert plane <= 0.03, plane  # measured 0.011 h
