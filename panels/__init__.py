"""Sidebar (N panel) tab "Crestline"."""

import bpy

from ..operators import deform, feature_io, live, region_io, regions, smooth
from ..operators.extract import OPTION_NAMES, extract_props


@smooth.smooth_props
@deform.deform_props
@extract_props
class CrestlineSettings(bpy.types.PropertyGroup):
    """Scene-level defaults that the sidebar buttons pass to the operators."""

    live: bpy.props.BoolProperty(
        name="Live", default=False, update=live.live_toggled,
        description="Re-deform the mesh on every edit of its feature curves (cached factorisation); the "
                    "anchor group is read when Live is switched on")


def draw_fields(layout, settings, names) -> None:
    layout.use_property_split = True
    layout.use_property_decorate = False
    for k in names:
        layout.prop(settings, k)


def operator_with(layout, idname: str, icon: str, settings, names):
    """An operator button that carries the sidebar's option values."""
    op = layout.operator(idname, icon=icon)
    for k in names:
        setattr(op, k, getattr(settings, k))
    return op


def draw_regions(layout, obj, limit: int = 8) -> None:
    """The mesh's regions (face attribute crest_region), largest first, with select buttons."""
    import numpy as np

    sizes = region_io.region_sizes(obj)
    if sizes is None:
        return
    box = layout.box()
    box.label(text=f"{len(sizes)} regions", icon="FACE_MAPS")
    fo = feature_io.find_feature_object(obj)
    if fo is not None and not region_io.regions_current(obj, fo):
        box.label(text="The lines changed: segment again", icon="ERROR")
    picked = getattr(obj, "crestline_region", -1)
    for r in np.argsort(-sizes)[:limit]:
        row = box.row(align=True)
        op = row.operator("mesh.crestline_pick_region", text=f"Region {r}: {sizes[r]} faces", depress=bool(r == picked))
        op.region = int(r)
        op = row.operator("mesh.crestline_select_region", text="", icon="RESTRICT_SELECT_OFF")
        op.region = int(r)


class VIEW3D_PT_crestline_features(bpy.types.Panel):
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Crestline"
    bl_label = "Feature Lines"

    def draw(self, context):
        layout = self.layout
        operator_with(layout, "mesh.crestline_extract", "IPO_EASE_IN_OUT", context.scene.crestline, OPTION_NAMES)
        obj = context.active_object
        if obj is not None and obj.type == "MESH":
            fo = feature_io.find_feature_object(obj)
            if fo is not None:
                col = layout.column(align=True)
                col.label(text=f"{fo.name}: {len(fo.data.curves)} lines", icon="OUTLINER_OB_CURVES")
                col.operator("mesh.crestline_segment", icon="FACE_MAPS")
            draw_regions(layout, obj)


class VIEW3D_PT_crestline_deform(bpy.types.Panel):
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Crestline"
    bl_label = "Deform"

    def draw(self, context):
        layout = self.layout
        s = context.scene.crestline
        row = layout.row(align=True)
        operator_with(row, "mesh.crestline_deform", "MOD_SIMPLEDEFORM", s, deform.OPTION_NAMES)
        row.prop(s, "live", toggle=True, icon="PLAY" if not s.live else "PAUSE")
        ob = context.active_object
        fo = ob if ob is not None and ob.type == "CURVES" and ob.get(feature_io.ROLE) else (
            feature_io.find_feature_object(ob) if ob is not None and ob.type == "MESH" else None)
        st = live.status_text(fo)
        if st is not None:
            layout.label(text=st[1], icon="INFO" if st[0] else "ERROR")


class VIEW3D_PT_crestline_smooth(bpy.types.Panel):
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Crestline"
    bl_label = "Smooth"
    bl_options = {"DEFAULT_CLOSED"}

    def draw(self, context):
        layout = self.layout
        operator_with(layout, "mesh.crestline_smooth", "MOD_SMOOTH", context.scene.crestline, smooth.OPTION_NAMES)
        ob = context.active_object
        if ob is not None and ob.type == "CURVES" and ob.mode == "EDIT":
            box = layout.box()
            box.label(text="Selected lines")
            box.operator("curves.crestline_set_smooth_weights")


class VIEW3D_PT_crestline_curvature(bpy.types.Panel):
    """Curvature edits on the "Crestline" shape key; options in each operator's redo panel."""

    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Crestline"
    bl_label = "Curvature"
    bl_options = {"DEFAULT_CLOSED"}

    def draw(self, context):
        layout = self.layout
        col = layout.column(align=True)
        col.label(text="Selected lines")
        row = col.row(align=True)
        row.operator("mesh.crestline_sharpen", text="Sharpen")
        row.operator("mesh.crestline_blur", text="Blur")
        row.operator("mesh.crestline_erase", text="Erase")
        col.operator("mesh.crestline_add_feature", icon="ADD")
        col = layout.column(align=True)
        region, what = regions.region_target(context.active_object)
        col.label(text=what)
        row = col.row(align=True)
        for idname, text in (("flatten", "Flatten"), ("scale", "Scale"), ("invert", "Invert")):
            row.operator(f"mesh.crestline_region_{idname}", text=text).region = region
        layout.operator("mesh.crestline_restore_curvature", icon="LOOP_BACK")
        col = layout.column(align=True)
        col.label(text="Line adjustments (then deform)")
        row = col.row(align=True)
        row.operator("curves.crestline_straighten", text="Straighten")
        row.operator("curves.crestline_planarize", text="Planarize")
        row = col.row(align=True)
        row.operator("curves.crestline_circularize", text="Circularize")
        row.operator("curves.crestline_smooth_line", text="Smooth")


def _options_panel(parent, names, label="Options"):
    """A closed sub-panel holding a panel's options as fields (the parent keeps the button)."""

    class _Options(bpy.types.Panel):
        bl_space_type = "VIEW_3D"
        bl_region_type = "UI"
        bl_category = "Crestline"
        bl_label = label
        bl_parent_id = parent.__name__
        bl_options = {"DEFAULT_CLOSED"}

        def draw(self, context):
            draw_fields(self.layout, context.scene.crestline, names)

    _Options.__name__ = f"{parent.__name__}_options"
    return _Options


VIEW3D_PT_crestline_features_options = _options_panel(VIEW3D_PT_crestline_features, OPTION_NAMES)
VIEW3D_PT_crestline_deform_options = _options_panel(VIEW3D_PT_crestline_deform, deform.OPTION_NAMES)
VIEW3D_PT_crestline_smooth_options = _options_panel(VIEW3D_PT_crestline_smooth, smooth.OPTION_NAMES)

classes = (CrestlineSettings, VIEW3D_PT_crestline_features, VIEW3D_PT_crestline_features_options,
           VIEW3D_PT_crestline_deform, VIEW3D_PT_crestline_deform_options, VIEW3D_PT_crestline_smooth,
           VIEW3D_PT_crestline_smooth_options, VIEW3D_PT_crestline_curvature)


def register() -> None:
    for c in classes:
        bpy.utils.register_class(c)
    bpy.types.Scene.crestline = bpy.props.PointerProperty(type=CrestlineSettings)
    bpy.types.Object.crestline_region = bpy.props.IntProperty(
        name="Picked Region", default=-1, min=-1, description="The region the sidebar's region edits act on in "
        "Object Mode (-1: none; in Edit Mode they act on the selected faces' regions)")


def unregister() -> None:
    del bpy.types.Object.crestline_region
    del bpy.types.Scene.crestline
    for c in reversed(classes):
        bpy.utils.unregister_class(c)
