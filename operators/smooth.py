"""mesh.crestline_smooth: smooth the mesh while its feature lines hold (shape key
"Crestline Smooth"), and curves.crestline_set_smooth_weights for per-line weights."""

from __future__ import annotations

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty

import math
import time

import numpy as np

from ..core import CrestlineError
from ..core.deform.constraints import constraints_from_curves
from ..core.smoothing import PAPER_PRESET, smooth_keeping_lines
from . import feature_io, mesh_io, shape_keys
from .background import BackgroundWork, Work
from .common import SceneDefaults, poll_curves, with_props

WEIGHT_ATTR, LAMBDA_ATTR = "crest_smooth_weight", "crest_smooth_lambda"
METHOD_ITEMS = [
    ("auto", "Auto", "Feature-Preserving on meshes of smooth patches meeting at sharp creases (CAD parts), "
                     "Plain Laplacian on meshes that bend everywhere (organic shapes, scans), where it is "
                     "closer to the true surface, with as many solves as cross-validation picks (a clean "
                     "mesh is barely touched); the report says which ran"),
    ("bilateral", "Feature-Preserving", "Bilateral filtering of the face normals that never averages across a "
                                        "feature line or a crease, then the vertices follow (Zheng et al. 2011)"),
    ("ridge", "Keep Feature Lines", "Laplacian smoothing with the feature lines as soft constraints (Hu et al.)"),
    ("laplacian", "Plain Laplacian", "Baseline: the same smoothing without the line constraints"),
    ("normal_shrink", "Normal Shrink", "Baseline: move every vertex along its normal"),
    ("normal_shrink_fixed", "Normal Shrink, Lines Fixed", "Baseline: normal shrink with line vertices held"),
]


SMOOTH_PROPS = dict(
    smooth_method=EnumProperty(name="Method", items=METHOD_ITEMS, default="auto"),
    smooth_feature_angle=FloatProperty(
        name="Feature Angle", default=20.0, min=1.0, max=90.0,
        description="Feature-Preserving: faces whose normals differ by more than about this angle (degrees) do "
                    "not smooth into each other, so creases stay sharp; raise it to smooth more"),
    smooth_filter_iterations=IntProperty(name="Filter Iterations", default=40, min=1, max=500,
                                         description="Feature-Preserving: normal filtering steps"),
    smooth_omega=FloatProperty(name="Line Weight", default=1.0, min=0.0, soft_max=10.0,
                               description="Weight of the feature-line constraints (omega)"),
    smooth_lambda=FloatProperty(name="Detail", default=0.0, min=0.0, max=1.0,
                                description="Detail kept (lambda): 0 smooths fully, 1 keeps the input"),
    smooth_epsilon=FloatProperty(name="Shape Keeping", default=1.0, min=0.0, soft_max=10.0,
                                 description="Weak pull of every vertex to its position (keeps the shape "
                                             "between lines; 0 = the paper's system)"),
    smooth_iterations=IntProperty(name="Iterations", default=10, min=1, max=200,
                                  description="Solves, each from the previous result (Auto picks its own "
                                              "count for the Plain Laplacian)"),
    smooth_lines=EnumProperty(name="Lines", default="all", items=[
        ("all", "All Lines", "Every curve of the feature object constrains"),
        ("selected", "Selected Lines", "Only the selected curves of the feature object constrain")]),
    paper_preset=BoolProperty(name="Paper Preset", default=False,
                              description="Keep Feature Lines only: Hu et al.'s values, line weight 0.9, "
                                          "detail 0, no shape keeping, one solve"),
)
smooth_props = with_props(SMOOTH_PROPS)
OPTION_NAMES = tuple(SMOOTH_PROPS)


