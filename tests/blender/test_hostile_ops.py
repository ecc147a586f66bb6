"""Hostile input through the operators: every failure is {'CANCELLED'} with an ERROR report that
names the cause (a RuntimeError headless), every success is right, and the user's data (base
mesh, their own shape keys, the feature curves, the selection) is bit for bit as before."""

import bpy

import os
import tempfile

import numpy as np
import pytest
from helpers import curve_attr, delete_curve_points, mesh_object

from samples import shapes


def _co(seq, n):
    out = np.empty(n * 3, np.float32)
    seq.foreach_get("co", out)
    return out


def snapshot(ob, fo=None) -> dict:
    """Everything of the user's that a Crestline call must not change."""
    me = ob.data
    snap = {"base": _co(me.vertices, len(me.vertices))}
    if me.shape_keys:
        owned = set(dict(me.shape_keys.get("crestline_keys", {})).values())
        for kb in me.shape_keys.key_blocks:
            if kb.name not in owned:
                snap[f"key:{kb.name}"] = (_co(kb.data, len(kb.data)), kb.value, kb.mute, kb.vertex_group,
                                          kb.relative_key.name)
    sel = np.empty(len(me.polygons), bool)
    me.polygons.foreach_get("select", sel)
    snap["select"] = sel
    if fo is not None and fo.name in bpy.data.objects:
        snap["curves"] = curve_attr(fo.data, "position", 3).copy() if len(fo.data.points) else np.zeros((0, 3))
    return snap


def assert_intact(before: dict, ob, fo=None, *, curves: bool = True) -> None:
    after = snapshot(ob, fo)
    for k, v in before.items():
        if k == "curves" and not curves:
            continue
        assert k in after, f"{k} disappeared"
        if isinstance(v, tuple):
            assert np.array_equal(v[0], after[k][0], equal_nan=True) and v[1:] == after[k][1:], k
        else:
            assert np.array_equal(v, after[k], equal_nan=v.dtype.kind == "f"), k


def refused(op, words: str, **kw) -> None:
    """The operator is cancelled with an error report containing ``words`` (no traceback)."""
    with pytest.raises(RuntimeError) as info:
        op(**kw)
    text = str(info.value)
    assert "Traceback" not in text and "Error:" in text, text
    assert words.lower() in text.lower(), text


@pytest.fixture
def bump():
    V, F = shapes.gaussian_bump(2500)
    ob = mesh_object("Bump", V, F)
    assert bpy.ops.mesh.crestline_extract() == {"FINISHED"}
    return ob, bpy.data.objects["Bump Features"], V, F


def activate(ob):
    for o in bpy.context.selected_objects:
        o.select_set(False)
    bpy.context.view_layer.objects.active = ob
    ob.select_set(True)


def move_points(fo, dz=0.02, which=None):
    P = curve_attr(fo.data, "position", 3)
    sel = np.ones(len(P), bool) if which is None else which
    P[sel, 2] += dz
    fo.data.attributes["position"].data.foreach_set("vector", P.astype(np.float32).ravel())
    fo.data.update_tag()


# ---------------------------------------------------------------- an empty feature object
def emptied(bump):
    ob, fo, V, F = bump
    delete_curve_points(fo, np.ones(len(fo.data.points), bool))
    assert len(fo.data.points) == 0
    activate(ob)
    return ob, fo


@pytest.mark.parametrize("op, words", [
    ("crestline_deform", "no feature curve points"),
    ("crestline_sharpen", "holds no feature lines"),
    ("crestline_erase", "holds no feature lines"),
])
def test_an_empty_feature_object_is_a_clear_no_lines_error(bump, op, words):
    ob, fo = emptied(bump)
    before = snapshot(ob, fo)
    refused(getattr(bpy.ops.mesh, op), words)
    assert_intact(before, ob, fo)
    assert ob.data.shape_keys is None


def test_an_empty_feature_object_segments_into_one_region_and_smooths_plainly(bump):
    ob, fo = emptied(bump)
    before = snapshot(ob, fo)
    assert bpy.ops.mesh.crestline_segment() == {"FINISHED"}
    reg = np.empty(len(ob.data.polygons), np.int32)
    ob.data.attributes["crest_region"].data.foreach_get("value", reg)
    assert (reg == 0).all()
    assert bpy.ops.mesh.crestline_smooth() == {"FINISHED"}
    assert_intact(before, ob, fo)


# ---------------------------------------------------------------- degenerate faces at the end
@pytest.fixture
def degenerate_tail():
    V, F = shapes.gaussian_bump(2500)
    n = len(V)
    V2 = np.vstack([V, [[3.0, 3, 0], [3.5, 3, 0], [4, 3, 0]]])
    F2 = np.vstack([F, [[n, n + 1, n + 2]]])  # collinear: zero area, last in the list
    ob = mesh_object("Tail", V2, F2)
    assert bpy.ops.mesh.crestline_extract() == {"FINISHED"}
    return ob, bpy.data.objects["Tail Features"], V2, F2


