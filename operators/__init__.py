"""Blender operators: read Blender data, call core, write results, report.

Reading and writing Blender data lives in four modules every operator uses: ``mesh_io`` (the
mesh), ``feature_io`` (the feature object), ``shape_keys`` (results) and ``region_io`` (face
regions). The operator modules hold one stage each; ``live`` is the live preview handler.
"""

import bpy

from . import curvature_lines, curvature_regions, deform, extract, line_adjust, live, regions, restore, smooth

_classes = (*extract.classes, *deform.classes, *smooth.classes, *regions.classes, *line_adjust.classes,
            *curvature_lines.classes, *curvature_regions.classes, *restore.classes)


class VIEW3D_MT_crestline(bpy.types.Menu):
    """Crestline's operators on meshes (Object and Edit Mesh menus, their right-click menus)"""

    bl_idname = "VIEW3D_MT_crestline"
    bl_label = "Crestline"

    def draw(self, context):
        layout = self.layout
        layout.operator(extract.MESH_OT_crestline_extract.bl_idname, icon="IPO_EASE_IN_OUT")
        layout.operator(deform.MESH_OT_crestline_deform.bl_idname, icon="MOD_SIMPLEDEFORM")
        layout.operator(smooth.MESH_OT_crestline_smooth.bl_idname, icon="MOD_SMOOTH")
        layout.separator()
        layout.operator(regions.MESH_OT_crestline_segment.bl_idname, icon="FACE_MAPS")
        if context.mode == "EDIT_MESH":
            layout.operator(regions.MESH_OT_crestline_select_region.bl_idname)
            for op in curvature_regions.REGION_OPS:
                layout.operator(op.bl_idname)
        layout.separator()
        layout.operator(restore.MESH_OT_crestline_restore_curvature.bl_idname)
        layout.operator(curvature_lines.MESH_OT_crestline_add_feature.bl_idname)


class VIEW3D_MT_crestline_curves(bpy.types.Menu):
    """Crestline's operators on the feature curves (Edit Curves menu and its right-click menu)"""

    bl_idname = "VIEW3D_MT_crestline_curves"
    bl_label = "Crestline"

    def draw(self, context):
        layout = self.layout
        layout.operator(deform.MESH_OT_crestline_deform.bl_idname, icon="MOD_SIMPLEDEFORM")
        layout.operator(smooth.CURVES_OT_crestline_set_smooth_weights.bl_idname, icon="MOD_SMOOTH")
        layout.separator()
        for op in line_adjust.ADJUSTMENTS:
            layout.operator(op.bl_idname)
        layout.separator()
        for op in curvature_lines.LINE_OPS:
            layout.operator(op.bl_idname)
        layout.operator(curvature_lines.MESH_OT_crestline_add_feature.bl_idname)


def menu_object(self, context):
    self.layout.separator()
    self.layout.menu(VIEW3D_MT_crestline.bl_idname)


def menu_curves(self, context):
    self.layout.separator()
    self.layout.menu(VIEW3D_MT_crestline_curves.bl_idname)


#: Blender's menus that get the Crestline submenu: (menu type name, draw function)
MENUS = (("VIEW3D_MT_object", menu_object), ("VIEW3D_MT_edit_mesh", menu_object),
         ("VIEW3D_MT_object_context_menu", menu_object), ("VIEW3D_MT_edit_mesh_context_menu", menu_object),
         ("VIEW3D_MT_edit_curves", menu_curves), ("VIEW3D_MT_edit_curves_context_menu", menu_curves))


def register() -> None:
    for c in (*_classes, VIEW3D_MT_crestline, VIEW3D_MT_crestline_curves):
        bpy.utils.register_class(c)
    for name, fn in MENUS:
        if hasattr(bpy.types, name):  # the Edit Curves context menu is newer than 4.2
            getattr(bpy.types, name).append(fn)
    live.register()


def unregister() -> None:
    live.unregister()
    for name, fn in MENUS:
        if hasattr(bpy.types, name):
            getattr(bpy.types, name).remove(fn)
    for c in reversed((*_classes, VIEW3D_MT_crestline, VIEW3D_MT_crestline_curves)):
        bpy.utils.unregister_class(c)
