"""Curvature-domain operators on the engine (core.curvature_opt): sharpen / blur / erase a
feature line, flatten / scale / invert a region, restore the curvature after a deformation.

Every result goes into the "Crestline" shape key and starts from its current state (or the base
mesh), so deform -> restore -> sharpen compose; the Basis is never touched. The solve reports
converged / stalled, fold-overs, the worst angle and the largest pin reaction force.
"""

from __future__ import annotations

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty

import time

import numpy as np

from ..core import CrestlineError
from ..core.feature_ops import add_feature, edit_feature
from ..core.mesh import chain_edges, interior_vertices
from ..core.region_ops import edit_region, planarize_enclosing_lines
from ..core.restore import restore_curvature
from ..core.segmentation import segment_by_lines
from . import curves_io, mesh_io, shape_keys
from .deform import SHAPE_KEY, resolve_objects
from .regions_lines import feature_lines, write_regions
from .smooth import selected_curves

KIND_NAMES = ("ridge", "valley", "ridge", "valley")  # hyperbolic max/min lines edit kmax/kmin too


def _current_shape(mesh_obj):
    X = shape_keys.read_shape_key(mesh_obj, SHAPE_KEY)
    return X if X is not None else mesh_io.read_vertices(mesh_obj.data)


class _Progress:
    """The solver's progress callback: Blender's progress cursor, begun on the first iteration."""

    def __init__(self, context, iterations: int):
        self.wm, self.n, self.on = context.window_manager, iterations, False

    def __call__(self, it: int, energy: float) -> bool:
        if not self.on:
            self.wm.progress_begin(0, self.n)
            self.on = True
        self.wm.progress_update(min(it, self.n))
        return False  # an operator's execute cannot be interrupted

    def end(self) -> None:
        if self.on:
            self.wm.progress_end()
            self.on = False


def _report(op, mesh_obj, res, t0, what):
    state = "converged" if res.converged else res.message
    dt = time.perf_counter() - t0
    drift = max(res.diagnostics.get("soft_drift_h", 0.0), res.diagnostics.get("point_drift_h", 0.0))
    op.report({"INFO"}, f"{mesh_obj.name}: {what}: {state} in {res.iterations} iterations, {dt:.1f} s; "
              f"fold-overs {res.foldovers}, worst angle {res.worst_angle_deg:.1f} deg, max pin force "
              f"{res.pin_force.max():.2e}" + (f", soft constraints drifted {drift:.2f} h" if drift else ""))
    if res.foldovers:
        op.report({"WARNING"}, f"{res.foldovers} triangles folded over")


def _read(context):
    mesh_obj, fo = resolve_objects(context)
    V, F, _ = mesh_io.read_bound_mesh(mesh_obj, fo)
    return mesh_obj, fo, V, F


def _line_choice(fo, index):
    cv = fo.data
    if index >= 0:
        if index >= len(cv.curves):
            raise CrestlineError(f"curve_index {index} is out of range ({len(cv.curves)} curves)")
        return [index]
    sel = np.nonzero(selected_curves(cv))[0]
    if len(sel) == 0:
        raise CrestlineError("select a feature curve (any of its points) or give curve_index")
    return sel.tolist()


class _LineEdit:
    bl_options = {"REGISTER", "UNDO"}
    op_name = ""
    curve_index: IntProperty(name="Curve", default=-1, min=-1, description="Curve to edit; -1: the selected ones")
    width: FloatProperty(name="Band Width", default=0.0, min=0.0, soft_max=20.0,
                         description="Band around the line in mean edge lengths (0: the default of the edit)")
    iterations: IntProperty(name="Iterations", default=300, min=1, max=2000)

    @classmethod
    def poll(cls, context):
        return context.active_object is not None

    def extra(self) -> dict:
        return {}

    def execute(self, context):
        t0 = time.perf_counter()
        prog = _Progress(context, self.iterations)
        try:
            mesh_obj, fo, V, F = _read(context)
            X = _current_shape(mesh_obj)
            kinds = np.zeros(len(fo.data.curves), np.int8)
            if "crest_kind" in fo.data.attributes:
                fo.data.attributes["crest_kind"].data.foreach_get("value", kinds)
            pts = curves_io.read_feature_points(fo.data)
            for c in _line_choice(fo, self.curve_index):  # one solve per chosen line
                P = pts["position"][pts["curve_of_point"] == c]
                res = edit_feature(X, F, P, KIND_NAMES[int(kinds[c])], self.op_name,
                                   width=self.width or None, max_iterations=self.iterations, progress=prog,
                                   **self.extra())
                X = res.X
        except (mesh_io.MeshInputError, CrestlineError) as ex:
            self.report({"ERROR"}, str(ex))
            return {"CANCELLED"}
        finally:
            prog.end()
        shape_keys.write_shape_key(mesh_obj, SHAPE_KEY, X)
        _report(self, mesh_obj, res, t0, self.bl_label)
        return {"FINISHED"}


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