def test_degenerate_faces_at_the_end_segment_invert_and_deform(degenerate_tail):
    ob, fo, V, F = degenerate_tail
    before = snapshot(ob, fo)
    assert bpy.ops.mesh.crestline_segment() == {"FINISHED"}
    reg = np.empty(len(F), np.int32)
    ob.data.attributes["crest_region"].data.foreach_get("value", reg)
    assert reg[-1] == -1 and (reg[:-1] >= 0).all()
    inner = int(reg[np.argmin(np.linalg.norm(V[F[:-1]].mean(1)[:, :2], axis=1))])
    assert bpy.ops.mesh.crestline_region_invert(region=inner) == {"FINISHED"}
    move_points(fo, 0.02, curve_attr(fo.data, "position", 3)[:, 0] > 0)
    activate(ob)
    assert bpy.ops.mesh.crestline_deform(roi_regions=True) == {"FINISHED"}
    assert_intact(before, ob, fo, curves=False)


# ---------------------------------------------------------------- transactions
def test_a_line_adjustment_on_curves_whose_mesh_was_deleted_changes_nothing(bump):
    ob, fo, V, F = bump
    P0 = curve_attr(fo.data, "position", 3).copy()
    bpy.data.objects.remove(ob)
    activate(fo)
    refused(bpy.ops.curves.crestline_smooth_line, "not bound to a mesh", curve_index=0)
    assert np.array_equal(curve_attr(fo.data, "position", 3), P0)


def test_a_failed_deformation_after_an_adjustment_rolls_everything_back(bump):
    ob, fo, V, F = bump
    vg = ob.vertex_groups.new(name="crest_anchors")
    vg.add(list(range(len(V))), 1.0, "REPLACE")  # everything anchored: the deformation must fail
    before = snapshot(ob, fo)
    activate(fo)
    refused(bpy.ops.curves.crestline_smooth_line, "every vertex is pinned", curve_index=0)
    assert_intact(before, ob, fo)
    assert ob.data.shape_keys is None


def test_select_region_that_does_not_exist_keeps_the_selection(bump):
    ob, fo, V, F = bump
    assert bpy.ops.mesh.crestline_segment() == {"FINISHED"}
    sel = np.zeros(len(F), bool)
    sel[:10] = True
    ob.data.polygons.foreach_set("select", sel)
    before = snapshot(ob, fo)
    refused(bpy.ops.mesh.crestline_select_region, "region 42 does not exist", region=42)
    assert_intact(before, ob, fo)


def test_region_edit_from_object_mode_asks_which_region(bump):
    ob, fo, V, F = bump
    ob.data.polygons.foreach_set("select", np.ones(len(F), bool))  # new meshes: every face selected
    assert bpy.ops.mesh.crestline_segment() == {"FINISHED"}
    before = snapshot(ob, fo)
    refused(bpy.ops.mesh.crestline_region_invert, "choose the region")
    assert_intact(before, ob, fo)
    assert ob.data.shape_keys is None


# ---------------------------------------------------------------- hand-edited attributes
def test_crest_edge_of_the_wrong_type_is_named(bump):
    ob, fo, V, F = bump
    cv = fo.data
    e = curve_attr(cv, "crest_edge", 2, dtype=np.int32).astype(np.float32)
    cv.attributes.remove(cv.attributes["crest_edge"])
    cv.attributes.new("crest_edge", "FLOAT2", "POINT").data.foreach_set("vector", e.ravel())
    move_points(fo)
    activate(ob)
    before = snapshot(ob, fo)
    refused(bpy.ops.mesh.crestline_deform, "crest_edge' is FLOAT2 on POINT, expected INT32_2D")
    assert_intact(before, ob, fo)


def test_crest_kind_out_of_range_is_named(bump):
    ob, fo, V, F = bump
    kinds = curve_attr(fo.data, "crest_kind", dtype=np.int8)
    kinds[0] = 9
    fo.data.attributes["crest_kind"].data.foreach_set("value", kinds)
    activate(ob)
    before = snapshot(ob, fo)
    refused(bpy.ops.mesh.crestline_sharpen, "unknown crest_kind", curve_index=0)
    assert_intact(before, ob, fo)


def test_nan_curve_positions_are_named(bump):
    ob, fo, V, F = bump
    P = curve_attr(fo.data, "position", 3)
    P[2] = np.nan
    fo.data.attributes["position"].data.foreach_set("vector", P.ravel())
    activate(ob)
    before = snapshot(ob, fo)
    refused(bpy.ops.mesh.crestline_deform, "NaN or infinite positions")
    assert_intact(before, ob, fo)


def test_crest_t_outside_the_edge_is_projected_not_extrapolated(bump):
    ob, fo, V, F = bump
    t = curve_attr(fo.data, "crest_t")
    t[:3] = [5.0, -4.0, np.nan]
    fo.data.attributes["crest_t"].data.foreach_set("value", t)
    move_points(fo, 0.01)
    activate(ob)
    assert bpy.ops.mesh.crestline_deform(method="laplacian_cotan") == {"FINISHED"}
    kb = ob.data.shape_keys.key_blocks["Crestline"]
    X = _co(kb.data, len(kb.data)).reshape(-1, 3)
    assert np.isfinite(X).all() and np.abs(X - V).max() < 0.05


