"""mesh.crestline_deform: deform the mesh to follow its edited feature curves (shape key
"Crestline"), and the live preview that re-solves on every curve edit."""

from __future__ import annotations

import bpy
from bpy.app.handlers import persistent
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, StringProperty

from ..core import CrestlineError
from ..core.cache import DEFAULT_CACHE
from ..core.deform_job import deform_to_curves
from . import curves_io, feature_object, mesh_io, shape_keys
from .common import SceneDefaults, with_props

SHAPE_KEY = "Crestline"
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
    free_unmoved=BoolProperty(name="Free Unmoved Lines", default=False,
                              description="Lines whose points did not move are free instead of anchors"),
    roi=FloatProperty(name="Region of Interest", default=0.0, min=0.0, soft_max=200.0,
                      description="Only vertices within this many mean edge lengths of a moved point "
                                  "move; 0 = the whole mesh"),
    roi_regions=BoolProperty(name="Touched Regions Only", default=False,
                             description="Only the regions (bounded by the lines) that a moved point touches move"),
    anchor_group=StringProperty(name="Anchor Group", default="crest_anchors",
                                description="Vertex group whose vertices stay fixed"),
)
deform_props = with_props(DEFORM_PROPS)
OPTION_NAMES = tuple(DEFORM_PROPS)


def resolve_objects(context) -> tuple[bpy.types.Object, bpy.types.Object]:
    """(mesh object, feature object) from the active object, which may be either."""
    ob = context.active_object
    if ob is None:
        raise mesh_io.MeshInputError("No active object: select a mesh with feature lines, or its feature object")
    if ob.type == "CURVES" and ob.get(feature_object.ROLE):
        mesh_obj = ob.data.surface
        if mesh_obj is None or mesh_obj.type != "MESH":
            raise mesh_io.MeshInputError(f"'{ob.name}' is not bound to a mesh any more")
        return mesh_obj, ob
    mesh_io.require_mesh(ob)
    fo = feature_object.find_feature_object(ob)
    if fo is None:
        raise mesh_io.MeshInputError(f"'{ob.name}' has no feature object: run Extract Feature Lines first")
    return ob, fo


def run(context, mesh_obj, feat_obj, opts, *, require_moved: bool = True, anchor_cache: dict | None = None):
    """Read -> core.deform_to_curves -> shape key. Returns the core result.

    ``anchor_cache`` (the live preview's) keeps the anchor group's vertices between updates:
    Blender has no bulk reader for vertex-group weights, so reading them loops over vertices.
    """
    V, F, topo = mesh_io.read_bound_mesh(mesh_obj, feat_obj)
    pts = curves_io.read_feature_points(feat_obj.data)
    res = deform_to_curves(
        V, F, **pts, method=opts["method"], omega=opts["handle_weight"], hard=opts["hard"],
        iterations=opts["iterations"], free_unmoved_lines=opts["free_unmoved"],
        anchors=_anchors(mesh_obj, opts["anchor_group"], topo, anchor_cache), roi_distance=opts["roi"],
        roi_regions=opts.get("roi_regions", False),
        topology=topo, require_moved=require_moved, X0=shape_keys.read_shape_key(mesh_obj, SHAPE_KEY)
        if opts["method"] == "arap" else None,
    )
    shape_keys.write_shape_key(mesh_obj, SHAPE_KEY, res.X)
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
class MESH_OT_crestline_deform(SceneDefaults, bpy.types.Operator):
    """Deform the mesh so that it follows its edited feature curves (result in shape key "Crestline")"""

    bl_idname = "mesh.crestline_deform"
    bl_label = "Deform to Feature Curves"
    bl_options = {"REGISTER", "UNDO"}
    option_names = OPTION_NAMES

    def execute(self, context):
        try:
            mesh_obj, fo = resolve_objects(context)
            res = run(context, mesh_obj, fo, {k: getattr(self, k) for k in OPTION_NAMES})
        except (mesh_io.MeshInputError, CrestlineError) as ex:
            self.report({"ERROR"}, str(ex))
            return {"CANCELLED"}
        for w in res.warnings:
            self.report({"WARNING"}, w)
        self.report({"INFO"}, f"{mesh_obj.name}: {res.n_handles} handle and {res.n_anchors} anchor points, "
                    f"max handle error {res.handle_error:.2e}, {res.seconds:.2f} s ({res.backend})")
        return {"FINISHED"}


# ---------------------------------------------------------------- live preview
_busy = False
LIVE_STATS = {"updates": 0, "errors": 0, "last_error": ""}
_last_positions: dict[str, int] = {}  # feature data name -> hash of the positions last solved
_live_anchors: dict = {}  # anchor vertices per (mesh, group, topology) while live


def _settings(scene):
    return getattr(scene, "crestline", None)


@persistent
def live_update(scene, depsgraph):
    """depsgraph_update_post: re-solve when a feature object of a live scene changed."""
    global _busy
    s = _settings(scene)
    if _busy or s is None or not s.live:
        return
    changed = set()
    for u in depsgraph.updates:
        idt = u.id.original if hasattr(u.id, "original") else u.id
        if isinstance(idt, bpy.types.Curves) and (u.is_updated_geometry or u.is_updated_transform):
            changed.add(idt.name)
    if not changed:
        return
    _busy = True
    try:
        for ob in scene.objects:
            if ob.type == "CURVES" and ob.get(feature_object.ROLE) and ob.data.name in changed:
                mesh_obj = ob.data.surface
                if mesh_obj is None:
                    continue
                sig = curves_io.positions_signature(ob.data)
                if _last_positions.get(ob.data.name) == sig:
                    continue  # selection or mode change: nothing moved since the last solve
                _last_positions[ob.data.name] = sig
                try:
                    run(bpy.context, mesh_obj, ob, {k: getattr(s, k) for k in OPTION_NAMES}, require_moved=False,
                        anchor_cache=_live_anchors)
                    LIVE_STATS["updates"] += 1
                except CrestlineError as ex:
                    LIVE_STATS["errors"] += 1
                    LIVE_STATS["last_error"] = str(ex)
    finally:
        _busy = False


def live_toggled(_settings, _context) -> None:
    """Toggling Live starts afresh: the anchor group and positions are read again."""
    _live_anchors.clear()
    _last_positions.clear()


@persistent
def on_load(*_args):
    DEFAULT_CACHE.clear()
    _last_positions.clear()
    _live_anchors.clear()
    arm_live()


def arm_live():
    if live_update not in bpy.app.handlers.depsgraph_update_post:
        bpy.app.handlers.depsgraph_update_post.append(live_update)


def disarm_live():
    while live_update in bpy.app.handlers.depsgraph_update_post:
        bpy.app.handlers.depsgraph_update_post.remove(live_update)


classes = (MESH_OT_crestline_deform,)


def register():
    arm_live()
    if on_load not in bpy.app.handlers.load_post:
        bpy.app.handlers.load_post.append(on_load)


def unregister():
    disarm_live()
    while on_load in bpy.app.handlers.load_post:
        bpy.app.handlers.load_post.remove(on_load)
    DEFAULT_CACHE.clear()
