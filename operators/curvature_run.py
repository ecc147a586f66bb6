"""What every curvature-edit operator shares: the solver's progress callback, the choice of
lines, reading the bound mesh and the report of a solve."""

from __future__ import annotations

import time

import numpy as np

from ..core import CrestlineError
from . import feature_io, mesh_io

KIND_NAMES = ("ridge", "valley", "ridge", "valley")  # hyperbolic max/min lines edit kmax/kmin too


class Progress:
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

def report_solve(op, mesh_obj, res, t0, what):
    state = "converged" if res.converged else res.message
    dt = time.perf_counter() - t0
    drift = max(res.diagnostics.get("soft_drift_h", 0.0), res.diagnostics.get("point_drift_h", 0.0))
    op.report({"INFO"}, f"{mesh_obj.name}: {what}: {state} in {res.iterations} iterations, {dt:.1f} s; "
              f"fold-overs {res.foldovers}, worst angle {res.worst_angle_deg:.1f} deg, max pin force "
              f"{res.pin_force.max():.2e}" + (f", soft constraints drifted {drift:.2f} h" if drift else ""))
    for w in res.warnings:
        op.report({"WARNING"}, w)
    if res.foldovers:
        op.report({"WARNING"}, f"{res.foldovers} triangles folded over")

def read_bound(context):
    mesh_obj, fo = feature_io.resolve_objects(context)
    V, F, _ = mesh_io.read_bound_mesh(mesh_obj, fo)
    return mesh_obj, fo, V, F

def line_choice(fo, index):
    cv = fo.data
    if index >= 0:
        if index >= len(cv.curves):
            raise CrestlineError(f"curve_index {index} is out of range ({len(cv.curves)} curves)")
        return [index]
    sel = np.nonzero(feature_io.selected_curves(cv))[0]
    if len(sel) == 0:
        raise CrestlineError("select a feature curve (any of its points) or give curve_index")
    return sel.tolist()
