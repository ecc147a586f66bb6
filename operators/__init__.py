"""Blender operators: read Blender data, call core, write results, report.

Reading and writing Blender data lives in four modules every operator uses: ``mesh_io`` (the
mesh), ``feature_io`` (the feature object), ``shape_keys`` (results) and ``region_io`` (face
regions). The operator modules hold one stage each; ``live`` is the live preview handler.
"""

import bpy

from . import curvature_lines, curvature_regions, deform, extract, line_adjust, live, regions, restore, smooth

_classes = (*extract.classes, *deform.classes, *smooth.classes, *regions.classes, *line_adjust.classes,
            *curvature_lines.classes, *curvature_regions.classes, *restore.classes)


def menu_object(self, context):
    self.layout.separator()
    self.layout.operator(extract.MESH_OT_crestline_extract.bl_idname, icon="IPO_EASE_IN_OUT")
    self.layout.operator(deform.MESH_OT_crestline_deform.bl_idname, icon="MOD_SIMPLEDEFORM")
    self.layout.operator(smooth.MESH_OT_crestline_smooth.bl_idname, icon="MOD_SMOOTH")
    self.layout.operator(regions.MESH_OT_crestline_segment.bl_idname, icon="FACE_MAPS")
    if context.mode == "EDIT_MESH":
        self.layout.operator(regions.MESH_OT_crestline_select_region.bl_idname)
        for op in curvature_regions.REGION_OPS:
            self.layout.operator(op.bl_idname)
    self.layout.operator(restore.MESH_OT_crestline_restore_curvature.bl_idname)
    self.layout.operator(curvature_lines.MESH_OT_crestline_add_feature.bl_idname)


def menu_curves(self, context):
    self.layout.separator()
    self.layout.operator(deform.MESH_OT_crestline_deform.bl_idname, icon="MOD_SIMPLEDEFORM")
    self.layout.operator(smooth.CURVES_OT_crestline_set_smooth_weights.bl_idname, icon="MOD_SMOOTH")
    for op in line_adjust.ADJUSTMENTS:
        self.layout.operator(op.bl_idname)
    for op in curvature_lines.LINE_OPS:
        self.layout.operator(op.bl_idname)
    self.layout.operator(curvature_lines.MESH_OT_crestline_add_feature.bl_idname)


def register() -> None:
    for c in _classes:
        bpy.utils.register_class(c)
    bpy.types.VIEW3D_MT_object.append(menu_object)
    bpy.types.VIEW3D_MT_edit_mesh.append(menu_object)
    if hasattr(bpy.types, "VIEW3D_MT_edit_curves"):
        bpy.types.VIEW3D_MT_edit_curves.append(menu_curves)
    live.register()


def unregister() -> None:
    live.unregister()
    if hasattr(bpy.types, "VIEW3D_MT_edit_curves"):
        bpy.types.VIEW3D_MT_edit_curves.remove(menu_curves)
    bpy.types.VIEW3D_MT_edit_mesh.remove(menu_object)
    bpy.types.VIEW3D_MT_object.remove(menu_object)
    for c in reversed(_classes):
        bpy.utils.unregister_class(c)
