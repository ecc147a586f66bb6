"""Sidebar (N panel) tab "Crestline"."""

import bpy

from ..operators import deform, smooth
from ..operators.extract import OPTION_NAMES, extract_props


@smooth.smooth_props
@deform.deform_props
@extract_props
class CrestlineSettings(bpy.types.PropertyGroup):
    """Scene-level defaults that the sidebar buttons pass to the operators."""

    live: bpy.props.BoolProperty(
        name="Live", default=False,
        description="Re-deform the mesh on every edit of its feature curves (cached factorisation)")


class VIEW3D_PT_crestline_features(bpy.types.Panel):
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Crestline"
    bl_label = "Feature Lines"

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        s = context.scene.crestline
        for k in OPTION_NAMES:
            layout.prop(s, k)
        op = layout.operator("mesh.crestline_extract", icon="IPO_EASE_IN_OUT")
        for k in OPTION_NAMES:
            setattr(op, k, getattr(s, k))
        obj = context.active_object
        if obj is not None and obj.type == "MESH":
            from ..operators.feature_object import find_feature_object

            fo = find_feature_object(obj)
            if fo is not None:
                col = layout.column(align=True)
                col.label(text=f"{fo.name}: {len(fo.data.curves)} lines", icon="OUTLINER_OB_CURVES")


class VIEW3D_PT_crestline_deform(bpy.types.Panel):
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Crestline"
    bl_label = "Deform"

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        s = context.scene.crestline
        for k in deform.OPTION_NAMES:
            layout.prop(s, k)
        row = layout.row(align=True)
        op = row.operator("mesh.crestline_deform", icon="MOD_SIMPLEDEFORM")
        for k in deform.OPTION_NAMES:
            setattr(op, k, getattr(s, k))
        row.prop(s, "live", toggle=True, icon="PLAY" if not s.live else "PAUSE")


class VIEW3D_PT_crestline_smooth(bpy.types.Panel):
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Crestline"
    bl_label = "Smooth"
    bl_options = {"DEFAULT_CLOSED"}

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        s = context.scene.crestline
        for k in smooth.OPTION_NAMES:
            layout.prop(s, k)
        op = layout.operator("mesh.crestline_smooth", icon="MOD_SMOOTH")
        for k in smooth.OPTION_NAMES:
            setattr(op, k, getattr(s, k))
        ob = context.active_object
        if ob is not None and ob.type == "CURVES" and ob.mode == "EDIT":
            box = layout.box()
            box.label(text="Selected lines")
            box.operator("curves.crestline_set_smooth_weights")


classes = (CrestlineSettings, VIEW3D_PT_crestline_features, VIEW3D_PT_crestline_deform, VIEW3D_PT_crestline_smooth)


def register() -> None:
    for c in classes:
        bpy.utils.register_class(c)
    bpy.types.Scene.crestline = bpy.props.PointerProperty(type=CrestlineSettings)


def unregister() -> None:
    del bpy.types.Scene.crestline
    for c in reversed(classes):
        bpy.utils.unregister_class(c)
