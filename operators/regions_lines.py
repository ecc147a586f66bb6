"""Segmentation by feature lines (mesh.crestline_segment, mesh.crestline_select_region) and line
adjustments of feature curves (curves.crestline_straighten / _planarize / _circularize /
_smooth_line), each optionally followed by the deformation."""

from __future__ import annotations

import bpy
from bpy.props import BoolProperty, FloatProperty, IntProperty

from types import SimpleNamespace

import numpy as np

from ..core import CrestlineError, line_adjust
from ..core.segmentation import segment_by_lines
from . import curves_io, deform, mesh_io
from .feature_object import find_feature_object
from .smooth import selected_curves

REGION_ATTR = "crest_region"
REGION_KEY = "crest_region_lines"  # mesh property: the lines' binding signature the regions came from


def write_regions(mesh_obj, fo, poly_region: np.ndarray) -> None:
    """Store the face regions (INT face attribute) with the signature of the lines they come from."""
    me = mesh_obj.data
    with mesh_io.outside_edit_mode(mesh_obj):
        a = me.attributes.get(REGION_ATTR)
        if a is not None and (a.domain != "FACE" or a.data_type != "INT"):
            me.attributes.remove(a)
            a = None
        if a is None:
            a = me.attributes.new(REGION_ATTR, "INT", "FACE")
        a.data.foreach_set("value", poly_region.astype(np.int32))
        me[REGION_KEY] = curves_io.binding_signature(fo.data)
        me.update()


def regions_current(mesh_obj, fo) -> bool:
    """The stored regions were computed from the feature object's current lines."""
    me = mesh_obj.data
    return REGION_ATTR in me.attributes and me.get(REGION_KEY) == curves_io.binding_signature(fo.data)


def feature_lines(cv) -> list[SimpleNamespace]:
    """The feature object's curves as line records (bound points only)."""
    pts = curves_io.read_feature_points(cv)
    offs, cyc = curves_io.curve_offsets(cv), curves_io.curve_cyclic(cv)
    lines = []
    for c in range(len(cv.curves)):  # one record per curve, not per point
        sl = slice(offs[c], offs[c + 1])
        e = pts["edges"][sl]
        ok = e[:, 0] != e[:, 1]
        if ok.sum() >= 2:
            lines.append(SimpleNamespace(points=pts["rest"][sl][ok], edges=e[ok], t=pts["t"][sl][ok],
                                         closed=bool(cyc[c]), index=c, point_index=offs[c] + np.flatnonzero(ok)))
    return lines


class MESH_OT_crestline_segment(bpy.types.Operator):
    """Split the mesh's faces into regions bounded by its feature lines (face attribute crest_region)"""

    bl_idname = "mesh.crestline_segment"
    bl_label = "Segment by Feature Lines"
    bl_options = {"REGISTER", "UNDO"}

    gap: FloatProperty(name="Close Gaps", default=2.0, min=0.0, soft_max=10.0,
                       description="Join open line ends to lines within this many mean edge lengths")
    min_faces: IntProperty(name="Minimum Region", default=10, min=1, soft_max=200,
                           description="Smaller regions (slivers where lines cross) join a neighbour")

    @classmethod
    def poll(cls, context):
        return context.active_object is not None

    def execute(self, context):
        try:
            mesh_obj, fo = deform.resolve_objects(context)
            V, _, _, polys, _ = mesh_io.read_bound_mesh(mesh_obj, fo, with_polygons=True)
            _, poly_region = segment_by_lines(V, polys, feature_lines(fo.data), gap=self.gap,
                                              min_faces=self.min_faces)
        except (mesh_io.MeshInputError, CrestlineError) as ex:
            self.report({"ERROR"}, str(ex))
            return {"CANCELLED"}
        write_regions(mesh_obj, fo, poly_region)
        n = int(poly_region.max()) + 1 if len(poly_region) else 0
        self.report({"INFO"}, f"{mesh_obj.name}: {n} regions")
        return {"FINISHED"}


class MESH_OT_crestline_select_region(bpy.types.Operator):
    """Select the whole region(s) under the selected faces (or the region given by index)"""

    bl_idname = "mesh.crestline_select_region"
    bl_label = "Select Feature Region"
    bl_options = {"REGISTER", "UNDO"}

    region: IntProperty(name="Region", default=-1, min=-1, description="Region index; -1: the selected faces'")

    @classmethod
    def poll(cls, context):
        ob = context.active_object
        return ob is not None and ob.type == "MESH"

    def _chosen_faces(self, ob) -> tuple[np.ndarray, np.ndarray]:
        """(faces to select (m,) bool, region indices); segments first when the regions are
        missing or older than the lines. Object Mode."""
        me = ob.data
        fo = find_feature_object(ob)
        if fo is not None and not regions_current(ob, fo):  # no regions yet, or the lines changed
            V, _, _, polys, _ = mesh_io.read_bound_mesh(ob, fo, with_polygons=True)
            write_regions(ob, fo, segment_by_lines(V, polys, feature_lines(fo.data))[1])
            self.report({"INFO"}, "Regions recomputed from the current feature lines")
        a = me.attributes.get(REGION_ATTR)
        if a is None:
            raise CrestlineError("The mesh has no regions yet: run Segment by Feature Lines first")
        reg = np.empty(len(me.polygons), np.int32)
        a.data.foreach_get("value", reg)
        sel = np.empty(len(me.polygons), bool)
        me.polygons.foreach_get("select", sel)
        if self.region < 0 and not sel.any():
            raise CrestlineError("Select at least one face inside the region(s) first")
        wanted = np.unique(reg[sel]) if self.region < 0 else np.array([self.region])
        return np.isin(reg, wanted), wanted

    def execute(self, context):
        ob = context.active_object
        was_edit = ob.mode == "EDIT"
        me = ob.data
        with mesh_io.outside_edit_mode(ob):
            try:
                new, wanted = self._chosen_faces(ob)
            except (mesh_io.MeshInputError, CrestlineError) as ex:
                self.report({"ERROR"}, str(ex))
                return {"CANCELLED"}
            me.polygons.foreach_set("select", new)
            lv, tot = mesh_io.read_polygons(me)
            vsel = np.zeros(len(me.vertices), bool)
            vsel[lv[np.repeat(new, tot)]] = True
            me.vertices.foreach_set("select", vsel)
            me.update()
        # edges.foreach_set("select") crashes bpy 5.0.1: set the faces in Edit Mode, in face
        # select mode (regions are sets of faces), and let Blender flush edges and vertices
        if not was_edit:
            bpy.ops.object.mode_set(mode="EDIT")
        context.tool_settings.mesh_select_mode = (False, False, True)
        import bmesh

        bm = bmesh.from_edit_mesh(me)
        bm.faces.ensure_lookup_table()
        for f in bm.faces:  # BMesh has no bulk selection setter
            f.select_set(bool(new[f.index]))
        bm.select_flush_mode()
        bmesh.update_edit_mesh(me)
        if not was_edit:
            bpy.ops.object.mode_set(mode="OBJECT")
        self.report({"INFO"}, f"{int(new.sum())} faces in regions {', '.join(map(str, wanted.tolist()))}")
        return {"FINISHED"}


