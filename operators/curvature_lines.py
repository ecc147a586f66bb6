"""Curvature edits along one feature line, on the engine (core.editing): sharpen / blur /
erase a line (Zhou et al. 2011, §3.1) and add a ridge or valley along a drawn curve.

Every result goes into the "Crestline" shape key and starts from its current state (or the base
mesh), so deform -> restore -> sharpen compose; the Basis is never touched.
"""

from __future__ import annotations

import bpy
from bpy.props import EnumProperty, FloatProperty, IntProperty

import time

import numpy as np

from ..core.editing.lines import add_feature, edit_feature
from ..core.mesh import chain_edges
from ..core.progress import stage
from . import feature_io, shape_keys
from .background import BackgroundWork, Work
from .common import poll_lines
from .curvature_run import KIND_NAMES, line_choice, read_bound, solve_messages


class _LineEdit(BackgroundWork):
    bl_options = {"REGISTER", "UNDO"}
    op_name = ""
    curve_index: IntProperty(name="Curve", default=-1, min=-1, description="Curve to edit; -1: the selected ones")
    width: FloatProperty(name="Band Width", default=0.0, min=0.0, soft_max=20.0,
                         description="Band around the line in mean edge lengths (0: the default of the edit)")
    iterations: IntProperty(name="Iterations", default=300, min=1, max=2000)

    @classmethod
    def poll(cls, context):
        return poll_lines(cls, context)

    def extra(self) -> dict:
        return {}

    def plan(self, context) -> Work:
        t0 = time.perf_counter()
        mesh_obj, fo, V, F = read_bound(context)
        feature_io.require_points(fo.data)
        X0 = shape_keys.current_shape(mesh_obj)
        kinds = feature_io.curve_kinds(fo.data)
        pts = feature_io.read_feature_points(fo.data)
        chosen = line_choice(fo, self.curve_index)
        op, width, iterations, extra = self.op_name, self.width or None, self.iterations, self.extra()
        label = self.bl_label

        def compute():
            X, res = X0, None
            for i, c in enumerate(chosen):  # one solve per chosen line
                P = pts["position"][pts["curve_of_point"] == c]
                with stage(i / len(chosen), (i + 1) / len(chosen)):
                    res = edit_feature(X, F, P, KIND_NAMES[int(kinds[c])], op, width=width,
                                       max_iterations=iterations, **extra)
                X = res.X
            return res

        def finish(res):
            shape_keys.write_shape_key(mesh_obj, shape_keys.EDIT_KEY, res.X)
            return solve_messages(mesh_obj, res, t0, label)

        return Work(compute, finish, size=len(V), what=f"{label.lower()} of '{mesh_obj.name}'", target=mesh_obj)

class MESH_OT_crestline_sharpen(_LineEdit, bpy.types.Operator):
    """Sharpen the selected ridge (kmax x s) or valley (kmin x s) with a smooth band"""

    bl_idname = "mesh.crestline_sharpen"
    bl_label = "Sharpen Feature Line"
    op_name = "sharpen"
    factor: FloatProperty(name="Factor", default=2.0, min=1.0, soft_max=5.0, description="s > 1")

    def extra(self):
        return {"s": self.factor}

class MESH_OT_crestline_blur(_LineEdit, bpy.types.Operator):
    """Blur the selected feature line: Laplacian smoothing of the curvature in its band"""

    bl_idname = "mesh.crestline_blur"
    bl_label = "Blur Feature Line"
    op_name = "blur"

class MESH_OT_crestline_erase(_LineEdit, bpy.types.Operator):
    """Erase the selected feature line: its band's curvature interpolated from the band border"""

    bl_idname = "mesh.crestline_erase"
    bl_label = "Erase Feature Line"
    op_name = "erase"

class MESH_OT_crestline_add_feature(BackgroundWork, bpy.types.Operator):
    """Make a ridge or valley along a drawn curve: a selected edge path (mesh Edit Mode), another
    selected Curves object (drawn on the surface) or selected curves of the feature object; the
    line joins the feature object"""

    bl_idname = "mesh.crestline_add_feature"
    bl_label = "Add Feature Line"
    bl_options = {"REGISTER", "UNDO"}
    kind: EnumProperty(name="Kind", default="ridge", items=[("ridge", "Ridge", ""), ("valley", "Valley", "")])
    factor: FloatProperty(name="Factor", default=2.0, min=1.0, soft_max=5.0,
                          description="Strength: curvature across the curve multiplied by about this much")
    width: FloatProperty(name="Band Width", default=3.0, min=0.5, soft_max=20.0, description="In mean edge lengths")
    iterations: IntProperty(name="Iterations", default=300, min=1, max=2000)
    curve_index: IntProperty(name="Curve", default=-1, min=-1,
                             description="Curve of the feature object; -1: selected curves or another Curves object")

    @classmethod
    def poll(cls, context):
        return poll_lines(cls, context)

    def _drawn(self, context, mesh_obj, fo):
        """(points in mesh space (q, 3), curve index in the feature object or None): a selected
        edge path of the mesh in Edit Mode, another selected Curves object, or a feature curve."""
        if self.curve_index < 0 and mesh_obj.mode == "EDIT":
            me = mesh_obj.data
            sel = np.zeros(len(me.edges), bool)
            me.edges.foreach_get("select", sel)
            if sel.any():
                E = np.empty(len(me.edges) * 2, np.int32)
                me.edges.foreach_get("vertices", E)
                order, _ = chain_edges(E.reshape(-1, 2)[sel])
                return shape_keys.current_shape(mesh_obj)[order], None
        others = [o for o in context.selected_objects if o.type == "CURVES" and o != fo]
        if self.curve_index < 0 and others:
            src = others[0]
            P = feature_io.point_vectors(src.data)
            M = np.array(mesh_obj.matrix_world.inverted() @ src.matrix_world)
            return P @ M[:3, :3].T + M[:3, 3], None
        (c,) = line_choice(fo, self.curve_index)[:1]
        pts = feature_io.read_feature_points(fo.data)
        return pts["position"][pts["curve_of_point"] == c], c

    def plan(self, context) -> Work:
        t0 = time.perf_counter()
        mesh_obj, fo, V, F = read_bound(context)
        P, c = self._drawn(context, mesh_obj, fo)
        X0 = shape_keys.current_shape(mesh_obj)
        kind, factor, width, iterations = self.kind, self.factor, self.width, self.iterations

        def compute():
            return add_feature(X0, F, P, kind, s=factor, width=width, max_iterations=iterations)

        def finish(res):
            shape_keys.write_shape_key(mesh_obj, shape_keys.EDIT_KEY, res.X)
            ci = feature_io.add_or_mark_curve(fo.data, P if c is None else None, c, kind)
            return solve_messages(mesh_obj, res, t0, f"Add {kind} (curve {ci})")

        return Work(compute, finish, size=len(V), what=f"adding a {kind} to '{mesh_obj.name}'", target=mesh_obj)


LINE_OPS = (MESH_OT_crestline_sharpen, MESH_OT_crestline_blur, MESH_OT_crestline_erase)
classes = (*LINE_OPS, MESH_OT_crestline_add_feature)
