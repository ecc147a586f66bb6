"""Points Blender made (Curves > Subdivide interpolates crest_edge and crest_t like any
attribute) are never trusted as bindings: they are projected, reported, and followed."""

import bpy

import re

import numpy as np
import pytest
from helpers import curve_attr, edit_curves, mesh_object

from core.lines.binding import valid_bindings
from samples import shapes


@pytest.fixture
def subdivided():
    V, F = shapes.gaussian_bump(4000)
    ob = mesh_object("Bump", V, F)
    assert bpy.ops.mesh.crestline_extract() == {"FINISHED"}
    fo = bpy.data.objects["Bump Features"]
    n0 = len(fo.data.points)
    edit_curves(fo)
    bpy.ops.curves.select_all(action="SELECT")
    assert bpy.ops.curves.subdivide(number_cuts=1) == {"FINISHED"}
    bpy.ops.object.mode_set(mode="OBJECT")
    cv = fo.data
    assert len(cv.points) > n0
    e = curve_attr(cv, "crest_edge", 2, dtype=np.int32)
    t = curve_attr(cv, "crest_t")
    rest = curve_attr(cv, "crest_rest", 3)
    new = ~valid_bindings(V, F, e, t, rest)
    assert new.sum() >= len(cv.points) - n0 - 2  # Blender's interpolated bindings are not trusted
    return ob, fo, V, F, new


def _key(ob):
    kb = ob.data.shape_keys.key_blocks["Crestline"]
    X = np.empty(len(kb.data) * 3, np.float32)
    kb.data.foreach_get("co", X)
    return X.reshape(-1, 3).astype(float)


def test_subdivided_points_are_projected_and_followed(subdivided, capsys):
    ob, fo, V, F, new = subdivided
    cv = fo.data
    P = curve_attr(cv, "position", 3)
    P[new, 2] += 0.02  # move only the points Blender made
    cv.attributes["position"].data.foreach_set("vector", P.ravel())
    bpy.context.view_layer.objects.active = ob
    assert bpy.ops.mesh.crestline_deform(method="laplacian_cotan", hard=True) == {"FINISHED"}
    out = capsys.readouterr().out
    assert re.search(rf"\({int(new.sum())} projected\)", out), out
    X = _key(ob)
    h = float(np.mean(np.linalg.norm(V[F[:, 0]] - V[F[:, 1]], axis=1)))
    from scipy.spatial import cKDTree

    # the surface follows the moved points: each lies on the deformed surface (within 0.05 h)
    from core.lines.binding import bind_to_surface

    _, _, _, dist = bind_to_surface(X, F, P[new].astype(float))
    assert dist.max() <= 0.05 * h, dist.max() / h
    assert cKDTree(X).query(P[new])[0].max() < 2 * h


def test_subdivided_points_left_alone_leave_the_mesh_alone(subdivided):
    ob, fo, V, F, new = subdivided
    bpy.context.view_layer.objects.active = ob
    P = curve_attr(fo.data, "position", 3)
    far = np.linalg.norm(P - P.mean(0), axis=1) > 10  # nothing is that far: move nothing
    assert not far.any()
    with pytest.raises(RuntimeError, match="no feature curve point has moved"):
        bpy.ops.mesh.crestline_deform()
    assert ob.data.shape_keys is None  # nothing written: the mesh is the rest mesh
    import core  # the solve itself (as the live preview runs it): the rest mesh, to rounding

    cv = fo.data
    o = np.empty(len(cv.curves) + 1, np.int32)
    cv.curve_offset_data.foreach_get("value", o)
    r = core.deform_to_curves(V, F, position=P, rest=curve_attr(cv, "crest_rest", 3),
                              edges=curve_attr(cv, "crest_edge", 2, dtype=np.int32), t=curve_attr(cv, "crest_t"),
                              curve_of_point=np.repeat(np.arange(len(cv.curves)), np.diff(o)), require_moved=False)
    h = float(np.mean(np.linalg.norm(V[F[:, 0]] - V[F[:, 1]], axis=1)))
    assert r.n_projected == int(new.sum())
    assert np.abs(r.X - V).max() <= 1e-3 * h
