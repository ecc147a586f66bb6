"""What every curvature-edit operator shares: the choice of lines, reading the bound mesh and
the report of a solve. (Progress and Esc: operators/background.py; the engine's L-BFGS loop
reports through core.progress.)"""

from __future__ import annotations

import time

import numpy as np

from ..core import CrestlineError
from . import feature_io, mesh_io

KIND_NAMES = ("ridge", "valley", "ridge", "valley")  # hyperbolic max/min lines edit kmax/kmin too


def solve_messages(mesh_obj, res, t0, what) -> list[tuple[str, str]]:
    """The report lines of a finished curvature solve (background.Messages)."""
    state = "converged" if res.converged else res.message
    dt = time.perf_counter() - t0
    drift = max(res.diagnostics.get("soft_drift_h", 0.0), res.diagnostics.get("point_drift_h", 0.0))
    out = [("INFO", f"{mesh_obj.name}: {what}: {state} in {res.iterations} iterations, {dt:.1f} s; "
                    f"fold-overs {res.foldovers}, worst angle {res.worst_angle_deg:.1f} deg, max pin force "
                    f"{res.pin_force.max():.2e}" + (f", soft constraints drifted {drift:.2f} h" if drift else ""))]
    out += [("WARNING", w) for w in res.warnings]
    if res.foldovers:
        out.append(("WARNING", f"{res.foldovers} triangles folded over"))
    return out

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
