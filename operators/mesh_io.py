"""Blender mesh <-> numpy (foreach_get/foreach_set only; no geometry here)."""

from __future__ import annotations

import bpy

import zlib
from contextlib import contextmanager

import numpy as np

from ..core import CrestlineError, Polygons, triangulate_polygons

TOPOLOGY_CHANGING = {
    "ARRAY", "BEVEL", "BOOLEAN", "BUILD", "DECIMATE", "EDGE_SPLIT", "NODES", "MASK", "MIRROR",
    "MULTIRES", "REMESH", "SCREW", "SKIN", "SOLIDIFY", "SUBSURF", "TRIANGULATE", "VOLUME_TO_MESH",
    "WELD", "WIREFRAME",
}


class MeshInputError(Exception):
    """The selected object cannot be used as a mesh."""


@contextmanager
def outside_edit_mode(obj: bpy.types.Object):
    """Writes to mesh data (shape keys, attributes) only stick outside Edit Mode (leaving it
    writes the edit mesh back over them): leave it for the write, re-enter afterwards."""
    was_edit = obj.mode == "EDIT"
    if was_edit:
        bpy.ops.object.mode_set(mode="OBJECT")
    try:
        yield
    finally:
        if was_edit:
            bpy.ops.object.mode_set(mode="EDIT")


def require_editable(obj: bpy.types.Object) -> None:
    """Refuse linked or library-overridden mesh data: Crestline writes shape keys and attributes
    into the mesh, which Blender does not allow (or would lose) there."""
    me = obj.data
    for what, idt in (("object", obj), ("mesh", me)):
        if idt.library is not None:
            raise MeshInputError(f"'{obj.name}': its {what} is linked from '{idt.library.filepath}' and cannot be "
                                 "edited; make it local first (Object > Relations > Make Local)")
    if me.override_library is not None or getattr(me, "is_runtime_data", False):
        raise MeshInputError(f"'{obj.name}': its mesh is a library override; Crestline needs local mesh data "
                             "(Object > Relations > Make Local)")


def require_mesh(obj: bpy.types.Object | None) -> bpy.types.Object:
    if obj is None:
        raise MeshInputError("No active object: select a mesh object first")
    if obj.type != "MESH":
        raise MeshInputError(f"'{obj.name}' is a {obj.type.lower()} object; Crestline needs a mesh")
    require_editable(obj)
    if obj.mode == "EDIT":
        obj.update_from_editmode()
    me = obj.data
    if len(me.vertices) == 0 or len(me.polygons) == 0:
        raise MeshInputError(f"'{obj.name}' has no faces: feature lines need a surface")
    return obj


def _attr_array(attrs, name: str, n: int, width: int, dtype, key: str):
    """An attribute as a numpy array via foreach_get (a memcpy for generic attributes)."""
    a = attrs.get(name)
    if a is None:
        return None
    out = np.empty(n * width, dtype=dtype)
    a.data.foreach_get(key, out)
    return out


def read_vertices(me: bpy.types.Mesh) -> np.ndarray:
    """(n, 3) float64 local vertex positions of the base mesh."""
    n = len(me.vertices)
    co = _attr_array(me.attributes, "position", n, 3, np.float32, "vector")
    if co is None:
        co = np.empty(n * 3, dtype=np.float32)
        me.vertices.foreach_get("co", co)
    return co.reshape(-1, 3).astype(np.float64)


_POLY_SIZES: dict[int, tuple] = {}  # mesh pointer -> (counts, corner vertices, edges, corner counts, key)


