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
from ..core.errors import FeatureDataError, NoLinesError
from ..core.lines.binding import stack_lines, valid_bindings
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
        if hasattr(cv, "set_types"):  # Blender 4.3+; 4.2 LTS: set_poly_by_operator, once the object exists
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
        cv.attributes.new("crest_crease", "BOOLEAN", "CURVE").data.foreach_set(
            "value", np.array([ln.crease for ln in lines], dtype=bool))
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
    if not hasattr(cv, "set_types") and len(cv.curves):
        set_poly_by_operator(context, ob)
    return ob


def set_poly_by_operator(context, ob: bpy.types.Object) -> None:
    """Blender 4.2 LTS has no ``Curves.set_types`` (and writing the ``curve_type`` attribute by hand
    corrupts memory there): make every curve a poly curve with the Edit Mode operator, whose poll
    needs ``ob`` really active (a context override is not enough); the active object, its mode
    and the selection are restored."""
    vl = context.view_layer
    prev, selected = vl.objects.active, [o for o in context.selected_objects]
    prev_mode = prev.mode if prev is not None else "OBJECT"
    if prev_mode != "OBJECT":
        bpy.ops.object.mode_set(mode="OBJECT")
    for o in selected:
        o.select_set(False)
    vl.objects.active = ob
    ob.select_set(True)
    try:
        bpy.ops.object.mode_set(mode="EDIT")
        bpy.ops.curves.select_all(action="SELECT")
        bpy.ops.curves.curve_type_set(type="POLY")
        bpy.ops.curves.select_all(action="DESELECT")
    finally:
        bpy.ops.object.mode_set(mode="OBJECT")
        ob.select_set(False)
        for o in selected:
            o.select_set(True)
        vl.objects.active = prev
        if prev is not None and prev_mode != "OBJECT":
            bpy.ops.object.mode_set(mode=prev_mode)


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


#: the attributes the feature object's readers accept: name -> (domain, data type, foreach key,
#: width, numpy dtype). Anything else under these names was edited by hand and is refused.
SCHEMA = {
    "position": ("POINT", "FLOAT_VECTOR", "vector", 3, np.float32),
    "crest_rest": ("POINT", "FLOAT_VECTOR", "vector", 3, np.float32),
    "crest_edge": ("POINT", "INT32_2D", "value", 2, np.int32),
    "crest_t": ("POINT", "FLOAT", "value", 1, np.float32),
    "crest_kind": ("CURVE", "INT8", "value", 1, np.int8),
    "crest_smooth_weight": ("CURVE", "FLOAT", "value", 1, np.float32),
    "crest_smooth_lambda": ("CURVE", "FLOAT", "value", 1, np.float32),
    "cyclic": ("CURVE", "BOOLEAN", "value", 1, bool),
    "crest_crease": ("CURVE", "BOOLEAN", "value", 1, bool),
}
REBUILD = "run Extract Feature Lines again to rebuild the feature object"


def _attr(cv, name: str, default=None):
    """One attribute of the schema as numpy ((n, width) or (n,)), or ``default`` when absent."""
    a = cv.attributes.get(name)
    if a is None:
        return default
    domain, data_type, key, width, dtype = SCHEMA[name]
    if a.domain != domain or a.data_type != data_type:
        raise FeatureDataError(f"the feature lines' attribute '{name}' is {a.data_type} on {a.domain}, expected "
                               f"{data_type} on {domain} (edited by hand?); {REBUILD}")
    n = len(cv.points) if domain == "POINT" else len(cv.curves)
    out = np.empty(n * width, dtype=dtype)
    if n:
        a.data.foreach_get(key, out)
    return out.reshape(n, width) if width > 1 else out


def point_vectors(cv: bpy.types.Curves, name: str = "position") -> np.ndarray:
    """(n, 3) float64 per-point vectors (positions by default)."""
    return _attr(cv, name, np.zeros((len(cv.points), 3), np.float32)).astype(np.float64)


def set_point_vectors(cv: bpy.types.Curves, P: np.ndarray, name: str = "position") -> None:
    """Write (n, 3) per-point vectors (stored as float32) and tag the curves for redraw."""
    cv.attributes[name].data.foreach_set("vector", np.ascontiguousarray(P, dtype=np.float32).ravel())
    cv.update_tag()


