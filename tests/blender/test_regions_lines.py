"""Segmentation and line adjustments, headless."""

import bpy

import numpy as np
import pytest
from helpers import curve_attr, delete_curve_points, mesh_object

from samples import shapes


@pytest.fixture
def bumps():
    V, F = shapes.gaussian_bump(6000, 0.3, 0.18, 1.6, centres=((-0.7, 0), (0.7, 0)))
    ob = mesh_object("Bumps", V, F)
    assert bpy.ops.mesh.crestline_extract() == {"FINISHED"}
    return ob, bpy.data.objects["Bumps Features"], V, F


def regions(ob):
    a = ob.data.attributes["crest_region"]
    r = np.empty(len(ob.data.polygons), np.int32)
    a.data.foreach_get("value", r)
    return r


def test_segment_and_select_region(bumps):
    ob, fo, V, F = bumps
    assert bpy.ops.mesh.crestline_segment() == {"FINISHED"}
    r = regions(ob)
    cen = V[F].mean(1)
    inside_right = np.linalg.norm(cen[:, :2] - [0.7, 0], axis=1) < 0.2
    inside_left = np.linalg.norm(cen[:, :2] - [-0.7, 0], axis=1) < 0.2
    outside = np.linalg.norm(cen[:, :2], axis=1) > 1.4
    assert len(set(r[inside_right])) == 1 and len(set(r[inside_left])) == 1
    assert r[inside_right][0] != r[inside_left][0] != r[outside][0]
    # select one face inside the right bump, then its whole region
    import bmesh

    f0 = int(np.nonzero(inside_right)[0][0])
    bpy.ops.object.mode_set(mode="EDIT")
    bpy.context.tool_settings.mesh_select_mode = (False, False, True)  # regions are sets of faces
    bpy.ops.mesh.select_all(action="DESELECT")
    bm = bmesh.from_edit_mesh(ob.data)
    bm.faces.ensure_lookup_table()
    bm.faces[f0].select_set(True)
    bmesh.update_edit_mesh(ob.data)
    assert bpy.ops.mesh.crestline_select_region() == {"FINISHED"}
    bpy.ops.object.mode_set(mode="OBJECT")
    got = np.empty(len(F), bool)
    ob.data.polygons.foreach_get("select", got)
    assert np.array_equal(got, r == r[inside_right][0])


def test_regions_follow_the_lines(bumps):
    """Regions are recomputed when the lines change: without a segmentation, and after a line
    is deleted, Select Feature Region segments again (the panel says the regions are stale)."""
    ob, fo, V, F = bumps
    assert "crest_region" not in ob.data.attributes
    assert bpy.ops.mesh.crestline_select_region(region=0) == {"FINISHED"}
    cen = V[F].mean(1)
    left = np.linalg.norm(cen[:, :2] - [-0.7, 0], axis=1) < 0.2
    outside = np.linalg.norm(cen[:, :2], axis=1) > 1.4
    assert regions(ob)[left][0] != regions(ob)[outside][0]
    cv = fo.data
    kinds = curve_attr(cv, "crest_kind", dtype=np.int8)
    offs = np.empty(len(cv.curves) + 1, np.int32)
    cv.curve_offset_data.foreach_get("value", offs)
    P = curve_attr(cv, "position", 3)
    ring = next(c for c in range(len(kinds)) if kinds[c] == 1 and P[offs[c]:offs[c + 1], 0].mean() < 0)
    sel = np.zeros(len(cv.points), bool)
    sel[offs[ring]:offs[ring + 1]] = True
    delete_curve_points(fo, sel)  # the left bump's valley ring
    bpy.context.view_layer.objects.active = ob
    assert bpy.ops.mesh.crestline_select_region(region=0) == {"FINISHED"}
    r = regions(ob)
    assert r[left][0] == r[outside][0]  # the left bump's inside joined the outside


