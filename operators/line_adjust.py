"""Line adjustments of feature curves (curves.crestline_straighten / _planarize / _circularize /
_smooth_line), each optionally followed by the deformation and a curvature restore (Zhou et al.
2011, Fig. 1)."""

from __future__ import annotations

import bpy
from bpy.props import BoolProperty, IntProperty

import numpy as np

from ..core import CrestlineError
from ..core.lines import adjust
from . import deform, feature_io, mesh_io, shape_keys
from .common import poll_curves
from .restore import restore_key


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
            return poll_curves(cls, context)

        def execute(self, context):
            ob = context.active_object
            cv = ob.data
            try:
                P0, P, sel = _adjusted(cv, self.curve_index, fn)
                mesh_obj = None
                if self.deform_after and ob.get(feature_io.ROLE):
                    mesh_obj, _ = feature_io.resolve_objects(context)  # refuses a deleted mesh before any write
            except (CrestlineError, mesh_io.MeshInputError) as ex:
                self.report({"ERROR"}, str(ex))
                return {"CANCELLED"}
            msg = f"{label}: {int(sel.sum())} curve(s)"
            snap = shape_keys.snapshot(mesh_obj, shape_keys.EDIT_KEY) if mesh_obj is not None else None
            feature_io.set_point_vectors(cv, P)
            try:
                if mesh_obj is not None:
                    msg += _follow(context, mesh_obj, ob, self.restore_after)
            except (CrestlineError, mesh_io.MeshInputError) as ex:  # all or nothing: the curves and the key as before
                feature_io.set_point_vectors(cv, P0)
                shape_keys.rollback(mesh_obj, shape_keys.EDIT_KEY, snap)
                self.report({"ERROR"}, f"{label} undone: {ex}")
                return {"CANCELLED"}
            self.report({"INFO"}, msg)
            return {"FINISHED"}

    _Op.__name__ = f"CURVES_OT_crestline_{name}"
    return _Op

def _adjusted(cv, curve_index: int, fn):
    """(points before, points after, selected curves (c,) bool): ``fn`` applied to each chosen curve."""
    feature_io.require_points(cv)
    sel = (feature_io.selected_curves(cv) if curve_index < 0
           else np.isin(np.arange(len(cv.curves)), [curve_index]))
    if curve_index >= len(cv.curves):
        raise CrestlineError(f"curve_index {curve_index} is out of range ({len(cv.curves)} curves)")
    if not sel.any():
        raise CrestlineError("Select a curve (any of its points) or give curve_index")
    P0 = feature_io.point_vectors(cv)
    P = P0.copy()
    offs, cyc = feature_io.curve_offsets(cv), feature_io.curve_cyclic(cv)
    for c in np.nonzero(sel)[0]:  # one iteration per selected curve
        sl = slice(offs[c], offs[c + 1])
        P[sl] = fn(P[sl], bool(cyc[c]))
    return P0, P, sel


def _follow(context, mesh_obj, fo, restore: bool) -> str:
    """Deform the mesh to the adjusted curves (Deform panel settings), then optionally restore."""
    s = context.scene.crestline
    res = deform.run(context, mesh_obj, fo, {k: getattr(s, k) for k in deform.OPTION_NAMES})
    msg = f", mesh deformed (max handle error {res.handle_error:.1e})"
    if restore:
        V, F, _ = mesh_io.read_bound_mesh(mesh_obj, fo)
        r = restore_key(mesh_obj, fo, V, F)
        state = "converged" if r.converged else r.message
        msg += f", curvature restored ({state}, {r.iterations} iterations)"
    return msg


CURVES_OT_crestline_straighten = _adjust_operator(
    "straighten", "Straighten Line", lambda P, closed: adjust.straighten(P, closed=closed),
    "Move the points of the selected feature curves onto the segment between their ends")

CURVES_OT_crestline_planarize = _adjust_operator(
    "planarize", "Planarize Line", lambda P, closed: adjust.planarize(P),
    "Project the points of the selected feature curves onto their best-fit plane")

CURVES_OT_crestline_circularize = _adjust_operator(
    "circularize", "Circularize Line", lambda P, closed: adjust.circularize(P),
    "Move the points of the selected feature curves onto their best-fit circle")

CURVES_OT_crestline_smooth_line = _adjust_operator(
    "smooth_line", "Smooth Line", lambda P, closed: adjust.smooth_line(P, closed=closed),
    "Smooth the selected feature curves along themselves (ends of open curves fixed)")

ADJUSTMENTS = (CURVES_OT_crestline_straighten, CURVES_OT_crestline_planarize, CURVES_OT_crestline_circularize,
               CURVES_OT_crestline_smooth_line)
classes = ADJUSTMENTS
