"""Curvature-domain operators headless: they compose on the "Crestline" shape key."""

import bpy

import numpy as np
import pytest
from helpers import curve_attr, mesh_object

from core.editing.engine import target_curvatures
from samples import shapes


def key(ob):
    kb = ob.data.shape_keys.key_blocks["Crestline"]
    co = np.empty(len(kb.data) * 3, np.float32)
    kb.data.foreach_get("co", co)
    return co.reshape(-1, 3)


@pytest.fixture
def bump():
    V, F = shapes.gaussian_bump(5000)
    ob = mesh_object("Bump", V, F)
    assert bpy.ops.mesh.crestline_extract() == {"FINISHED"}
    return ob, bpy.data.objects["Bump Features"], V, F


def test_region_invert_then_sharpen_compose_on_the_shape_key(bump):
    ob, fo, V, F = bump
    assert bpy.ops.mesh.crestline_segment() == {"FINISHED"}
    r = np.empty(len(F), np.int32)
    ob.data.attributes["crest_region"].data.foreach_get("value", r)
    top = int(np.argmax(V[:, 2]))
    inner = int(r[np.argmin(np.linalg.norm(V[F].mean(1)[:, :2], axis=1))])  # the region holding the top
    assert bpy.ops.mesh.crestline_region_invert(region=inner) == {"FINISHED"}
    X1 = key(ob)
    assert X1[top, 2] < 0.0  # a dent now
    kinds = curve_attr(fo.data, "crest_kind", dtype=np.int8)
    assert bpy.ops.mesh.crestline_blur(curve_index=int(np.nonzero(kinds == 1)[0][0])) == {"FINISHED"}
    X2 = key(ob)
    assert X2[top, 2] < 0.0 and np.abs(X2 - X1).max() > 0  # started from the inverted state
    assert np.allclose(ob.data.shape_keys.key_blocks["Basis"].data[top].co[:], V[top], atol=1e-6)


def test_deform_then_restore_cures_the_dent_between_the_moved_lines():
    V, F = shapes.gaussian_bump(6000, 0.3, 0.15, 1.6, centres=((-0.8, 0), (0.8, 0)))
    ob = mesh_object("Two", V, F)
    assert bpy.ops.mesh.crestline_extract() == {"FINISHED"}
    fo = bpy.data.objects["Two Features"]
    P = curve_attr(fo.data, "position", 3)
    P[:, 0] += np.sign(P[:, 0]) * 0.15  # pull the two bumps' lines apart
    fo.data.attributes["position"].data.foreach_set("vector", P.astype(np.float32).ravel())
    bpy.context.view_layer.objects.active = ob
    # plain ARAP (no rotation smoothness) leaves the deeper dent: curvature deviation 0.23 there,
    # against 0.057 with the default smooth rotations; restore takes either below 0.01
    assert bpy.ops.mesh.crestline_deform(method="arap", iterations=50, smooth_rotations=0.0) == {"FINISHED"}
    X = key(ob).astype(float)
    flat = (np.abs(V[:, 0]) < 0.15) & (np.abs(V[:, 1]) < 0.6)
    k1, k2 = target_curvatures(V, F)

    def dev(Y):
        j1, j2 = target_curvatures(Y, F)
        return np.mean(np.abs(j1 - k1)[flat] + np.abs(j2 - k2)[flat])

    assert bpy.ops.mesh.crestline_restore_curvature() == {"FINISHED"}
    assert dev(key(ob).astype(float)) <= 0.1 * dev(X)
    assert np.allclose(ob.data.shape_keys.key_blocks["Basis"].data[0].co[:], V[0], atol=1e-6)


def test_restore_in_selected_regions_keeps_the_rest(bump):
    ob, fo, V, F = bump
    P = curve_attr(fo.data, "position", 3)
    P[:, 2] += 0.05
    fo.data.attributes["position"].data.foreach_set("vector", P.astype(np.float32).ravel())
    bpy.context.view_layer.objects.active = ob
    assert bpy.ops.mesh.crestline_deform(method="arap") == {"FINISHED"}
    X = key(ob)
    ob.data.polygons.foreach_set("select", np.zeros(len(ob.data.polygons), bool))
    with pytest.raises(RuntimeError, match="select faces"):
        bpy.ops.mesh.crestline_restore_curvature(scope="regions")
    top = int(np.argmax(V[:, 2]))
    centre = np.linalg.norm(V[F].mean(1)[:, :2], axis=1) < 0.05
    ob.data.polygons.foreach_set("select", centre)
    assert bpy.ops.mesh.crestline_restore_curvature(scope="regions") == {"FINISHED"}
    Y = key(ob)
    outside = np.linalg.norm(V[:, :2], axis=1) > 0.7  # beyond the valley ring: another region
    assert np.array_equal(Y[outside], X[outside])
    assert np.abs(Y[top] - X[top]).max() > 0


