"""Results go into shape keys: the Basis is the user's mesh, never overwritten."""

from __future__ import annotations

import bpy

import numpy as np

from . import mesh_io
from .mesh_io import outside_edit_mode

EDIT_KEY = "Crestline"  # deformations and curvature edits
SMOOTH_KEY = "Crestline Smooth"


def write_shape_key(obj: bpy.types.Object, name: str, X: np.ndarray) -> bpy.types.ShapeKey:
    """Create (or update) shape key ``name`` with positions X (n, 3); a Basis is added first when
    the mesh has no shape keys. Other keys are left as they are. The key's value is set to 1."""
    me = obj.data
    with outside_edit_mode(obj):
        if me.shape_keys is None:
            obj.shape_key_add(name="Basis", from_mix=False)
        kb = me.shape_keys.key_blocks.get(name)
        if kb is None:
            kb = obj.shape_key_add(name=name, from_mix=False)
        kb.data.foreach_set("co", np.ascontiguousarray(X, dtype=np.float32).ravel())
        kb.value = 1.0
        me.update()
    return me.shape_keys.key_blocks[name]


def read_shape_key(obj: bpy.types.Object, name: str) -> np.ndarray | None:
    keys = obj.data.shape_keys
    kb = keys.key_blocks.get(name) if keys else None
    if kb is None:
        return None
    co = np.empty(len(kb.data) * 3, dtype=np.float32)
    kb.data.foreach_get("co", co)
    return co.reshape(-1, 3).astype(np.float64)


def anchor_vertices(obj: bpy.types.Object, group: str) -> np.ndarray:
    """Indices of the vertices in vertex group ``group`` with weight > 0 (empty if absent)."""
    vg = obj.vertex_groups.get(group) if group else None
    if vg is None:
        return np.zeros(0, dtype=np.int64)
    gi = vg.index
    return np.array([v.index for v in obj.data.vertices if any(g.group == gi and g.weight > 0 for g in v.groups)],
                    dtype=np.int64)


def current_shape(mesh_obj: bpy.types.Object) -> np.ndarray:
    """The "Crestline" key's positions, or the base mesh's when there is no such key."""
    X = read_shape_key(mesh_obj, EDIT_KEY)
    return X if X is not None else mesh_io.read_vertices(mesh_obj.data)
