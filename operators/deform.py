"""mesh.crestline_deform: deform the mesh to follow its edited feature curves (shape key
"Crestline"). ``run`` is the one read -> core -> write path, shared with the live preview and
the line adjustments."""

from __future__ import annotations

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, StringProperty

from ..core.deform.job import SMOOTH_ROTATIONS, deform_to_curves
from . import feature_io, mesh_io, shape_keys
from .background import BackgroundWork, Work
from .common import SceneDefaults, with_props

METHOD_ITEMS = [
    ("arap", "As-Rigid-As-Possible", "ARAP (Sorkine & Alexa 2007): handles large rotations"),
    ("laplacian_cotan", "Laplacian (Cotangent)", "Laplacian editing with cotangent weights"),
    ("laplacian_uniform", "Laplacian (Uniform)", "Laplacian editing with L = I - D^-1 A (Hu et al. 2014)"),
]

DEFORM_PROPS = dict(
    method=EnumProperty(name="Method", items=METHOD_ITEMS, default="arap",
                        description="How the surface follows the curves"),
    handle_weight=FloatProperty(name="Handle Weight", default=100.0, min=1e-3, soft_max=1e4,
                                description="Weight of the curve constraints in soft mode"),
    hard=BoolProperty(name="Hard Constraints", default=False,
                      description="Meet the curve positions exactly instead of in least squares"),
    iterations=IntProperty(name="Iterations", default=20, min=1, max=500,
                           description="ARAP local/global iterations (at most)"),
    smooth_rotations=FloatProperty(name="Rotation Smoothness", default=SMOOTH_ROTATIONS, min=0.0, soft_max=10.0,
                                   description="ARAP: how strongly neighbouring vertices turn alike (SR-ARAP); "
                                               "spreads a squeeze over a few rings instead of folding triangles. "
                                               "0 = plain ARAP"),
    free_unmoved=BoolProperty(name="Free Unmoved Lines", default=False,
                              description="Lines whose points did not move are free instead of anchors"),
    roi=FloatProperty(name="Region of Interest", default=0.0, min=0.0, soft_max=200.0,
                      description="Only vertices within this many mean edge lengths of a moved point "
                                  "move; 0 = the whole mesh"),
    roi_regions=BoolProperty(name="Touched Regions Only", default=False,
                             description="Only the regions (bounded by the lines) that a moved point touches move"),
    anchor_group=StringProperty(name="Anchor Group", default="crest_anchors",
                                description="Vertex group whose vertices stay fixed"),
    junction_length=FloatProperty(name="Junction Length", default=6.0, min=0.0, soft_max=50.0,
                                  description="Unmoved lines that meet a moved one bend to meet it and return to "
                                              "their place over this many mean edge lengths (0: they hold still)"),
)

deform_props = with_props(DEFORM_PROPS)

OPTION_NAMES = tuple(DEFORM_PROPS)


def prepare(mesh_obj, feat_obj, opts, *, require_moved: bool = True, anchor_cache: dict | None = None):
    """Read the Blender data for ``core.deform_to_curves``: (V, its keyword arguments)."""
    V, F, topo = mesh_io.read_bound_mesh(mesh_obj, feat_obj)
    pts = feature_io.read_feature_points(feat_obj.data)
    kw = dict(
        **pts, method=opts["method"], omega=opts["handle_weight"], hard=opts["hard"],
        iterations=opts["iterations"], free_unmoved_lines=opts["free_unmoved"],
        anchors=_anchors(mesh_obj, opts["anchor_group"], topo, anchor_cache), roi_distance=opts["roi"],
        roi_regions=opts.get("roi_regions", False), closed=feature_io.curve_cyclic(feat_obj.data),
        junction_length=opts.get("junction_length", 6.0), topology=topo, require_moved=require_moved,
        angle_report=opts.get("angle_report", True), smooth_rotations=opts.get("smooth_rotations", SMOOTH_ROTATIONS),
        preview=opts.get("preview", False),
    )
    return V, F, kw


def run(context, mesh_obj, feat_obj, opts, *, require_moved: bool = True, anchor_cache: dict | None = None):
    """Read -> core.deform_to_curves -> shape key, at once (live preview, line adjustments).

    ``anchor_cache`` (the live preview's) keeps the anchor group's vertices between updates:
    Blender has no bulk reader for vertex-group weights, so reading them loops over vertices.
    """
    V, F, kw = prepare(mesh_obj, feat_obj, opts, require_moved=require_moved, anchor_cache=anchor_cache)
    res = deform_to_curves(V, F, **kw)
    shape_keys.write_shape_key(mesh_obj, shape_keys.EDIT_KEY, res.X)
    return res


def _anchors(mesh_obj, group: str, topo: str, cache: dict | None):
    if cache is None:
        return shape_keys.anchor_vertices(mesh_obj, group)
    vg = mesh_obj.vertex_groups.get(group) if group else None
    key = (mesh_obj.name, group, topo, vg.index if vg is not None else -1)
    if key not in cache:
        cache.clear()
        cache[key] = shape_keys.anchor_vertices(mesh_obj, group)
    return cache[key]


@deform_props
class MESH_OT_crestline_deform(BackgroundWork, SceneDefaults, bpy.types.Operator):
    """Deform the mesh so that it follows its edited feature curves (result in shape key "Crestline")"""

    bl_idname = "mesh.crestline_deform"
    bl_label = "Deform to Feature Curves"
    bl_options = {"REGISTER", "UNDO"}
    option_names = OPTION_NAMES

    def plan(self, context) -> Work:
        mesh_obj, fo = feature_io.resolve_objects(context)
        V, F, kw = prepare(mesh_obj, fo, {k: getattr(self, k) for k in OPTION_NAMES})

        def compute():
            return deform_to_curves(V, F, **kw)

        def finish(res):
            shape_keys.write_shape_key(mesh_obj, shape_keys.EDIT_KEY, res.X)
            q = res.quality
            return [("WARNING", w) for w in res.warnings] + [(
                "INFO", f"{mesh_obj.name}: {res.n_handles} handle and {res.n_anchors} anchor points "
                f"({res.n_projected} projected); handle error {res.handle_error / res.h:.3f} h, fold-overs "
                f"{q['foldovers']}, largest move {q['max_move_h']:.1f} h, smallest angle "
                f"{q['min_angle_before_deg']:.1f} -> {q['min_angle_after_deg']:.1f} deg (largest change "
                f"{q['max_angle_change_deg']:.0f} deg); {res.seconds:.2f} s ({res.backend})")]

        return Work(compute, finish, size=len(V), what=f"deforming '{mesh_obj.name}' to its curves", target=mesh_obj)


classes = (MESH_OT_crestline_deform,)