def test_flatten_planarizes_a_saddle_shaped_rim_first(bump):
    ob, fo, V, F = bump
    th, r = np.arctan2(V[:, 1], V[:, 0]), np.linalg.norm(V[:, :2], axis=1)
    X = V.copy()
    X[:, 2] += 0.05 * np.cos(2 * th) * np.exp(-(((r - 0.48) / 0.15) ** 2))  # the rim becomes a saddle
    ob.data.vertices.foreach_set("co", X.astype(np.float32).ravel())
    assert bpy.ops.mesh.crestline_segment() == {"FINISHED"}
    reg = np.empty(len(F), np.int32)
    ob.data.attributes["crest_region"].data.foreach_get("value", reg)
    inner = int(reg[np.argmin(np.linalg.norm(V[F].mean(1)[:, :2], axis=1))])
    assert bpy.ops.mesh.crestline_region_flatten(region=inner) == {"FINISHED"}
    P1 = curve_attr(fo.data, "position", 3)
    c = P1.mean(0)
    n = np.linalg.svd(P1 - c)[2][-1]
    assert np.abs((P1 - c) @ n).max() < 1e-3  # the enclosing line now lies in a plane
    Y = key(ob)
    e = curve_attr(fo.data, "crest_edge", 2, dtype=np.int32)
    t = curve_attr(fo.data, "crest_t")[:, None]
    on_mesh = (1 - t) * Y[e[:, 0]] + t * Y[e[:, 1]]
    assert np.abs((on_mesh - c) @ n).max() < 1e-3  # and the surface follows it
    top = int(np.argmax(V[:, 2]))
    assert abs((Y[top] - c) @ n) < 0.01  # the inside is flat in that plane


def test_region_edit_from_edit_mode_keeps_its_result(bump):
    """The natural workflow: select faces in Edit Mode, run the edit, leave Edit Mode."""
    ob, fo, V, F = bump
    bpy.context.view_layer.objects.active = ob
    centre = np.linalg.norm(V[F].mean(1)[:, :2], axis=1) < 0.05
    ob.data.polygons.foreach_set("select", centre)
    bpy.ops.object.mode_set(mode="EDIT")
    assert bpy.ops.mesh.crestline_region_invert() == {"FINISHED"}
    assert ob.mode == "EDIT"
    bpy.ops.object.mode_set(mode="OBJECT")
    top = int(np.argmax(V[:, 2]))
    assert key(ob)[top, 2] < 0.0  # the dent survived leaving Edit Mode
    assert "crest_region" in ob.data.attributes


def test_add_feature_along_a_selected_edge_path(bump):
    import scipy.sparse as sp
    from scipy.sparse.csgraph import dijkstra

    ob, fo, V, F = bump
    E = np.unique(np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1), axis=0)
    w = np.linalg.norm(V[E[:, 0]] - V[E[:, 1]], axis=1)
    G = sp.coo_matrix((w, (E[:, 0], E[:, 1])), shape=(len(V), len(V))).tocsr()
    a = int(np.argmin(np.linalg.norm(V[:, :2] - [-0.5, -0.7], axis=1)))
    b = int(np.argmin(np.linalg.norm(V[:, :2] - [0.5, -0.7], axis=1)))
    _, pred = dijkstra(G, directed=False, indices=a, return_predecessors=True)
    path = [b]
    while path[-1] != a:
        path.append(int(pred[path[-1]]))
    import bmesh

    bpy.context.view_layer.objects.active = ob
    bpy.ops.object.mode_set(mode="EDIT")
    bpy.ops.mesh.select_mode(type="EDGE")
    bm = bmesh.from_edit_mesh(ob.data)  # selecting edges outside Edit Mode crashes bpy 5.0.1
    bm.verts.ensure_lookup_table()
    for el in (*bm.verts, *bm.edges, *bm.faces):
        el.select = False
    for u, v in zip(path[:-1], path[1:], strict=True):
        bm.edges.get((bm.verts[u], bm.verts[v])).select = True
    bmesh.update_edit_mesh(ob.data)
    n0 = len(fo.data.curves)
    assert bpy.ops.mesh.crestline_add_feature(kind="ridge") == {"FINISHED"}
    bpy.ops.object.mode_set(mode="OBJECT")
    assert len(fo.data.curves) == n0 + 1
    assert np.abs(key(ob) - V).max() > 1e-3  # the surface changed along the path


def test_restore_needs_a_deformation_first(bump):
    ob, fo, V, F = bump
    with pytest.raises(RuntimeError, match="deform the mesh first"):
        bpy.ops.mesh.crestline_restore_curvature()


def test_line_edit_needs_a_line(bump):
    ob, fo, V, F = bump
    with pytest.raises(RuntimeError, match="select a feature curve"):
        bpy.ops.mesh.crestline_sharpen()


def test_add_feature_from_a_drawn_curves_object_joins_the_feature_object(bump):
    ob, fo, V, F = bump
    x = np.linspace(-0.55, 0.55, 12)
    P = np.stack([x, -0.7 + 0.05 * x**2, 0 * x], 1).astype(np.float32)
    cv = bpy.data.hair_curves.new("Drawn")
    cv.add_curves([len(P)])
    cv.attributes["position"].data.foreach_set("vector", P.ravel())
    drawn = bpy.data.objects.new("Drawn", cv)
    bpy.context.scene.collection.objects.link(drawn)
    n0 = len(fo.data.curves)
    ob.select_set(True)
    drawn.select_set(True)
    bpy.context.view_layer.objects.active = ob
    assert bpy.ops.mesh.crestline_add_feature(kind="ridge") == {"FINISHED"}
    assert len(fo.data.curves) == n0 + 1
    assert curve_attr(fo.data, "crest_kind", dtype=np.int8)[-1] == 0
    assert "Crestline" in ob.data.shape_keys.key_blocks
