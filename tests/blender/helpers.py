"""Small helpers for the headless tests: generated meshes as Blender objects."""

import bpy

import numpy as np


def mesh_object(name: str, V: np.ndarray, F: np.ndarray) -> bpy.types.Object:
    me = bpy.data.meshes.new(name)
    me.from_pydata(V.tolist(), [], F.tolist())
    me.update()
    ob = bpy.data.objects.new(name, me)
    bpy.context.scene.collection.objects.link(ob)
    bpy.context.view_layer.objects.active = ob
    ob.select_set(True)
    return ob


def bulk_mesh_object(name: str, V: np.ndarray, F: np.ndarray) -> bpy.types.Object:
    """A triangle mesh object built by ``foreach_set`` (positions stored as float32, as Blender
    keeps them), fast for millions of faces; selected and active."""
    me = bpy.data.meshes.new(name)
    me.vertices.add(len(V))
    me.vertices.foreach_set("co", np.asarray(V, np.float32).ravel())
    me.loops.add(F.size)
    me.loops.foreach_set("vertex_index", np.asarray(F, np.int32).ravel())
    me.polygons.add(len(F))
    me.polygons.foreach_set("loop_start", np.arange(0, F.size, 3, dtype=np.int32))
    me.update(calc_edges=True)
    ob = bpy.data.objects.new(name, me)
    bpy.context.scene.collection.objects.link(ob)
    bpy.context.view_layer.objects.active = ob
    ob.select_set(True)
    return ob


def curve_attr(cv, name: str, width: int = 1, dtype=np.float32) -> np.ndarray:
    a = cv.attributes[name]
    n = len(a.data)
    out = np.empty(n * width, dtype=dtype)
    key = "vector" if a.data_type in ("FLOAT_VECTOR",) else "value"
    a.data.foreach_get(key, out)
    return out.reshape(n, width) if width > 1 else out


def edit_curves(fo) -> None:
    """Make the Curves object ``fo`` the only selected, active object and enter its Edit Mode."""
    for o in bpy.context.selected_objects:
        o.select_set(False)
    bpy.context.view_layer.objects.active = fo
    fo.select_set(True)
    bpy.ops.object.mode_set(mode="EDIT")


def delete_curve_points(fo, sel: np.ndarray) -> None:
    """Delete the points selected by the (n_points,) bool mask, as the user would in Edit Mode."""
    edit_curves(fo)
    bpy.ops.curves.select_all(action="DESELECT")
    fo.data.attributes[".selection"].data.foreach_set("value", sel)
    assert bpy.ops.curves.delete() == {"FINISHED"}
    bpy.ops.object.mode_set(mode="OBJECT")