@pytest.mark.parametrize("op", ["straighten", "planarize", "circularize", "smooth_line"])
def test_line_adjustments_move_the_curve_and_deform(bumps, op):
    ob, fo, V, F = bumps
    kinds = curve_attr(fo.data, "crest_kind", dtype=np.int8)
    c = int(np.nonzero(kinds == 1)[0][0])  # a valley ring
    bpy.context.view_layer.objects.active = fo
    if op == "straighten":
        with pytest.raises(RuntimeError, match="closed line cannot be straightened"):
            getattr(bpy.ops.curves, f"crestline_{op}")(curve_index=c)
        return
    before = curve_attr(fo.data, "position", 3).copy()
    assert getattr(bpy.ops.curves, f"crestline_{op}")(curve_index=c) == {"FINISHED"}
    after = curve_attr(fo.data, "position", 3)
    offs = np.empty(len(fo.data.curves) + 1, np.int32)
    fo.data.curve_offset_data.foreach_get("value", offs)
    sl = slice(offs[c], offs[c + 1])
    assert np.abs(after[sl] - before[sl]).max() > 0  # this curve changed
    mask = np.ones(len(before), bool)
    mask[sl] = False
    assert np.array_equal(after[mask], before[mask])  # the others did not
    if op == "planarize":
        P = after[sl].astype(float)
        n = np.linalg.svd(P - P.mean(0))[2][-1]
        assert np.abs((P - P.mean(0)) @ n).max() < 1e-5
    assert "Crestline" in ob.data.shape_keys.key_blocks


def test_circularize_then_restore_curvature(bumps):
    """Zhou et al. Fig. 1: a line made circular, the mesh deformed to follow, and the original
    curvature restored around it: the curvature change the deformation made away from the lines
    shrinks."""
    from scipy.spatial import cKDTree

    from core.editing.engine import target_curvatures

    ob, fo, V, F = bumps
    # plain ARAP, as in the paper: its curvature change away from the lines is 0.26 here, against
    # 0.070 with the default smooth rotations; Restore takes either to 0.036-0.038
    bpy.context.scene.crestline.smooth_rotations = 0.0
    cv = fo.data
    kinds = curve_attr(cv, "crest_kind", dtype=np.int8)
    offs = np.empty(len(cv.curves) + 1, np.int32)
    cv.curve_offset_data.foreach_get("value", offs)
    P = curve_attr(cv, "position", 3)
    c = next(i for i in range(len(kinds)) if kinds[i] == 1 and P[offs[i]:offs[i + 1], 0].mean() > 0)
    sl = slice(offs[c], offs[c + 1])
    P[sl, 0] = 0.7 + 1.3 * (P[sl, 0] - 0.7)  # the ring becomes an ellipse ...
    cv.attributes["position"].data.foreach_set("vector", P.astype(np.float32).ravel())
    bpy.context.view_layer.objects.active = fo
    assert bpy.ops.curves.crestline_circularize(curve_index=c) == {"FINISHED"}  # ... then a circle
    k1, k2 = target_curvatures(V, F)
    h = float(np.mean(np.linalg.norm(V[F[:, 0]] - V[F[:, 1]], axis=1)))
    away = cKDTree(curve_attr(cv, "position", 3)).query(V)[0] > 3 * h

    def dev(X):
        j1, j2 = target_curvatures(X, F)
        return np.mean(np.abs(j1 - k1)[away] + np.abs(j2 - k2)[away])

    kb = ob.data.shape_keys.key_blocks["Crestline"]
    X1 = np.empty(len(V) * 3, np.float32)
    kb.data.foreach_get("co", X1)
    assert bpy.ops.curves.crestline_circularize(curve_index=c, restore_after=True) == {"FINISHED"}
    X2 = np.empty(len(V) * 3, np.float32)
    kb.data.foreach_get("co", X2)
    d1, d2 = dev(X1.reshape(-1, 3).astype(float)), dev(X2.reshape(-1, 3).astype(float))
    assert d2 < 0.5 * d1, (d1, d2)


