"""The feature object: a Curves object holding the lines, bound to its mesh; read and write it.

Data contract (README "Feature object"): point ``crest_edge`` (INT32_2D), ``crest_t`` (FLOAT),
``crest_rest`` (FLOAT_VECTOR); curve ``crest_kind`` (INT8), ``crest_strength``,
``crest_sharpness`` (FLOAT), ``cyclic``; ``material_index`` = kind, for the colours.
Custom properties on the Curves data: ``crest_mesh_topology`` (see mesh_io.topology_key).
Everything is read with foreach_get and written with foreach_set.
"""

from __future__ import annotations

import bpy

import zlib
from types import SimpleNamespace

import numpy as np

from ..core import KINDS
from ..core.lines.binding import stack_lines
from . import mesh_io

ROLE = "crestline_features"

#: viewport colours per kind: warm ridges, cool valleys (as in the papers' figures)
KIND_COLOURS = {
    "ridge": (0.95, 0.35, 0.08, 1.0),
    "valley": (0.10, 0.45, 0.95, 1.0),
    "max_hyperbolic": (0.95, 0.80, 0.20, 1.0),
    "min_hyperbolic": (0.30, 0.85, 0.85, 1.0),
}

def kind_material(kind: str) -> bpy.types.Material:
    name = f"Crestline {kind.replace('_', ' ').title()}"
    mat = bpy.data.materials.get(name)
    if mat is None:
        mat = bpy.data.materials.new(name)
        mat.diffuse_color = KIND_COLOURS[kind]
    return mat

def find_feature_object(mesh_obj: bpy.types.Object) -> bpy.types.Object | None:
    """The feature object bound to ``mesh_obj``, if any."""
    for ob in mesh_obj.children:
        if ob.type == "CURVES" and ob.get(ROLE) and ob.data.surface == mesh_obj:
            return ob
    return None

def build_curves(name: str, lines, mesh_obj: bpy.types.Object, topology: str) -> bpy.types.Curves:
    """A new Curves datablock holding ``lines`` (core.FeatureLine) with the crest_* attributes."""
    cv = bpy.data.hair_curves.new(name)
    sizes = [len(ln.points) for ln in lines]
    if sizes:
        cv.add_curves(sizes)
        cv.set_types(type="POLY")
        P, edges, t, _ = stack_lines(lines)
        P, edges, t = P.astype(np.float32), edges.astype(np.int32), t.astype(np.float32)
        cv.attributes["position"].data.foreach_set("vector", P.ravel())
        cv.attributes.new("crest_edge", "INT32_2D", "POINT").data.foreach_set("value", edges.ravel())
        cv.attributes.new("crest_t", "FLOAT", "POINT").data.foreach_set("value", t)
        cv.attributes.new("crest_rest", "FLOAT_VECTOR", "POINT").data.foreach_set("vector", P.ravel())
        kind = np.array([KINDS.index(ln.kind) for ln in lines], dtype=np.int32)
        cv.attributes.new("crest_kind", "INT8", "CURVE").data.foreach_set("value", kind)
        cv.attributes.new("crest_strength", "FLOAT", "CURVE").data.foreach_set(
            "value", np.array([ln.strength for ln in lines], dtype=np.float32))
        cv.attributes.new("crest_sharpness", "FLOAT", "CURVE").data.foreach_set(
            "value", np.array([ln.sharpness for ln in lines], dtype=np.float32))
        cv.attributes.new("cyclic", "BOOLEAN", "CURVE").data.foreach_set(
            "value", np.array([ln.closed for ln in lines], dtype=bool))
        cv.attributes.new("material_index", "INT", "CURVE").data.foreach_set("value", kind)
    for kind in KINDS:
        cv.materials.append(kind_material(kind))
    cv.surface = mesh_obj
    cv["crest_mesh_topology"] = topology
    return cv

def write_feature_object(context, mesh_obj: bpy.types.Object, lines, topology: str) -> bpy.types.Object:
    """Create, or replace the data of, the feature object of ``mesh_obj``."""
    name = f"{mesh_obj.name} Features"
    cv = build_curves(name, lines, mesh_obj, topology)
    ob = find_feature_object(mesh_obj)
    if ob is None:
        ob = bpy.data.objects.new(name, cv)
        ob[ROLE] = True
        coll = mesh_obj.users_collection[0] if mesh_obj.users_collection else context.scene.collection
        coll.objects.link(ob)
        ob.parent = mesh_obj
        ob.matrix_parent_inverse.identity()  # positions are in the mesh's local space
    else:
        old = ob.data
        ob.data = cv
        if old.users == 0:
            bpy.data.hair_curves.remove(old)
    return ob


# ---------------------------------------------------------------- reading
def resolve_objects(context) -> tuple[bpy.types.Object, bpy.types.Object]:
    """(mesh object, feature object) from the active object, which may be either."""
    ob = context.active_object
    if ob is None:
        raise mesh_io.MeshInputError("No active object: select a mesh with feature lines, or its feature object")
    if ob.type == "CURVES" and ob.get(ROLE):
        mesh_obj = ob.data.surface
        if mesh_obj is None or mesh_obj.type != "MESH":
            raise mesh_io.MeshInputError(f"'{ob.name}' is not bound to a mesh any more")
        return mesh_obj, ob
    mesh_io.require_mesh(ob)
    fo = find_feature_object(ob)
    if fo is None:
        raise mesh_io.MeshInputError(f"'{ob.name}' has no feature object: run Extract Feature Lines first")
    return ob, fo


def _attr(cv, name: str, width: int, dtype, key: str, default=None):
    a = cv.attributes.get(name)
    n = len(cv.points)
    if a is None:
        return default
    out = np.empty(n * width, dtype=dtype)
    a.data.foreach_get(key, out)
    return out.reshape(n, width) if width > 1 else out

