"""Blender operators: read mesh data, call core, write results, report."""

import bpy

from . import curvature_edit, deform, extract, regions_lines, smooth

_classes = (*extract.classes, *deform.classes, *smooth.classes, *regions_lines.classes, *curvature_edit.classes)


def menu_object(self, context):
    self.layout.separator()
    self.layout.operator(extract.MESH_OT_crestline_extract.bl_idname, icon="IPO_EASE_IN_OUT")
    self.layout.operator(deform.MESH_OT_crestline_deform.bl_idname, icon="MOD_SIMPLEDEFORM")
    self.layout.operator(smooth.MESH_OT_crestline_smooth.bl_idname, icon="MOD_SMOOTH")
    self.layout.operator(regions_lines.MESH_OT_crestline_segment.bl_idname, icon="FACE_MAPS")
    if context.mode == "EDIT_MESH":
        self.layout.operator(regions_lines.MESH_OT_crestline_select_region.bl_idname)
        for op in curvature_edit.REGION_OPS:
            self.layout.operator(op.bl_idname)
    self.layout.operator(curvature_edit.MESH_OT_crestline_restore_curvature.bl_idname)
    self.layout.operator(curvature_edit.MESH_OT_crestline_add_feature.bl_idname)


def menu_curves(self, context):
    self.layout.separator()
    self.layout.operator(deform.MESH_OT_crestline_deform.bl_idname, icon="MOD_SIMPLEDEFORM")
    self.layout.operator(smooth.CURVES_OT_crestline_set_smooth_weights.bl_idname, icon="MOD_SMOOTH")
    for op in regions_lines.ADJUSTMENTS:
        self.layout.operator(op.bl_idname)
    for op in curvature_edit.LINE_OPS:
        self.layout.operator(op.bl_idname)
    self.layout.operator(curvature_edit.MESH_OT_crestline_add_feature.bl_idname)


def register() -> None:
    for c in _classes:
        bpy.utils.register_class(c)
    bpy.types.VIEW3D_MT_object.append(menu_object)
    bpy.types.VIEW3D_MT_edit_mesh.append(menu_object)
    if hasattr(bpy.types, "VIEW3D_MT_edit_curves"):
        bpy.types.VIEW3D_MT_edit_curves.append(menu_curves)
    deform.register()


def unregister() -> None:
    deform.unregister()
    if hasattr(bpy.types, "VIEW3D_MT_edit_curves"):
        bpy.types.VIEW3D_MT_edit_curves.remove(menu_curves)
    bpy.types.VIEW3D_MT_edit_mesh.remove(menu_object)
    bpy.types.VIEW3D_MT_object.remove(menu_object)
    for c in reversed(_classes):
        bpy.utils.unregister_class(c)