def _finite_points(cv, P: np.ndarray, what: str) -> None:
    bad = ~np.isfinite(P).all(axis=1)
    if bad.any():
        curves = np.unique(np.searchsorted(curve_offsets(cv), np.flatnonzero(bad), side="right") - 1)
        raise FeatureDataError(f"{int(bad.sum())} feature curve points have NaN or infinite {what} (curves "
                               f"{', '.join(map(str, curves[:5].tolist()))}); delete those points or {REBUILD}")


def read_feature_points(cv: bpy.types.Curves) -> dict[str, np.ndarray]:
    """position, rest, edges, t and the curve index of every point of a Curves datablock.

    Every attribute's type and domain is checked (FeatureDataError with the fix) and positions
    must be finite. Bindings are not trusted here: core validates each against the mesh
    (``core.lines.binding.valid_bindings``) and projects the points whose binding is missing or
    wrong (drawn, subdivided, hand-edited). Absent bindings read as edge (0, 0).
    """
    n = len(cv.points)
    pos = point_vectors(cv)
    _finite_points(cv, pos, "positions")
    rest = _attr(cv, "crest_rest", pos.astype(np.float32)).astype(np.float64)
    _finite_points(cv, rest, "rest positions (crest_rest)")
    edges = _attr(cv, "crest_edge", np.zeros((n, 2), np.int32)).astype(np.int64)
    t = _attr(cv, "crest_t", np.zeros(n, np.float32)).astype(np.float64)
    curve = np.repeat(np.arange(len(cv.curves)), np.diff(curve_offsets(cv)))
    return {"position": pos, "rest": rest, "edges": edges, "t": t, "curve_of_point": curve}


def curve_kinds(cv: bpy.types.Curves) -> np.ndarray:
    """(c,) int: 0 ridge, 1 valley, 2 / 3 hyperbolic; curves without the attribute are ridges."""
    kinds = _attr(cv, "crest_kind", np.zeros(len(cv.curves), np.int8)).astype(np.int64)
    bad = (kinds < 0) | (kinds >= len(KINDS))
    if bad.any():
        raise FeatureDataError(f"{int(bad.sum())} feature curves have an unknown crest_kind (curve "
                               f"{int(np.flatnonzero(bad)[0])}: {int(kinds[bad][0])}; known: 0..{len(KINDS) - 1}); "
                               f"set it to 0 (ridge) or 1 (valley), or {REBUILD}")
    return kinds


def require_points(cv: bpy.types.Curves) -> None:
    """NoLinesError when the feature curves hold no point."""
    if len(cv.points) == 0:
        raise NoLinesError(f"'{cv.name}' holds no feature lines (Extract found none, or every point was deleted); "
                           "extract again with lower Min Strength / Min Length, or draw curves in its Edit Mode")


def curve_offsets(cv: bpy.types.Curves) -> np.ndarray:
    """(c + 1,) first point of every curve, then the point count."""
    if len(cv.curves) == 0:  # an empty Curves has no offsets at all
        return np.zeros(1, dtype=np.int32)
    offs = np.empty(len(cv.curves) + 1, dtype=np.int32)
    cv.curve_offset_data.foreach_get("value", offs)
    return offs


def curve_cyclic(cv: bpy.types.Curves) -> np.ndarray:
    """(c,) bool: closed curves."""
    return _attr(cv, "cyclic", np.zeros(len(cv.curves), bool)).astype(bool)


def curve_flags(cv, name: str) -> np.ndarray | None:
    """(c,) bool curve attribute of the schema (e.g. crest_crease), or None when absent."""
    out = _attr(cv, name)
    return None if out is None else out.astype(bool)


def curve_float(cv, name: str) -> np.ndarray | None:
    """(c,) float64 curve attribute of the schema, or None when absent."""
    out = _attr(cv, name)
    return None if out is None else out.astype(np.float64)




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


def feature_lines(cv, V: np.ndarray, F: np.ndarray) -> list[SimpleNamespace]:
    """The feature object's curves as line records: the points bound to an edge of the mesh
    (V, F) with 0 <= t <= 1 (core.lines.binding.valid_bindings; regions depend on the edges only,
    so a mesh reshaped after extraction keeps its regions)."""
    pts = read_feature_points(cv)
    offs, cyc = curve_offsets(cv), curve_cyclic(cv)
    valid = valid_bindings(V, F, pts["edges"], pts["t"])
    lines = []
    for c in range(len(cv.curves)):  # one record per curve, not per point
        sl = slice(offs[c], offs[c + 1])
        e = pts["edges"][sl]
        ok = valid[sl]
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
