"""Curvature edits of a region bounded by feature lines, on the engine (core.editing):
flatten / scale / invert (Zhou et al. 2011, §3.2), with the conflict report and relaxation."""

from __future__ import annotations

import bpy
from bpy.props import BoolProperty, FloatProperty, IntProperty

import time

import numpy as np

from ..core import CrestlineError
from ..core.editing.regions import edit_region, planarize_enclosing_lines
from ..core.lines.segmentation import segment_by_lines
from ..core.progress import stage
from . import feature_io, mesh_io, region_io, shape_keys
from .background import BackgroundWork, Work
from .common import poll_lines
from .curvature_run import solve_messages


class _RegionEdit(BackgroundWork):
    bl_options = {"REGISTER", "UNDO"}
    op_name = ""
    region: IntProperty(name="Region", default=-1, min=-1, description="Region index; -1: the selected faces'")
    iterations: IntProperty(name="Iterations", default=300, min=1, max=2000)
    soften_conflicts: BoolProperty(
        name="Soften Conflicting Lines", default=False,
        description="Relaxation for a reported conflict: hold the conflicting lines softly instead of pinning them")

    @classmethod
    def poll(cls, context):
        return poll_lines(cls, context)

    def factor_value(self) -> float:
        return 1.0

    def _wanted(self, me, poly_region: np.ndarray, in_edit: bool) -> list[int]:
        """The regions to edit: ``region``, or those under the faces selected in Edit Mode (the
        stored selection of Object Mode is not a choice: new meshes have every face selected)."""
        count = int(poly_region.max()) + 1 if len(poly_region) else 0
        if self.region >= 0:
            if self.region >= count:
                raise CrestlineError(f"region {self.region} does not exist: the mesh has {count} regions "
                                     f"(0..{count - 1})")
            return [self.region]
        if not in_edit:
            raise CrestlineError("choose the region: select its faces in Edit Mode, or pick it in the sidebar's "
                                 "region list (or give region=k from a script)")
        sel = np.empty(len(me.polygons), bool)
        me.polygons.foreach_get("select", sel)
        if not sel.any():
            raise CrestlineError("select faces of the region(s) in Edit Mode, or give region")
        wanted = np.unique(poly_region[sel & (poly_region >= 0)]).tolist()
        if not wanted:
            raise CrestlineError("the selected faces belong to no region (degenerate faces): select others")
        return wanted

    def plan(self, context) -> Work:
        t0 = time.perf_counter()
        in_edit = context.active_object is not None and context.active_object.mode == "EDIT"
        mesh_obj, fo = feature_io.resolve_objects(context)  # flushes a mesh Edit Mode, selection included
        me = mesh_obj.data
        V, Ft, _, polys, tri_src = mesh_io.read_bound_mesh(mesh_obj, fo, with_polygons=True)
        flines = feature_io.feature_lines(fo.data, V, Ft)
        poly_region, fresh = region_io.regions_for(mesh_obj, fo, lambda: segment_by_lines(V, polys, flines)[1])
        wanted = self._wanted(me, poly_region, in_edit)
        X0 = shape_keys.current_shape(mesh_obj)
        P0 = feature_io.point_vectors(fo.data)
        op, s, iterations, soften = self.op_name, self.factor_value(), self.iterations, self.soften_conflicts
        planarize = op == "flatten" and self.planarize
        label = self.bl_label
        tri_region = poly_region[tri_src]
        line_vertices = [np.unique(ln.edges) for ln in flines]

        def compute():
            X, P, planarized = X0, None, ""
            if planarize:
                with stage(0.0, 0.2):
                    X, new, offset = planarize_enclosing_lines(X, Ft, tri_region, wanted, flines)
                if new:  # the curves move with the border, written once the edit has succeeded
                    P = P0.copy()
                    for i, (m, Q) in new.items():
                        P[flines[i].point_index[m]] = Q
                    planarized = (f"; planarized the border ({sum(int(m.sum()) for m, _ in new.values())} line points, "
                                  f"up to {offset:.2f} h off their plane) and deformed the mesh to follow")
            with stage(0.2 if planarize else 0.0, 1.0):
                res = edit_region(X, Ft, tri_region, wanted, op, s=s, max_iterations=iterations, lines=line_vertices)
                if soften and res.diagnostics.get("conflicts"):
                    res = edit_region(X, Ft, tri_region, wanted, op, s=s, max_iterations=iterations,
                                      lines=line_vertices, soften=res.diagnostics["relaxation"]["soften"])
            return res, P, planarized

        def finish(out):
            res, P, planarized = out
            shape_keys.write_shape_key(mesh_obj, shape_keys.EDIT_KEY, res.X)
            if P is not None:
                feature_io.set_point_vectors(fo.data, P)
            if fresh:  # the labels used, so the panel and Select Feature Region agree with this edit
                region_io.write_regions(mesh_obj, fo, poly_region)
            msgs = solve_messages(mesh_obj, res, t0, f"{label} (regions {wanted}){planarized}")
            conflicts = res.diagnostics.get("conflicts") or []
            if conflicts:
                names = ", ".join(f"curve {flines[i].index} (pin force {f:.2g})" for i, f in conflicts)
                msgs.append(("WARNING", f"Conflict: the pinned feature line(s) {names} cannot hold while the region "
                                        "meets its curvature targets; enable 'Soften Conflicting Lines' (redo panel) "
                                        "to relax them, or turn on 'Planarize Lines First'"))
            return msgs

        return Work(compute, finish, size=len(V), what=f"{label.lower()} of '{mesh_obj.name}'", target=mesh_obj)

class MESH_OT_crestline_region_flatten(_RegionEdit, bpy.types.Operator):
    """Flatten a region bounded by feature lines (target curvatures 0)"""

    bl_idname = "mesh.crestline_region_flatten"
    bl_label = "Flatten Region"
    op_name = "flatten"
    planarize: BoolProperty(
        name="Planarize Lines First", default=True,
        description="Project the enclosing lines onto their common best-fit plane and deform the mesh to follow "
                    "before flattening (Zhou et al. 3.2); off: flatten against the lines as they are")

class MESH_OT_crestline_region_scale(_RegionEdit, bpy.types.Operator):
    """Scale the curvature of a region bounded by feature lines"""

    bl_idname = "mesh.crestline_region_scale"
    bl_label = "Scale Region Curvature"
    op_name = "scale"
    factor: FloatProperty(name="Factor", default=0.5, soft_min=-3.0, soft_max=3.0, description="s != 0")

    def factor_value(self):
        return self.factor

class MESH_OT_crestline_region_invert(_RegionEdit, bpy.types.Operator):
    """Turn a convex region concave or back (k' = -k)"""

    bl_idname = "mesh.crestline_region_invert"
    bl_label = "Invert Region (Convex/Concave)"
    op_name = "invert"

REGION_OPS = (MESH_OT_crestline_region_flatten, MESH_OT_crestline_region_scale, MESH_OT_crestline_region_invert)
classes = REGION_OPS
