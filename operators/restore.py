"""mesh.crestline_restore_curvature: the curvature of the mesh before a deformation, restored
on the "Crestline" key with the feature lines held (Zhou et al. 2011, §3.3 and Fig. 3)."""

from __future__ import annotations

import bpy
from bpy.props import EnumProperty, FloatProperty, IntProperty

import time

import numpy as np

from ..core import CrestlineError
from ..core.editing.restore import restore_curvature
from ..core.lines.segmentation import segment_by_lines
from ..core.mesh import interior_vertices
from . import feature_io, mesh_io, region_io, shape_keys
from .background import BackgroundWork, Work
from .common import poll_lines
from .curvature_run import solve_messages


def read_edit_key(mesh_obj) -> np.ndarray:
    X = shape_keys.read_shape_key(mesh_obj, shape_keys.EDIT_KEY)
    if X is None:
        raise CrestlineError('there is no "Crestline" shape key yet: deform the mesh first')
    return X


def restore_key(mesh_obj, fo, V: np.ndarray, F: np.ndarray, **options):
    """core.restore_curvature on the "Crestline" key against the base mesh (V, F), the feature
    lines held; the result is written back to the key."""
    X = read_edit_key(mesh_obj)
    pts = feature_io.read_feature_points(fo.data)
    res = restore_curvature(X, F, V, line_edges=pts["edges"], line_t=pts["t"], **options)
    shape_keys.write_shape_key(mesh_obj, shape_keys.EDIT_KEY, res.X)
    return res

class MESH_OT_crestline_restore_curvature(BackgroundWork, bpy.types.Operator):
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
        return poll_lines(cls, context)

    def _active(self, mesh_obj, fo, V, F, polys, tri_src):
        """(n,) bool: the vertices all of whose triangles lie in the selected faces' regions."""
        if self.scope == "all":
            return None
        me = mesh_obj.data
        sel = np.empty(len(me.polygons), bool)
        me.polygons.foreach_get("select", sel)
        if not sel.any():
            raise CrestlineError("Active Area 'Selected Regions': select faces of the region(s) in Edit Mode")
        poly_region, _ = region_io.regions_for(  # the user's regions, as the panel lists them
            mesh_obj, fo, lambda: segment_by_lines(V, polys, feature_io.feature_lines(fo.data, V, F))[1])
        return interior_vertices(F, np.isin(poly_region, poly_region[sel])[tri_src], len(V))

    def plan(self, context) -> Work:
        t0 = time.perf_counter()
        mesh_obj, fo = feature_io.resolve_objects(context)
        V, F, _, polys, tri_src = mesh_io.read_bound_mesh(mesh_obj, fo, with_polygons=True)
        X = read_edit_key(mesh_obj)
        pts = feature_io.read_feature_points(fo.data)
        opts = dict(active=self._active(mesh_obj, fo, V, F, polys, tri_src), k_conf=self.conformal,
                    max_iterations=self.iterations)

        def compute():
            return restore_curvature(X, F, V, line_edges=pts["edges"], line_t=pts["t"], **opts)

        def finish(res):
            shape_keys.write_shape_key(mesh_obj, shape_keys.EDIT_KEY, res.X)
            return solve_messages(mesh_obj, res, t0, "Restore Curvature")

        return Work(compute, finish, size=len(V), what=f"restoring the curvature of '{mesh_obj.name}'",
                    target=mesh_obj)


classes = (MESH_OT_crestline_restore_curvature,)