class _RegionEdit:
    bl_options = {"REGISTER", "UNDO"}
    op_name = ""
    region: IntProperty(name="Region", default=-1, min=-1, description="Region index; -1: the selected faces'")
    iterations: IntProperty(name="Iterations", default=300, min=1, max=2000)
    soften_conflicts: BoolProperty(
        name="Soften Conflicting Lines", default=False,
        description="Relaxation for a reported conflict: hold the conflicting lines softly instead of pinning them")

    @classmethod
    def poll(cls, context):
        return context.active_object is not None

    def factor_value(self) -> float:
        return 1.0

    def execute(self, context):
        t0 = time.perf_counter()
        prog = _Progress(context, self.iterations)
        try:
            mesh_obj, fo = resolve_objects(context)  # flushes a mesh Edit Mode, selection included
            me = mesh_obj.data
            V, Ft, _, polys, tri_src = mesh_io.read_bound_mesh(mesh_obj, fo, with_polygons=True)
            flines = feature_lines(fo.data)
            tri_region, poly_region = segment_by_lines(V, polys, flines)
            if self.region >= 0:
                wanted = [self.region]
            else:
                sel = np.empty(len(me.polygons), bool)
                me.polygons.foreach_get("select", sel)
                if not sel.any():
                    raise CrestlineError("select faces of the region(s) in Edit Mode, or give region")
                wanted = np.unique(poly_region[sel]).tolist()
            if max(wanted) > tri_region.max():
                raise CrestlineError(f"region {max(wanted)} does not exist ({tri_region.max() + 1} regions)")
            X = _current_shape(mesh_obj)
            planarized = ""
            if self.op_name == "flatten" and self.planarize:
                X, new, offset = planarize_enclosing_lines(X, Ft, poly_region[tri_src], wanted, flines)
                if new:
                    P = curves_io.point_vectors(fo.data)
                    for i, (m, Q) in new.items():
                        P[flines[i].point_index[m]] = Q
                    curves_io.set_point_vectors(fo.data, P)
                    planarized = (f"; planarized the border ({sum(int(m.sum()) for m, _ in new.values())} line points, "
                                  f"up to {offset:.2f} h off their plane) and deformed the mesh to follow")
            line_vertices = [np.unique(ln.edges) for ln in flines]
            res = edit_region(X, Ft, poly_region[tri_src], wanted, self.op_name, s=self.factor_value(),
                              max_iterations=self.iterations, progress=prog, lines=line_vertices)
            if self.soften_conflicts and res.diagnostics.get("conflicts"):
                res = edit_region(X, Ft, poly_region[tri_src], wanted, self.op_name, s=self.factor_value(),
                                  max_iterations=self.iterations, progress=prog, lines=line_vertices,
                                  soften=res.diagnostics["relaxation"]["soften"])
        except (mesh_io.MeshInputError, CrestlineError) as ex:
            self.report({"ERROR"}, str(ex))
            return {"CANCELLED"}
        finally:
            prog.end()
        shape_keys.write_shape_key(mesh_obj, SHAPE_KEY, res.X)
        # the labels used, so the panel and Select Feature Region agree with this edit
        write_regions(mesh_obj, fo, poly_region)
        _report(self, mesh_obj, res, t0, f"{self.bl_label} (regions {wanted}){planarized}")
        conflicts = res.diagnostics.get("conflicts") or []
        if conflicts:
            names = ", ".join(f"curve {flines[i].index} (pin force {f:.2g})" for i, f in conflicts)
            self.report({"WARNING"}, f"Conflict: the pinned feature line(s) {names} cannot hold while the region "
                        "meets its curvature targets; enable 'Soften Conflicting Lines' (redo panel) to relax them, "
                        "or turn on 'Planarize Lines First'")
        return {"FINISHED"}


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


def restore_key(mesh_obj, fo, V: np.ndarray, F: np.ndarray, **options):
    """core.restore_curvature on the "Crestline" key against the base mesh (V, F), the feature
    lines held; the result is written back to the key."""
    X = shape_keys.read_shape_key(mesh_obj, SHAPE_KEY)
    if X is None:
        raise CrestlineError('there is no "Crestline" shape key yet: deform the mesh first')
    pts = curves_io.read_feature_points(fo.data)
    res = restore_curvature(X, F, V, line_edges=pts["edges"], line_t=pts["t"], **options)
    shape_keys.write_shape_key(mesh_obj, SHAPE_KEY, res.X)
    return res