@pytest.mark.parametrize("mode", [(True, False, False), (False, True, False), (False, False, True)])
def test_select_region_keeps_the_select_mode(bumps, mode):
    ob, fo, V, F = bumps
    assert bpy.ops.mesh.crestline_segment() == {"FINISHED"}
    r = regions(ob)
    bpy.ops.object.mode_set(mode="EDIT")
    ts = bpy.context.tool_settings
    ts.mesh_select_mode = mode
    bpy.ops.mesh.select_all(action="DESELECT")
    assert bpy.ops.mesh.crestline_select_region(region=int(r[0])) == {"FINISHED"}
    assert tuple(ts.mesh_select_mode) == mode
    bpy.ops.object.mode_set(mode="OBJECT")
    got = np.empty(len(F), bool)
    ob.data.polygons.foreach_get("select", got)
    want = r == r[0]
    assert got[want].all()  # the whole region, and outside it at most faces whose corners all lie on it
    vsel = np.zeros(len(V), bool)
    vsel[F[want].ravel()] = True
    assert not (got & ~want & ~vsel[F].all(axis=1)).any()
    assert (got & ~want).sum() <= 0.05 * want.sum()


def test_picked_region_drives_the_region_edits(bumps, addon):
    import importlib

    regions_mod = importlib.import_module(addon + ".operators.regions")
    ob, fo, V, F = bumps
    assert bpy.ops.mesh.crestline_segment() == {"FINISHED"}
    assert regions_mod.region_target(ob)[0] == -1  # nothing picked: the edits ask for a choice
    with pytest.raises(RuntimeError, match="choose the region"):
        bpy.ops.mesh.crestline_region_invert()
    r = regions(ob)
    cen = V[F].mean(1)
    right = int(r[np.linalg.norm(cen[:, :2] - [0.7, 0], axis=1) < 0.2][0])
    assert bpy.ops.mesh.crestline_pick_region(region=right) == {"FINISHED"}
    assert ob.crestline_region == right
    region, what = regions_mod.region_target(ob)
    assert region == right and f"Region {right}" in what
    assert regions_mod.region_target(fo)[0] == right  # the feature object active: its mesh's pick
    # the sidebar's Invert button carries region=picked (panels/__init__.py)
    assert bpy.ops.mesh.crestline_region_invert(region=region, iterations=30) == {"FINISHED"}
    kb = ob.data.shape_keys.key_blocks["Crestline"]
    X = np.empty(len(V) * 3, np.float32)
    kb.data.foreach_get("co", X)
    moved = np.linalg.norm(X.reshape(-1, 3) - V, axis=1) > 1e-6
    inside = np.zeros(len(V), bool)
    inside[F[r == right].ravel()] = True
    assert moved.any() and not (moved & ~inside).any()  # only the picked region changed
    bpy.ops.object.mode_set(mode="EDIT")
    assert regions_mod.region_target(ob) == (-1, "Regions under the selected faces")
    bpy.ops.object.mode_set(mode="OBJECT")
    assert bpy.ops.mesh.crestline_pick_region(region=right) == {"FINISHED"}  # again: unpicked
    assert ob.crestline_region == -1


def test_region_edits_act_on_the_stored_regions(bumps):
    """A region edit uses the regions as segmented (with the user's options) while they come
    from the current lines: with Minimum Region 613 the smaller bump's inside (612 faces) joins
    region 0, so inverting region 0 changes it; the edit used to segment again with the
    defaults (where region 0 is the outside only) and stored that over the user's regions."""
    ob, fo, V, F = bumps
    assert bpy.ops.mesh.crestline_segment(min_faces=613) == {"FINISHED"}
    r = regions(ob)
    assert r.max() == 1
    cen = V[F].mean(1)
    small = [np.linalg.norm(cen[:, :2] - [x, 0], axis=1) < 0.15 for x in (-0.7, 0.7)]
    joined = next(s for s in small if (r[s] == 0).all())  # the bump whose inside is in region 0
    assert bpy.ops.mesh.crestline_region_invert(region=0, iterations=15) == {"FINISHED"}
    assert np.array_equal(regions(ob), r)  # the user's segmentation is kept
    kb = ob.data.shape_keys.key_blocks["Crestline"]
    X = np.empty(len(V) * 3, np.float32)
    kb.data.foreach_get("co", X)
    moved = np.linalg.norm(X.reshape(-1, 3) - V, axis=1) > 1e-4
    assert moved[np.unique(F[joined])].mean() > 0.5  # it was edited with region 0
