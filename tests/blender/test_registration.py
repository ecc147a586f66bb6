import bpy

import addon_utils
import numpy as np
import pytest
from helpers import curve_attr, mesh_object

from samples import shapes


def test_addon_is_loaded_as_extension(addon):
    assert addon.startswith("bl_ext.")
    assert addon in {m.__name__ for m in addon_utils.modules()} or addon in bpy.context.preferences.addons
    assert bpy.ops.mesh.crestline_extract.get_rna_type().identifier == "MESH_OT_crestline_extract"
    assert hasattr(bpy.types.Scene, "crestline")


def test_extract_operator_headless_on_generated_mesh():
    V, F = shapes.ellipsoid(4000)
    ob = mesh_object("Egg", V, F)
    assert bpy.ops.mesh.crestline_extract() == {"FINISHED"}
    fo = bpy.data.objects["Egg Features"]
    assert fo.type == "CURVES" and fo.parent == ob and fo.data.surface == ob
    kinds = curve_attr(fo.data, "crest_kind", dtype=np.int8)
    assert list(kinds) == [0]  # one salient ridge, the z = 0 ellipse


def test_non_mesh_object_is_a_clear_error():
    cam = bpy.data.objects.new("Cam", bpy.data.cameras.new("Cam"))
    bpy.context.scene.collection.objects.link(cam)
    bpy.context.view_layer.objects.active = cam
    with pytest.raises(RuntimeError, match="camera object; Crestline needs a mesh"):
        bpy.ops.mesh.crestline_extract()


OPERATORS = [
    "mesh.crestline_extract", "mesh.crestline_deform", "mesh.crestline_smooth", "mesh.crestline_segment",
    "mesh.crestline_select_region", "mesh.crestline_sharpen", "mesh.crestline_blur", "mesh.crestline_erase",
    "mesh.crestline_region_flatten", "mesh.crestline_region_scale", "mesh.crestline_region_invert",
    "mesh.crestline_restore_curvature", "mesh.crestline_add_feature", "curves.crestline_straighten",
    "curves.crestline_planarize", "curves.crestline_circularize", "curves.crestline_smooth_line",
    "curves.crestline_set_smooth_weights",
]


@pytest.mark.parametrize("name", OPERATORS)
def test_scripting_contract_operator_is_registered_with_undo(name):
    mod, op = name.split(".")
    rna = getattr(getattr(bpy.ops, mod), op).get_rna_type()
    assert rna.identifier.endswith(op)
    cls = getattr(bpy.types, rna.identifier)
    assert {"REGISTER", "UNDO"} <= set(cls.bl_options)


def test_menus_carry_the_operators(addon):
    import importlib

    ops = importlib.import_module(addon + ".operators")
    assert ops.menu_object in bpy.types.VIEW3D_MT_object._dyn_ui_initialize()
    assert ops.menu_object in bpy.types.VIEW3D_MT_edit_mesh._dyn_ui_initialize()
    assert ops.menu_curves in bpy.types.VIEW3D_MT_edit_curves._dyn_ui_initialize()
