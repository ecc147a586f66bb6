"""The feature object: a Curves object holding the lines, bound to its mesh.

Data contract (README "Feature object"): point ``crest_edge`` (INT32_2D), ``crest_t`` (FLOAT),
``crest_rest`` (FLOAT_VECTOR); curve ``crest_kind`` (INT8), ``crest_strength``,
``crest_sharpness`` (FLOAT), ``cyclic``; ``material_index`` = kind, for the colours.
Custom properties on the Curves data: ``crest_mesh_topology`` (see mesh_io.topology_key).
"""

from __future__ import annotations

import bpy

import numpy as np

from ..core import KINDS
from ..core.binding import stack_lines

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