def test_a_nan_vertex_after_extraction_is_named(bump):
    ob, fo, V, F = bump
    co = _co(ob.data.vertices, len(V))
    co[3 * 5] = np.nan
    ob.data.vertices.foreach_set("co", co)
    activate(ob)
    before = snapshot(ob, fo)
    refused(bpy.ops.mesh.crestline_sharpen, "non-finite", curve_index=0)
    assert_intact(before, ob, fo)


# ---------------------------------------------------------------- shape keys of every kind
def test_the_users_keys_named_crestline_survive_bit_for_bit(bump):
    ob, fo, V, F = bump
    ob.shape_key_add(name="Crestline", from_mix=False)  # the reference key is called "Crestline"
    mine = ob.shape_key_add(name="Crestline Smooth", from_mix=False)  # and so is one of the user's keys
    co = _co(mine.data, len(V)) + 0.5
    mine.data.foreach_set("co", co)
    mine.value = 0.3
    side = ob.shape_key_add(name="Side", from_mix=False)
    side.vertex_group = ""
    side.mute = True
    before = snapshot(ob, fo)
    move_points(fo)
    activate(ob)
    assert bpy.ops.mesh.crestline_deform() == {"FINISHED"}
    assert bpy.ops.mesh.crestline_smooth() == {"FINISHED"}
    assert bpy.ops.mesh.crestline_deform() == {"FINISHED"}  # a second run finds its own key again
    assert_intact(before, ob, fo, curves=False)
    names = [kb.name for kb in ob.data.shape_keys.key_blocks]
    assert names.count("Crestline.001") == 1 and names.count("Crestline Smooth.001") == 1
    # an Edit Mode round trip keeps the base mesh (the result never went into the reference key)
    bpy.ops.object.mode_set(mode="EDIT")
    bpy.ops.object.mode_set(mode="OBJECT")
    assert np.array_equal(_co(ob.data.vertices, len(V)), before["base"])


# ---------------------------------------------------------------- objects and files
def test_extract_on_a_linked_mesh_creates_nothing(tmp_path):
    V, F = shapes.gaussian_bump(800)
    ob = mesh_object("Lib", V, F)
    lib = str(tmp_path / "lib.blend")
    bpy.data.libraries.write(lib, {ob.data, ob})
    bpy.ops.wm.read_homefile(use_empty=True)
    with bpy.data.libraries.load(lib, link=True) as (src, dst):
        dst.objects = ["Lib"]
    linked = dst.objects[0]
    bpy.context.scene.collection.objects.link(linked)
    activate(linked)
    n_objects, n_curves = len(bpy.data.objects), len(bpy.data.hair_curves)
    refused(bpy.ops.mesh.crestline_extract, "linked from")
    assert len(bpy.data.objects) == n_objects and len(bpy.data.hair_curves) == n_curves


def test_save_and_reload_then_deform(bump):
    ob, fo, V, F = bump
    path = os.path.join(tempfile.mkdtemp(), "saved.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    bpy.ops.wm.open_mainfile(filepath=path)
    ob, fo = bpy.data.objects["Bump"], bpy.data.objects["Bump Features"]
    before = snapshot(ob, fo)
    move_points(fo)
    activate(ob)
    assert bpy.ops.mesh.crestline_deform() == {"FINISHED"}
    assert_intact(before, ob, fo, curves=False)


def test_negative_scale_and_shared_mesh_data(bump):
    ob, fo, V, F = bump
    twin = bpy.data.objects.new("Twin", ob.data)  # shares the mesh
    bpy.context.scene.collection.objects.link(twin)
    ob.scale = (-1.0, 1.0, 1.0)
    activate(ob)
    assert bpy.ops.mesh.crestline_extract() == {"FINISHED"}  # local space: the same lines
    move_points(bpy.data.objects["Bump Features"])
    assert bpy.ops.mesh.crestline_deform() == {"FINISHED"}
    assert twin.data.shape_keys is ob.data.shape_keys  # one mesh, one result
    assert np.array_equal(_co(ob.data.vertices, len(V)), V.astype(np.float32).ravel())


def test_topology_edited_after_extraction_is_refused(bump):
    ob, fo, V, F = bump
    activate(ob)
    bpy.ops.object.mode_set(mode="EDIT")
    bpy.ops.mesh.select_all(action="SELECT")
    bpy.ops.mesh.subdivide()
    bpy.ops.object.mode_set(mode="OBJECT")
    move_points(fo)
    before = snapshot(ob, fo)
    refused(bpy.ops.mesh.crestline_deform, "extract")
    assert_intact(before, ob, fo)


def test_operators_refuse_a_camera_cleanly(bump):
    cam = bpy.data.objects.new("Cam", bpy.data.cameras.new("Cam"))
    bpy.context.scene.collection.objects.link(cam)
    activate(cam)
    for op in (bpy.ops.mesh.crestline_extract, bpy.ops.mesh.crestline_deform, bpy.ops.mesh.crestline_smooth):
        try:
            op()
        except RuntimeError as ex:  # refused in poll or with a named error, never a traceback
            assert "Traceback" not in str(ex)
