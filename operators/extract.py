"""mesh.crestline_extract: ridges and valleys of the active mesh into its feature object."""

from __future__ import annotations

import bpy
from bpy.props import EnumProperty, FloatProperty, IntProperty

import time

from ..core import extract_feature_lines
from . import feature_io, mesh_io
from .background import BackgroundWork, Work
from .common import SceneDefaults, poll_mesh, with_props

MODE_ITEMS = [
    ("salient", "Salient", "Salient ridges and valleys (Zhou et al. 2011)"),
    ("ridges", "Ridges", "Salient ridges only"),
    ("valleys", "Valleys", "Salient valleys only"),
    ("both", "Ridges and Valleys", "Elliptic ridges and valleys, salient or not"),
    ("all", "All Extremality Lines", "Every extremality zero crossing, hyperbolic lines included"),
]

EXTRACT_PROPS = dict(
    mode=EnumProperty(name="Lines", items=MODE_ITEMS, default="salient",
                      description="Which extremality lines to extract"),
    neighbours=IntProperty(name="Neighbourhood", default=40, min=24, max=400, soft_max=250,
                           description="Vertices per local jet fit; raise it on noisy meshes"),
    smoothing=IntProperty(name="Noise Smoothing", default=0, min=0, max=100,
                          description="Laplacian smoothing passes on the extremality (noisy meshes)"),
    min_strength=FloatProperty(name="Min Strength", default=1.0, min=0.0, soft_max=50.0,
                               description="Minimum line strength, integral of |curvature| along it"),
    min_sharpness=FloatProperty(name="Min Sharpness", default=5.0, min=0.0, soft_max=1000.0,
                                description="Minimum scale-free sharpness (CGAL's definition)"),
    min_length=FloatProperty(name="Min Length", default=4.0, min=0.0, soft_max=100.0,
                             description="Minimum line length in mean edge lengths"),
    min_mean_sharpness=FloatProperty(
        name="Min Mean Sharpness", default=30.0, min=0.0, soft_max=500.0,
        description="Minimum sharpness per scale-free length: rejects the noise crossings of "
                    "surfaces with constant curvature along their lines (torus, cylinder)"),
    creases=EnumProperty(name="Creases", default="auto", items=[
        ("auto", "Auto", "Sharp edges as exact crease lines on meshes clean enough for it (CAD parts); "
                         "not on scans and noisy meshes"),
        ("on", "On", "Always: every edge sharper than Crease Angle, and edges marked sharp"),
        ("off", "Off", "Only the smooth ridge and valley lines"),
    ], description="Sharp creases as lines that run exactly along the mesh edges"),
    crease_angle=FloatProperty(name="Crease Angle", default=35.0, min=1.0, max=179.0, subtype="NONE",
                               description="Edges whose faces meet at more than this angle (degrees) are creases"),
    crease_gap=FloatProperty(name="Crease Gap", default=5.0, min=0.0, soft_max=20.0,
                             description="A crease broken by less sharp edges (a remeshed scan's rim) is one line "
                                         "across gaps up to this many mean edge lengths (0: every piece on its own)"),
    denoise=EnumProperty(name="Noisy Mesh", default="auto", items=[
        ("auto", "Auto", "On noisy meshes (scans, noise: rough edges that smoothing removes), trace the lines on a "
                         "feature-preserving smoothed copy and bind them to the mesh as it is"),
        ("on", "Smoothed Copy", "Always trace on a smoothed copy"),
        ("off", "As It Is", "Always trace on the mesh as it is"),
    ], description="Where the lines are traced on noisy meshes"),
)
CREASE_CHOICE = {"auto": "auto", "on": True, "off": False}
extract_props = with_props(EXTRACT_PROPS)

OPTION_NAMES = tuple(EXTRACT_PROPS)


@extract_props
class MESH_OT_crestline_extract(BackgroundWork, SceneDefaults, bpy.types.Operator):
    """Find the ridges and valleys of the active mesh and store them in a bound Curves object"""

    bl_idname = "mesh.crestline_extract"
    bl_label = "Extract Feature Lines"
    bl_options = {"REGISTER", "UNDO"}
    option_names = OPTION_NAMES

    @classmethod
    def poll(cls, context):
        return poll_mesh(cls, context)

    def plan(self, context) -> Work:
        t0 = time.perf_counter()
        obj = mesh_io.require_mesh(context.active_object)
        me = obj.data
        V, F, topo = mesh_io.read_mesh(me)
        sharp = mesh_io.read_sharp_edges(me)
        opts = {k: getattr(self, k) for k in OPTION_NAMES}
        opts["creases"] = CREASE_CHOICE[opts["creases"]]
        opts["denoise"] = CREASE_CHOICE[opts["denoise"]]

        def compute():
            return extract_feature_lines(V, F, sharp_edges=sharp, **opts)

        def finish(res) -> list:
            ob = feature_io.write_feature_object(context, obj, res.lines, topo)
            out = [("WARNING", w) for w in res.warnings]
            mods = mesh_io.topology_modifiers(obj)
            if mods:
                out.append(("WARNING", f"Lines are computed on the base mesh, before the modifiers {', '.join(mods)}"))
            n = {k: res.count(k) for k in ("ridge", "valley")}
            n["hyperbolic line"] = len(res.lines) - n["ridge"] - n["valley"]
            counts = ", ".join(f"{c} {k}{'s' if c != 1 else ''}" for k, c in n.items() if c)
            out.append(("INFO", f"{ob.name}: {counts or 'no lines'}, {_crease_note(res)}, "
                                f"in {time.perf_counter() - t0:.2f} s"))
            return out

        return Work(compute, finish, size=len(V), what=f"extracting the feature lines of '{obj.name}'", target=obj)


def _crease_note(res) -> str:
    """What the report says of the crease lines and the choice Auto made."""
    st = res.settings
    copy = " (traced on a smoothed copy)" if st.get("denoised") else ""
    if st.get("facet_lines"):
        copy += f"; {st['facet_lines']} traced lines that only followed the facets of curved faces left out"
    sample = st.get("float32_sample", 1.0)
    if sample < 1.0:  # the float32 rounding of a dense mesh set the fits' radius
        copy += (f"; the jet fits took their neighbours from {100 * sample:.0f} % of the vertices, over a "
                 "wider radius, as the float32 positions need")
    if st.get("creases"):
        nc = sum(ln.crease for ln in res.lines)
        bridged = st.get("crease_bridged_edges", 0)
        gaps = f"; their gaps bridged over {bridged} less sharp edges" if bridged else ""
        joined = st.get("crease_joined_ends", 0)
        gaps += f"; {joined} line ends joined to a corner" if joined else ""
        return (f"{nc} of them exact creases (edges over {st['crease_angle']:.0f} deg{gaps})" if nc
                else f"no sharp creases (no edge over {st['crease_angle']:.0f} deg)") + copy
    if "typical_dihedral_deg" in st:
        note = f"no crease lines (the mesh is rough: typical edge angle {st['typical_dihedral_deg']:.0f} deg)"
    else:
        note = "no crease lines"
    return note + copy


classes = (MESH_OT_crestline_extract,)
