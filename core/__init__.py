"""Crestline core: pure numpy/scipy geometry (never imports bpy).

Importable inside the extension (relative imports) and, from a checkout, as the top-level
package ``core``: ``sys.path.insert(0, checkout); import core``.

The pipeline, one subpackage a stage:

* ``mesh``      meshes in: cleaned triangles, edges, adjacency, Laplacians, neighbourhoods
* ``lines``     curvature, feature lines, their bindings to mesh edges, regions, line adjustments
* ``deform``    the mesh follows edited curves: Laplacian editing and ARAP
* ``editing``   curvature-domain edits on one engine: sharpen, blur, erase, add, regions, restore
* ``smoothing`` smoothing that keeps the feature lines
* ``linalg``    the sparse SPD solver and factorisation cache they share
"""

from .deform.deformers import ARAPDeformer, DeformSystem, LaplacianDeformer
from .deform.job import DeformResult, deform_to_curves
from .editing.engine import OptimizeResult, optimize_curvature, target_curvatures
from .editing.lines import add_feature, edit_feature
from .editing.regions import edit_region, planarize_enclosing_lines
from .editing.restore import restore_curvature
from .errors import CrestlineError, MeshError
from .lines.curvature import CurvatureField, principal_curvatures
from .lines.ridges import KINDS, FeatureLine, FeatureLines, extract_feature_lines
from .lines.segmentation import segment_by_lines
from .mesh import TriMesh, prepare_mesh, triangulate_polygons
from .smoothing import PAPER_PRESET, SmoothResult, smooth_keeping_lines
from .validation import Polygons

__all__ = [
    "ARAPDeformer",
    "CrestlineError",
    "CurvatureField",
    "DeformResult",
    "DeformSystem",
    "FeatureLine",
    "FeatureLines",
    "KINDS",
    "LaplacianDeformer",
    "MeshError",
    "OptimizeResult",
    "PAPER_PRESET",
    "Polygons",
    "SmoothResult",
    "TriMesh",
    "add_feature",
    "deform_to_curves",
    "edit_feature",
    "edit_region",
    "extract_feature_lines",
    "optimize_curvature",
    "planarize_enclosing_lines",
    "prepare_mesh",
    "principal_curvatures",
    "restore_curvature",
    "segment_by_lines",
    "smooth_keeping_lines",
    "target_curvatures",
    "triangulate_polygons",
]
