"""Blender operators: read mesh data, call core, write results, report."""

import bpy

from . import extract

_classes = (*extract.classes,)


def menu_object(self, context):
    self.layout.separator()
    self.layout.operator(extract.MESH_OT_crestline_extract.bl_idname, icon="IPO_EASE_IN_OUT")


def register() -> None:
    for c in _classes:
        bpy.utils.register_class(c)
    bpy.types.VIEW3D_MT_object.append(menu_object)
    bpy.types.VIEW3D_MT_edit_mesh.append(menu_object)


def unregister() -> None:
    bpy.types.VIEW3D_MT_edit_mesh.remove(menu_object)
    bpy.types.VIEW3D_MT_object.remove(menu_object)
    for c in reversed(_classes):
        bpy.utils.unregister_class(c)
