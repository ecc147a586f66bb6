"""Blender mesh <-> numpy (foreach_get/foreach_set only; no geometry here)."""

from __future__ import annotations

import bpy

import zlib

import numpy as np

from ..core import triangulate_polygons

TOPOLOGY_CHANGING = {
    "ARRAY", "BEVEL", "BOOLEAN", "BUILD", "DECIMATE", "EDGE_SPLIT", "NODES", "MASK", "MIRROR",
    "MULTIRES", "REMESH", "SCREW", "SKIN", "SOLIDIFY", "SUBSURF", "TRIANGULATE", "VOLUME_TO_MESH",
    "WELD", "WIREFRAME",
}


class MeshInputError(Exception):
    """The selected object cannot be used as a mesh."""


def require_mesh(obj: bpy.types.Object | None) -> bpy.types.Object:
    if obj is None:
        raise MeshInputError("No active object: select a mesh object first")
    if obj.type != "MESH":
        raise MeshInputError(f"'{obj.name}' is a {obj.type.lower()} object; Crestline needs a mesh")
    if obj.mode == "EDIT":
        obj.update_from_editmode()
    me = obj.data
    if len(me.vertices) == 0 or len(me.polygons) == 0:
        raise MeshInputError(f"'{obj.name}' has no faces: feature lines need a surface")
    return obj


def read_vertices(me: bpy.types.Mesh) -> np.ndarray:
    """(n, 3) float64 local vertex positions of the base mesh."""
    co = np.empty(len(me.vertices) * 3, dtype=np.float32)
    me.vertices.foreach_get("co", co)
    return co.reshape(-1, 3).astype(np.float64)


def read_polygons(me: bpy.types.Mesh) -> tuple[np.ndarray, np.ndarray]:
    """Corner vertices (L,) and corner counts (P,) of every polygon."""
    lv = np.empty(len(me.loops), dtype=np.int32)
    me.loops.foreach_get("vertex_index", lv)
    tot = np.empty(len(me.polygons), dtype=np.int32)
    me.polygons.foreach_get("loop_total", tot)
    return lv.astype(np.int64), tot.astype(np.int64)


def read_triangles(me: bpy.types.Mesh) -> tuple[np.ndarray, np.ndarray]:
    """V (n, 3) and fan-triangulated F (m, 3) of the base mesh."""
    lv, tot = read_polygons(me)
    F, _ = triangulate_polygons(lv, tot)
    return read_vertices(me), F


def topology_key(me: bpy.types.Mesh) -> str:
    """A short hash of the vertex count and polygon corners: changes when the topology changes."""
    lv, tot = read_polygons(me)
    h = zlib.crc32(lv.astype(np.int32).tobytes())
    h = zlib.crc32(tot.astype(np.int32).tobytes(), h)
    return f"{len(me.vertices)}:{len(me.polygons)}:{h:08x}"


def topology_modifiers(obj: bpy.types.Object) -> list[str]:
    """Names of enabled modifiers that may change the topology of the evaluated mesh."""
    return [m.name for m in obj.modifiers if m.type in TOPOLOGY_CHANGING and m.show_viewport]
