"""Crestline core: pure numpy/scipy geometry (never imports bpy).

Importable inside the extension (relative imports) and, from a checkout, as the top-level
package ``core``: ``sys.path.insert(0, checkout); import core``.
"""

from .curvature import CurvatureField, principal_curvatures
from .deform import ARAPDeformer, DeformSystem, LaplacianDeformer
from .deform_job import DeformResult, deform_to_curves
from .errors import CrestlineError, MeshError
from .mesh import TriMesh, prepare_mesh, triangulate_polygons
from .ridges import KINDS, FeatureLine, FeatureLines, extract_feature_lines

__all__ = [
    "ARAPDeformer",
    "CrestlineError",
    "DeformResult",
    "DeformSystem",
    "LaplacianDeformer",
    "deform_to_curves",
    "CurvatureField",
    "FeatureLine",
    "FeatureLines",
    "KINDS",
    "MeshError",
    "TriMesh",
    "extract_feature_lines",
    "prepare_mesh",
    "principal_curvatures",
    "triangulate_polygons",
]