class MESH_OT_crestline_restore_curvature(bpy.types.Operator):
    """Restore the original curvature of the deformed mesh ("Crestline" key), lines held in place"""

    bl_idname = "mesh.crestline_restore_curvature"
    bl_label = "Restore Curvature"
    bl_options = {"REGISTER", "UNDO"}
    iterations: IntProperty(name="Iterations", default=400, min=1, max=2000)
    scope: EnumProperty(name="Active Area", default="all", items=[
        ("all", "Whole Mesh", "Every vertex may move; the feature lines are held where they are"),
        ("regions", "Selected Regions", "Only the regions (Segment by Lines) under the faces selected in Edit Mode"),
    ])
    conformal: FloatProperty(name="Conformal Weight", default=0.0, min=0.0, soft_max=1.0,
                             description="Keep triangles similar to the undeformed ones (0: only a weak tangential "
                                         "anchor; higher values fight the stretch a line move forces)")

    @classmethod
    def poll(cls, context):
        return context.active_object is not None

    def _active(self, mesh_obj, fo, V, F, polys, tri_src):
        """(n,) bool: the vertices all of whose triangles lie in the selected faces' regions."""
        if self.scope == "all":
            return None
        me = mesh_obj.data
        sel = np.empty(len(me.polygons), bool)
        me.polygons.foreach_get("select", sel)
        if not sel.any():
            raise CrestlineError("Active Area 'Selected Regions': select faces of the region(s) in Edit Mode")
        _, poly_region = segment_by_lines(V, polys, feature_lines(fo.data))
        return interior_vertices(F, np.isin(poly_region, poly_region[sel])[tri_src], len(V))

    def execute(self, context):
        t0 = time.perf_counter()
        prog = _Progress(context, self.iterations)
        try:
            mesh_obj, fo = resolve_objects(context)
            V, F, _, polys, tri_src = mesh_io.read_bound_mesh(mesh_obj, fo, with_polygons=True)
            res = restore_key(mesh_obj, fo, V, F, active=self._active(mesh_obj, fo, V, F, polys, tri_src),
                              k_conf=self.conformal, max_iterations=self.iterations, progress=prog)
        except (mesh_io.MeshInputError, CrestlineError) as ex:
            self.report({"ERROR"}, str(ex))
            return {"CANCELLED"}
        finally:
            prog.end()
        _report(self, mesh_obj, res, t0, "Restore Curvature")
        return {"FINISHED"}


class MESH_OT_crestline_add_feature(bpy.types.Operator):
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
        return context.active_object is not None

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
                return _current_shape(mesh_obj)[order], None
        others = [o for o in context.selected_objects if o.type == "CURVES" and o != fo]
        if self.curve_index < 0 and others:
            src = others[0]
            P = curves_io.point_vectors(src.data)
            M = np.array(mesh_obj.matrix_world.inverted() @ src.matrix_world)
            return P @ M[:3, :3].T + M[:3, 3], None
        (c,) = _line_choice(fo, self.curve_index)[:1]
        pts = curves_io.read_feature_points(fo.data)
        return pts["position"][pts["curve_of_point"] == c], c

    def execute(self, context):
        t0 = time.perf_counter()
        prog = _Progress(context, self.iterations)
        try:
            mesh_obj, fo, V, F = _read(context)
            P, c = self._drawn(context, mesh_obj, fo)
            res = add_feature(_current_shape(mesh_obj), F, P, self.kind, s=self.factor, width=self.width,
                              max_iterations=self.iterations, progress=prog)
        except (mesh_io.MeshInputError, CrestlineError) as ex:
            self.report({"ERROR"}, str(ex))
            return {"CANCELLED"}
        finally:
            prog.end()
        shape_keys.write_shape_key(mesh_obj, SHAPE_KEY, res.X)
        cv = fo.data
        kind_value = 0 if self.kind == "ridge" else 1
        if c is None:  # join the drawn curve to the feature object (unbound points: projected when used)
            cv.add_curves([len(P)])
            for name in ("position", "crest_rest"):
                if name in cv.attributes:
                    Q = curves_io.point_vectors(cv, name)
                    Q[len(Q) - len(P):] = P
                    curves_io.set_point_vectors(cv, Q, name)
            c = len(cv.curves) - 1
        if "crest_kind" in cv.attributes:
            kinds = np.empty(len(cv.curves), np.int8)
            cv.attributes["crest_kind"].data.foreach_get("value", kinds)
            kinds[c] = kind_value
            cv.attributes["crest_kind"].data.foreach_set("value", kinds)
        if "material_index" in cv.attributes:
            mi = np.empty(len(cv.curves), np.int32)
            cv.attributes["material_index"].data.foreach_get("value", mi)
            mi[c] = kind_value
            cv.attributes["material_index"].data.foreach_set("value", mi)
        cv.update_tag()
        _report(self, mesh_obj, res, t0, f"Add {self.kind} (curve {c})")
        return {"FINISHED"}


LINE_OPS = (MESH_OT_crestline_sharpen, MESH_OT_crestline_blur, MESH_OT_crestline_erase)
REGION_OPS = (MESH_OT_crestline_region_flatten, MESH_OT_crestline_region_scale, MESH_OT_crestline_region_invert)
classes = (*LINE_OPS, *REGION_OPS, MESH_OT_crestline_restore_curvature, MESH_OT_crestline_add_feature)