@smooth_props
class MESH_OT_crestline_smooth(BackgroundWork, SceneDefaults, bpy.types.Operator):
    """Smooth the mesh while keeping its feature lines (result in shape key "Crestline Smooth")"""

    bl_idname = "mesh.crestline_smooth"
    bl_label = "Smooth Keeping Features"
    bl_options = {"REGISTER", "UNDO"}
    option_names = OPTION_NAMES

    def plan(self, context) -> Work:
        t0 = time.perf_counter()
        mesh_obj, fo = feature_io.resolve_objects(context)
        V, F, _ = mesh_io.read_bound_mesh(mesh_obj, fo)
        pts = feature_io.read_feature_points(fo.data)
        cur = pts["curve_of_point"]
        use = np.ones(len(fo.data.curves), dtype=bool)
        if self.smooth_lines == "selected":
            use = feature_io.selected_curves(fo.data)
            if not use.any():
                raise CrestlineError("no curve of the feature object is selected (Lines: Selected)")
        keep = use[cur]
        opts = dict(omega=self.smooth_omega, lam=self.smooth_lambda, epsilon=self.smooth_epsilon,
                    iterations=self.smooth_iterations, filter_iterations=self.smooth_filter_iterations,
                    sigma_r=2.0 * math.sin(math.radians(self.smooth_feature_angle) / 2.0))
        if self.paper_preset:
            if self.smooth_method != "ridge":
                raise CrestlineError("the Paper Preset is Hu et al.'s setting of Keep Feature Lines: choose that "
                                     "method, or turn the preset off")
            opts.update(PAPER_PRESET)
        # per-line weights (NaN where unset)
        method = self.smooth_method
        opts.update(method=method, line_omega=feature_io.curve_float(fo.data, WEIGHT_ATTR),
                    line_lambda=feature_io.curve_float(fo.data, LAMBDA_ATTR),
                    barrier_lines=feature_io.curve_flags(fo.data, "crest_crease"))

        def compute():
            h = float(np.mean(np.linalg.norm(V[F[:, 0]] - V[F[:, 1]], axis=1)))
            cc = constraints_from_curves(V, F, pts["position"][keep], pts["position"][keep], pts["edges"][keep],
                                         pts["t"][keep], cur[keep], h=h)
            return smooth_keeping_lines(V, F, idx=cc.idx, w=cc.w, point_line=cur[keep], **opts)

        def finish(res):
            shape_keys.write_shape_key(mesh_obj, shape_keys.SMOOTH_KEY, res.X)
            chosen = {"bilateral": "Feature-Preserving", "laplacian": "Plain Laplacian"}.get(res.method, res.method)
            how = f"{chosen}{' (Auto)' if method == 'auto' else ''}"
            if method == "auto" and res.method == "laplacian":
                how += f", {res.iterations} solves by cross-validation"
                if res.filter_folded:
                    how += f"; the feature-preserving filter folded {res.filter_folded} thin triangles"
            return [("INFO", f"{mesh_obj.name}: smoothed ({how}) with {int(keep.sum())} line points, "
                             f"{res.iterations} steps in {time.perf_counter() - t0:.2f} s ({res.backend})")] + [
                ("WARNING", f"{mesh_obj.name}: {w}") for w in res.warnings]

        return Work(compute, finish, size=len(V), what=f"smoothing '{mesh_obj.name}'", target=mesh_obj)


class CURVES_OT_crestline_set_smooth_weights(bpy.types.Operator):
    """Set the smoothing weight and detail of the selected feature curves"""

    bl_idname = "curves.crestline_set_smooth_weights"
    bl_label = "Set Line Smoothing Weights"
    bl_options = {"REGISTER", "UNDO"}

    weight: FloatProperty(name="Line Weight", default=1.0, min=0.0, soft_max=10.0,
                          description="omega of the selected lines")
    detail: FloatProperty(name="Detail", default=0.0, min=0.0, max=1.0, description="lambda of the selected lines")
    clear: BoolProperty(name="Clear", default=False, description="Return the selected lines to the global values")

    @classmethod
    def poll(cls, context):
        return poll_curves(cls, context)

    def execute(self, context):
        cv = context.active_object.data
        sel = feature_io.selected_curves(cv)
        if not sel.any():
            self.report({"ERROR"}, "Select points of the curves to weight first (Edit Mode)")
            return {"CANCELLED"}
        for name, value in ((WEIGHT_ATTR, self.weight), (LAMBDA_ATTR, self.detail)):
            a = cv.attributes.get(name)
            vals = np.full(len(cv.curves), np.nan, np.float32)  # NaN: this line uses the global value
            if a is None:
                a = cv.attributes.new(name, "FLOAT", "CURVE")
            else:
                a.data.foreach_get("value", vals)
            vals[sel] = np.nan if self.clear else value
            a.data.foreach_set("value", vals)
        cv.update_tag()
        self.report({"INFO"}, f"{int(sel.sum())} lines weighted")
        return {"FINISHED"}


classes = (MESH_OT_crestline_smooth, CURVES_OT_crestline_set_smooth_weights)
