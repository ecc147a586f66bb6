"""The mesh every solver works on: usable triangles, consistently oriented, loose vertices known.

Deformation, smoothing and the curvature engine all pass their input through
:func:`solver_mesh`, so one mesh is treated the same by every operator: degenerate triangles
(repeated corners or zero area, ``validation.usable_triangles``) are left out of the systems,
vertices that no usable triangle uses stay where they are, and faces wound against their
neighbours are re-oriented (``orientation``). Each repair is counted in ``warnings``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import DegenerateFaceError
from ..validation import as_triangles, as_vertices, unreferenced_vertices, usable_triangles
from .orientation import orient_consistently

__all__ = ["SolverMesh", "solver_mesh"]


@dataclass
class SolverMesh:
    X: np.ndarray  # (n, 3) float64 positions
    F: np.ndarray  # (k, 3) int64 usable, consistently oriented triangles
    keep: np.ndarray  # (m,) bool over the input triangles: kept in F (in order)
    loose: np.ndarray  # (n,) bool: vertices in no usable triangle
    warnings: list[str] = field(default_factory=list)


def solver_mesh(X, F, what: str = "the solve") -> SolverMesh:
    """Validate (X, F) and return the mesh a solver may use (see the module docstring)."""
    X = as_vertices(X)
    F = as_triangles(F, len(X))
    keep = usable_triangles(X, F)
    if not keep.any():
        raise DegenerateFaceError(f"all {len(F)} triangles have zero area: nothing to work on")
    Fu = F if keep.all() else F[keep]
    warnings = []
    if not keep.all():
        warnings.append(f"{int((~keep).sum())} zero-area triangles were left out of {what}; "
                        "Mesh > Clean Up > Degenerate Dissolve removes them")
    o = orient_consistently(X, Fu)
    if o.flipped.any():
        Fu = o.F
        warnings.append(f"{int(o.flipped.sum())} triangles wound against their neighbours were re-oriented for {what}")
    loose = unreferenced_vertices(Fu, len(X))
    if loose.any():
        warnings.append(f"{int(loose.sum())} loose vertices (in no face) stay where they are")
    return SolverMesh(X=X, F=Fu, keep=keep, loose=loose, warnings=warnings)
