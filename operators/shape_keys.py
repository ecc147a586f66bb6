"""Results go into shape keys: the Basis is the user's mesh, never overwritten."""

from __future__ import annotations

import bpy

import numpy as np

from . import mesh_io
from .mesh_io import outside_edit_mode

EDIT_KEY = "Crestline"  # deformations and curvature edits
SMOOTH_KEY = "Crestline Smooth"


def key_points(kb: bpy.types.ShapeKey):
    """The key block's points for foreach_get/foreach_set: ``ShapeKey.points`` (Blender 4.1+, a
    memcpy: 0.03 ms against 3.1 ms through ``data`` at 31k vertices), else ``data``."""
    pts = getattr(kb, "points", None)
    return kb.data if pts is None else pts


OWNED = "crestline_keys"  # custom property on the mesh's Key: role -> name of the key block Crestline made


def _owned_name(me: bpy.types.Mesh, role: str) -> str | None:
    """The name of the key block Crestline made for ``role``, if it still exists: a user's key
    that happens to have the same name is never taken for ours."""
    keys = me.shape_keys
    if keys is None:
        return None
    name = keys.get(OWNED, {}).get(role)
    if name is None or name not in keys.key_blocks or keys.key_blocks[name] == keys.reference_key:
        return None
    return name


def write_shape_key(obj: bpy.types.Object, role: str, X: np.ndarray) -> bpy.types.ShapeKey:
    """Write positions X (n, 3) into Crestline's key for ``role`` (``EDIT_KEY``, ``SMOOTH_KEY``),
    creating it when needed; a Basis is added first when the mesh has no shape keys. The key is
    named ``role`` unless the user has a key of that name (then Blender's ``.001`` suffix), and
    recorded as Crestline's on the Key datablock. Other keys are left as they are. Value 1."""
    me = obj.data
    X = np.ascontiguousarray(X, dtype=np.float32)
    if X.shape != (len(me.vertices), 3):
        raise mesh_io.MeshInputError(f"internal: {X.shape} positions for {len(me.vertices)} vertices")
    with outside_edit_mode(obj):
        if me.shape_keys is None:
            obj.shape_key_add(name="Basis", from_mix=False)
        name = _owned_name(me, role)
        if name is None:
            kb = obj.shape_key_add(name=role, from_mix=False)
            owned = dict(me.shape_keys.get(OWNED, {}))
            owned[role] = kb.name
            me.shape_keys[OWNED] = owned
        else:
            kb = me.shape_keys.key_blocks[name]
        key_points(kb).foreach_set("co", X.ravel())
        kb.value = 1.0
        me.update()
    return kb


def read_shape_key(obj: bpy.types.Object, role: str) -> np.ndarray | None:
    """Positions of Crestline's key for ``role`` (n, 3) float64, or None when there is none."""
    name = _owned_name(obj.data, role)
    if name is None:
        return None
    kb = obj.data.shape_keys.key_blocks[name]
    co = np.empty(len(kb.data) * 3, dtype=np.float32)
    key_points(kb).foreach_get("co", co)
    return co.reshape(-1, 3).astype(np.float64)


def snapshot(obj: bpy.types.Object, role: str) -> tuple[bool, np.ndarray | None]:
    """What ``rollback`` needs to undo writes to ``role``'s key: (the mesh had shape keys, X)."""
    return obj.data.shape_keys is not None, read_shape_key(obj, role)


def rollback(obj: bpy.types.Object, role: str, snap: tuple[bool, np.ndarray | None]) -> None:
    """Put ``role``'s key back as ``snapshot`` found it (remove it, and the Basis, if new)."""
    had_keys, X = snap
    me = obj.data
    with outside_edit_mode(obj):
        if X is not None:
            key_points(me.shape_keys.key_blocks[_owned_name(me, role)]).foreach_set("co", X.astype(np.float32).ravel())
        elif not had_keys and me.shape_keys is not None:
            obj.shape_key_clear()
        elif _owned_name(me, role) is not None:
            obj.shape_key_remove(me.shape_keys.key_blocks[_owned_name(me, role)])
        me.update()


def key_name(obj: bpy.types.Object, role: str) -> str | None:
    """The name of Crestline's key for ``role`` (for reports), or None."""
    return _owned_name(obj.data, role)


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