def _adjust_operator(name: str, label: str, fn, doc: str):
    class _Op(bpy.types.Operator):
        __doc__ = doc
        bl_idname = f"curves.crestline_{name}"
        bl_label = label
        bl_options = {"REGISTER", "UNDO"}

        curve_index: IntProperty(name="Curve", default=-1, min=-1,
                                 description="Curve to adjust; -1: the selected curves")
        deform_after: BoolProperty(name="Deform", default=True,
                                   description="Deform the mesh to follow (settings of the Deform panel)")
        restore_after: BoolProperty(
            name="Restore Curvature", default=False,
            description="After the deformation, restore the original curvature around the lines (Zhou et al. Fig. 1: "
                        "no new spurious features)")

        @classmethod
        def poll(cls, context):
            ob = context.active_object
            return ob is not None and ob.type == "CURVES"

        def execute(self, context):
            ob = context.active_object
            cv = ob.data
            sel = selected_curves(cv) if self.curve_index < 0 else np.isin(np.arange(len(cv.curves)),
                                                                           [self.curve_index])
            if not sel.any():
                self.report({"ERROR"}, "Select a curve (any of its points) or give curve_index")
                return {"CANCELLED"}
            P = curves_io.point_vectors(cv)
            offs, cyc = curves_io.curve_offsets(cv), curves_io.curve_cyclic(cv)
            try:
                for c in np.nonzero(sel)[0]:  # one iteration per selected curve
                    sl = slice(offs[c], offs[c + 1])
                    P[sl] = fn(P[sl], bool(cyc[c]))
            except CrestlineError as ex:
                self.report({"ERROR"}, str(ex))
                return {"CANCELLED"}
            curves_io.set_point_vectors(cv, P)
            msg = f"{label}: {int(sel.sum())} curve(s)"
            if self.deform_after and ob.get("crestline_features"):
                s = context.scene.crestline
                try:
                    res = deform.run(context, cv.surface, ob, {k: getattr(s, k) for k in deform.OPTION_NAMES})
                except (CrestlineError, mesh_io.MeshInputError) as ex:
                    self.report({"ERROR"}, f"{msg}; the deformation failed: {ex}")
                    return {"CANCELLED"}
                msg += f", mesh deformed (max handle error {res.handle_error:.1e})"
                if self.restore_after:
                    try:
                        from .curvature_edit import restore_key  # it imports this module

                        V, F, _ = mesh_io.read_bound_mesh(cv.surface, ob)
                        r = restore_key(cv.surface, ob, V, F)
                    except (CrestlineError, mesh_io.MeshInputError) as ex:
                        self.report({"ERROR"}, f"{msg}; Restore Curvature failed: {ex}")
                        return {"CANCELLED"}
                    state = "converged" if r.converged else r.message
                    msg += f", curvature restored ({state}, {r.iterations} iterations)"
            self.report({"INFO"}, msg)
            return {"FINISHED"}

    _Op.__name__ = f"CURVES_OT_crestline_{name}"
    return _Op


CURVES_OT_crestline_straighten = _adjust_operator(
    "straighten", "Straighten Line", lambda P, closed: line_adjust.straighten(P, closed=closed),
    "Move the points of the selected feature curves onto the segment between their ends")
CURVES_OT_crestline_planarize = _adjust_operator(
    "planarize", "Planarize Line", lambda P, closed: line_adjust.planarize(P),
    "Project the points of the selected feature curves onto their best-fit plane")
CURVES_OT_crestline_circularize = _adjust_operator(
    "circularize", "Circularize Line", lambda P, closed: line_adjust.circularize(P),
    "Move the points of the selected feature curves onto their best-fit circle")
CURVES_OT_crestline_smooth_line = _adjust_operator(
    "smooth_line", "Smooth Line", lambda P, closed: line_adjust.smooth_line(P, closed=closed),
    "Smooth the selected feature curves along themselves (ends of open curves fixed)")

ADJUSTMENTS = (CURVES_OT_crestline_straighten, CURVES_OT_crestline_planarize, CURVES_OT_crestline_circularize,
               CURVES_OT_crestline_smooth_line)
classes = (MESH_OT_crestline_segment, MESH_OT_crestline_select_region, *ADJUSTMENTS)