def _read_polygons(me: bpy.types.Mesh) -> tuple[np.ndarray, np.ndarray, str]:
    """Corner vertices (L,) int32, corner counts (P,) and the topology key (``topology_key``).

    The corner counts come from ``polygons.loop_start``, which Blender has no bulk reader for
    (1.2 ms at 31k quads, the live preview reads them on every edit); they and the key are reused
    while the mesh's counts, its corner vertices and its edges equal those of the last read
    (compared, 0.2 ms at 126k quads where their CRCs took 1.2 ms; another split of the same corners
    into as many polygons would need other edges, or degenerate polygons)."""
    nl = len(me.loops)
    lv = _attr_array(me.attributes, ".corner_vert", nl, 1, np.int32, "value")
    if lv is None:  # older or future layouts: the (slower) loop API
        lv = np.empty(nl, dtype=np.int32)
        me.loops.foreach_get("vertex_index", lv)
    lv = np.ascontiguousarray(lv, np.int32)
    ev = _attr_array(me.attributes, ".edge_verts", len(me.edges), 2, np.int32, "value")
    counts = (len(me.vertices), len(me.polygons), nl, len(me.edges))
    got = _POLY_SIZES.get(me.as_pointer())
    if (ev is not None and got is not None and got[0] == counts and np.array_equal(got[1], lv)
            and np.array_equal(got[2], ev)):
        return lv, got[3], got[4]
    start = np.empty(len(me.polygons), dtype=np.int32)
    me.polygons.foreach_get("loop_start", start)
    tot = np.diff(np.append(start, nl)).astype(np.int64)
    h = zlib.crc32(np.ascontiguousarray(tot, np.int32), zlib.crc32(lv))
    topo = f"{len(me.vertices)}:{len(me.polygons)}:{h:08x}"
    if ev is not None:
        if len(_POLY_SIZES) >= 8:
            _POLY_SIZES.clear()
        tot.flags.writeable = False
        _POLY_SIZES[me.as_pointer()] = (counts, lv.copy(), np.array(ev), tot, topo)
    return lv, tot, topo


def read_polygons(me: bpy.types.Mesh) -> tuple[np.ndarray, np.ndarray]:
    """Corner vertices (L,) and corner counts (P,) of every polygon (see ``_read_polygons``)."""
    lv, tot, _ = _read_polygons(me)
    return lv.astype(np.int64), tot


def read_sharp_edges(me: bpy.types.Mesh) -> np.ndarray | None:
    """(k, 2) vertex pairs of the edges marked sharp (Mesh > Shading > Mark Sharp), or None."""
    a = me.attributes.get("sharp_edge")
    if a is None or a.domain != "EDGE" or a.data_type != "BOOLEAN" or len(a.data) != len(me.edges):
        return None
    sharp = np.empty(len(me.edges), bool)
    a.data.foreach_get("value", sharp)
    if not sharp.any():
        return None
    E = np.empty(len(me.edges) * 2, np.int32)
    me.edges.foreach_get("vertices", E)
    return E.reshape(-1, 2)[sharp].astype(np.int64)


_TRIANGULATED: dict[str, tuple[np.ndarray, np.ndarray]] = {}


def _triangulated(topo: str, lv: np.ndarray, tot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``triangulate_polygons`` of the last topologies read (the live preview reads the same mesh
    on every edit); the arrays are shared, read-only."""
    got = _TRIANGULATED.get(topo)
    if got is None:
        F, src = triangulate_polygons(lv.astype(np.int64), tot)
        F.flags.writeable = False
        src.flags.writeable = False
        if len(_TRIANGULATED) >= 4:
            _TRIANGULATED.clear()
        got = _TRIANGULATED[topo] = (F, src)
    return got


def read_mesh(me: bpy.types.Mesh, *, with_polygons: bool = False):
    """V (n, 3), fan-triangulated F (m, 3) and the topology key, from one read; with
    ``with_polygons`` also the polygons (``core.Polygons``) and each triangle's polygon."""
    lv, tot, topo = _read_polygons(me)
    F, tri_src = _triangulated(topo, lv, tot)
    out = (read_vertices(me), F, topo)
    if with_polygons:
        out = (*out, Polygons(lv.astype(np.int64), tot), tri_src)
    return out


def read_bound_mesh(mesh_obj: bpy.types.Object, feat_obj: bpy.types.Object, *, with_polygons: bool = False):
    """``read_mesh`` of the mesh, checked against the topology its feature lines were bound to."""
    out = read_mesh(mesh_obj.data, with_polygons=with_polygons)
    bound = feat_obj.data.get("crest_mesh_topology")
    if bound is not None and bound != out[2]:
        raise CrestlineError(f"'{mesh_obj.name}' was edited after its feature lines were extracted (the topology "
                             "changed): run Extract Feature Lines again")
    return out


def read_triangles(me: bpy.types.Mesh) -> tuple[np.ndarray, np.ndarray]:
    """V (n, 3) and fan-triangulated F (m, 3) of the base mesh."""
    V, F, _ = read_mesh(me)
    return V, F


def topology_key(me: bpy.types.Mesh) -> str:
    """A short hash of the vertex count and polygon corners: changes when the topology changes."""
    return _read_polygons(me)[2]


def topology_modifiers(obj: bpy.types.Object) -> list[str]:
    """Names of enabled modifiers that may change the topology of the evaluated mesh."""
    return [m.name for m in obj.modifiers if m.type in TOPOLOGY_CHANGING and m.show_viewport]
