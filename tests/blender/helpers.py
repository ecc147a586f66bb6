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


def curve_attr(cv, name: str, width: int = 1, dtype=np.float32) -> np.ndarray:
    a = cv.attributes[name]
    n = len(a.data)
    out = np.empty(n * width, dtype=dtype)
    key = "vector" if a.data_type in ("FLOAT_VECTOR",) else "value"
    a.data.foreach_get(key, out)
    return out.reshape(n, width) if width > 1 else out