def point_vectors(cv: bpy.types.Curves, name: str = "position") -> np.ndarray:
    """(n, 3) float64 per-point vectors (positions by default)."""
    return _attr(cv, name, 3, np.float32, "vector").astype(np.float64)

def set_point_vectors(cv: bpy.types.Curves, P: np.ndarray, name: str = "position") -> None:
    """Write (n, 3) per-point vectors (stored as float32) and tag the curves for redraw."""
    cv.attributes[name].data.foreach_set("vector", np.ascontiguousarray(P, dtype=np.float32).ravel())
    cv.update_tag()

def read_feature_points(cv: bpy.types.Curves) -> dict[str, np.ndarray]:
    """position, rest, edges, t and the curve index of every point of a Curves datablock.

    Points without a binding (added in Edit Mode) read as edge (0, 0), which core projects.
    """
    n = len(cv.points)
    pos = _attr(cv, "position", 3, np.float32, "vector").astype(np.float64)
    rest = _attr(cv, "crest_rest", 3, np.float32, "vector", default=pos.astype(np.float32)).astype(np.float64)
    edges = _attr(cv, "crest_edge", 2, np.int32, "value", default=np.zeros((n, 2), np.int32)).astype(np.int64)
    t = _attr(cv, "crest_t", 1, np.float32, "value", default=np.zeros(n, np.float32)).astype(np.float64)
    curve = np.repeat(np.arange(len(cv.curves)), np.diff(curve_offsets(cv)))
    return {"position": pos, "rest": rest, "edges": edges, "t": t, "curve_of_point": curve}

def curve_offsets(cv: bpy.types.Curves) -> np.ndarray:
    """(c + 1,) first point of every curve, then the point count."""
    offs = np.empty(len(cv.curves) + 1, dtype=np.int32)
    cv.curve_offset_data.foreach_get("value", offs)
    return offs

def curve_cyclic(cv: bpy.types.Curves) -> np.ndarray:
    """(c,) bool: closed curves."""
    cyc = np.zeros(len(cv.curves), bool)
    if "cyclic" in cv.attributes:
        cv.attributes["cyclic"].data.foreach_get("value", cyc)
    return cyc


def curve_float(cv, name: str) -> np.ndarray | None:
    a = cv.attributes.get(name)
    if a is None or a.domain != "CURVE":
        return None
    out = np.empty(len(cv.curves), np.float32)
    a.data.foreach_get("value", out)
    return out.astype(np.float64)

def selected_curves(cv) -> np.ndarray:
    """(c,) bool: curves with a selected point (or selected themselves)."""
    sel = cv.attributes.get(".selection")
    nc = len(cv.curves)
    if sel is None:
        return np.zeros(nc, dtype=bool)
    if sel.domain == "CURVE":
        out = np.empty(nc, dtype=bool)
        sel.data.foreach_get("value", out)
        return out
    pts = np.empty(len(cv.points), dtype=bool)
    sel.data.foreach_get("value", pts)
    return np.add.reduceat(pts, curve_offsets(cv)[:-1]) > 0 if len(pts) else np.zeros(nc, dtype=bool)


def feature_lines(cv) -> list[SimpleNamespace]:
    """The feature object's curves as line records (bound points only)."""
    pts = read_feature_points(cv)
    offs, cyc = curve_offsets(cv), curve_cyclic(cv)
    lines = []
    for c in range(len(cv.curves)):  # one record per curve, not per point
        sl = slice(offs[c], offs[c + 1])
        e = pts["edges"][sl]
        ok = e[:, 0] != e[:, 1]
        if ok.sum() >= 2:
            lines.append(SimpleNamespace(points=pts["rest"][sl][ok], edges=e[ok], t=pts["t"][sl][ok],
                                         closed=bool(cyc[c]), index=c, point_index=offs[c] + np.flatnonzero(ok)))
    return lines


def binding_signature(cv: bpy.types.Curves) -> str:
    """A stable hash (crc32, hex) of which mesh edges the curves cross: segmentation depends on
    this only, so a stored segmentation is current while it is unchanged."""
    pts = read_feature_points(cv)
    crc = zlib.crc32(curve_offsets(cv).tobytes())
    crc = zlib.crc32(pts["edges"].astype(np.int64).tobytes(), crc)
    return f"{crc:08x}"

def positions_signature(cv: bpy.types.Curves) -> int:
    """A hash of the point positions (detects real edits among depsgraph updates)."""
    pos = np.empty(len(cv.points) * 3, dtype=np.float32)
    cv.attributes["position"].data.foreach_get("vector", pos)
    return hash(pos.tobytes())


def add_or_mark_curve(cv: bpy.types.Curves, P: np.ndarray | None, c: int | None, kind: str) -> int:
    """Append the drawn points P as a new curve (unbound: projected when used) unless P is None,
    then mark curve ``c`` (the new one) as a ridge or valley; returns its index."""
    if P is not None:
        cv.add_curves([len(P)])
        for name in ("position", "crest_rest"):
            if name in cv.attributes:
                Q = point_vectors(cv, name)
                Q[len(Q) - len(P):] = P
                set_point_vectors(cv, Q, name)
        c = len(cv.curves) - 1
    value = KINDS.index(kind)
    for name, dtype in (("crest_kind", np.int8), ("material_index", np.int32)):
        if name in cv.attributes:
            vals = np.empty(len(cv.curves), dtype)
            cv.attributes[name].data.foreach_get("value", vals)
            vals[c] = value
            cv.attributes[name].data.foreach_set("value", vals)
    cv.update_tag()
    return c
