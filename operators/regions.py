"""Regions bounded by feature lines: mesh.crestline_segment (face attribute crest_region) and
mesh.crestline_select_region."""

from __future__ import annotations

import bpy
from bpy.props import FloatProperty, IntProperty

import numpy as np

from ..core import CrestlineError
from ..core.lines.segmentation import segment_by_lines
from . import feature_io, mesh_io, region_io
from .common import poll_lines, poll_mesh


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
        return poll_lines(cls, context)

    def execute(self, context):
        try:
            mesh_obj, fo = feature_io.resolve_objects(context)
            V, Ft, _, polys, _ = mesh_io.read_bound_mesh(mesh_obj, fo, with_polygons=True)
            _, poly_region = segment_by_lines(V, polys, feature_io.feature_lines(fo.data, V, Ft), gap=self.gap,
                                              min_faces=self.min_faces)
        except (mesh_io.MeshInputError, CrestlineError) as ex:
            self.report({"ERROR"}, str(ex))
            return {"CANCELLED"}
        region_io.write_regions(mesh_obj, fo, poly_region)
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
        return poll_mesh(cls, context)

    def _chosen_faces(self, ob) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """(faces to select (m,) bool, region indices, fresh regions to store or None). Segments
        when the regions are missing or older than the lines; writes nothing. Object Mode."""
        me = ob.data
        fo = feature_io.find_feature_object(ob)
        if fo is None:
            reg, fresh = region_io.read_regions(ob), None
            if reg is None:
                raise CrestlineError("The mesh has no regions yet: run Segment by Feature Lines first")
        else:
            def segment():  # no regions yet, or the lines changed since
                V, Ft, _, polys, _ = mesh_io.read_bound_mesh(ob, fo, with_polygons=True)
                return segment_by_lines(V, polys, feature_io.feature_lines(fo.data, V, Ft))[1]

            reg, made = region_io.regions_for(ob, fo, segment)
            fresh = reg if made else None
        count = int(reg.max()) + 1 if len(reg) else 0
        if self.region >= count:
            raise CrestlineError(f"region {self.region} does not exist: the mesh has {count} regions "
                                 f"(0..{count - 1}); the selection is unchanged")
        sel = np.empty(len(me.polygons), bool)
        me.polygons.foreach_get("select", sel)
        if self.region < 0 and not sel.any():
            raise CrestlineError("Select at least one face inside the region(s) first")
        wanted = np.unique(reg[sel & (reg >= 0)]) if self.region < 0 else np.array([self.region])
        return np.isin(reg, wanted), wanted, fresh

    def execute(self, context):
        ob = context.active_object
        was_edit = ob.mode == "EDIT"
        me = ob.data
        with mesh_io.outside_edit_mode(ob):
            try:
                new, wanted, fresh = self._chosen_faces(ob)
            except (mesh_io.MeshInputError, CrestlineError) as ex:
                self.report({"ERROR"}, str(ex))
                return {"CANCELLED"}
            if fresh is not None:
                region_io.write_regions(ob, feature_io.find_feature_object(ob), fresh)
                self.report({"INFO"}, "Regions recomputed from the current feature lines")
            me.polygons.foreach_set("select", new)
            lv, tot = mesh_io.read_polygons(me)
            vsel = np.zeros(len(me.vertices), bool)
            vsel[lv[np.repeat(new, tot)]] = True
            me.vertices.foreach_set("select", vsel)
            me.update()
        # edges.foreach_set("select") crashes bpy 5.0.1: set the faces in Edit Mode, in face
        # select mode (regions are sets of faces), let Blender flush edges and vertices, then
        # give the user's select mode back (in vertex mode the region is its vertex set)
        if not was_edit:
            bpy.ops.object.mode_set(mode="EDIT")
        ts = context.tool_settings
        mode = tuple(ts.mesh_select_mode)
        ts.mesh_select_mode = (False, False, True)
        import bmesh

        bm = bmesh.from_edit_mesh(me)
        bm.faces.ensure_lookup_table()
        for f in bm.faces:  # BMesh has no bulk selection setter
            f.select_set(bool(new[f.index]))
        bm.select_flush_mode()
        bmesh.update_edit_mesh(me)
        if mode != (False, False, True):  # the select-mode operator converts the selection as the UI does
            kinds = [k for k, on in zip(("VERT", "EDGE", "FACE"), mode, strict=True) if on]
            bpy.ops.mesh.select_mode(use_extend=False, type=kinds[0])
            for k in kinds[1:]:
                bpy.ops.mesh.select_mode(use_extend=True, type=k)
        if not was_edit:
            bpy.ops.object.mode_set(mode="OBJECT")
        self.report({"INFO"}, f"{int(new.sum())} faces in regions {', '.join(map(str, wanted.tolist()))}")
        return {"FINISHED"}


class MESH_OT_crestline_pick_region(bpy.types.Operator):
    """Pick this region for the region edits run from Object Mode (click again to unpick)"""

    bl_idname = "mesh.crestline_pick_region"
    bl_label = "Pick Feature Region"
    bl_options = {"REGISTER", "UNDO", "INTERNAL"}

    region: IntProperty(name="Region", default=-1, min=-1, description="Region index; -1: none")

    @classmethod
    def poll(cls, context):
        return poll_mesh(cls, context)

    def execute(self, context):
        ob = context.active_object
        ob.crestline_region = -1 if ob.crestline_region == self.region else self.region
        picked = ob.crestline_region
        self.report({"INFO"}, f"Region {picked} picked for the region edits" if picked >= 0 else "No region picked")
        return {"FINISHED"}


def region_target(obj) -> tuple[int, str]:
    """(``region`` for the region edits, what they will act on) for the sidebar's buttons: in
    Edit Mode the selected faces' regions, in Object Mode the region picked in the list."""
    if obj is not None and obj.type == "CURVES" and obj.parent is not None and obj.parent.type == "MESH":
        obj = obj.parent  # the feature object is active: its mesh's regions
    if obj is None or obj.type != "MESH":
        return -1, "Regions: select a mesh"
    if obj.mode == "EDIT":
        return -1, "Regions under the selected faces"
    picked = getattr(obj, "crestline_region", -1)
    if picked >= 0:
        return picked, f"Region {picked} (picked in the list)"
    return -1, "Regions: pick one in the list, or select faces in Edit Mode"


classes = (MESH_OT_crestline_segment, MESH_OT_crestline_select_region, MESH_OT_crestline_pick_region)
