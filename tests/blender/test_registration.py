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
    with pytest.raises(RuntimeError, match="poll"):  # greyed out, with the reason as the poll message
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
    for menu in ("VIEW3D_MT_object", "VIEW3D_MT_edit_mesh", "VIEW3D_MT_object_context_menu",
                 "VIEW3D_MT_edit_mesh_context_menu"):
        assert ops.menu_object in getattr(bpy.types, menu)._dyn_ui_initialize(), menu
    assert ops.menu_curves in bpy.types.VIEW3D_MT_edit_curves._dyn_ui_initialize()
    # one Crestline submenu each, holding the operators (not a flat list in Blender's menus)
    assert hasattr(bpy.types, "VIEW3D_MT_crestline") and hasattr(bpy.types, "VIEW3D_MT_crestline_curves")
    from types import SimpleNamespace

    class Layout:  # records what a menu's draw puts in it
        def __init__(self):
            self.ops = []

        def operator(self, idname, **_kw):
            self.ops.append(idname)

        def separator(self):
            pass

    drawn = set()
    for menu, mode in ((ops.VIEW3D_MT_crestline, "EDIT_MESH"), (ops.VIEW3D_MT_crestline_curves, "EDIT_CURVES")):
        fake = SimpleNamespace(layout=Layout())
        menu.draw(fake, SimpleNamespace(mode=mode))
        drawn |= set(fake.layout.ops)
    assert set(OPERATORS) <= drawn, sorted(set(OPERATORS) - drawn)


@pytest.mark.parametrize("name", OPERATORS)
def test_every_operator_is_greyed_out_with_a_camera_active(name):
    cam = bpy.data.objects.new("Cam", bpy.data.cameras.new("Cam"))
    bpy.context.scene.collection.objects.link(cam)
    bpy.context.view_layer.objects.active = cam
    mod, op = name.split(".")
    assert getattr(getattr(bpy.ops, mod), op).poll() is False


def test_register_unregister_register_leaves_one_handler_and_nothing_behind(addon):
    import addon_utils

    def ours(handlers):
        return [f for f in handlers if getattr(f, "__module__", "").startswith(addon)]

    addon_utils.disable(addon, default_set=False)
    try:
        assert ours(bpy.app.handlers.depsgraph_update_post) == [] and ours(bpy.app.handlers.load_post) == []
        assert not hasattr(bpy.types.Scene, "crestline") and not hasattr(bpy.types.Object, "crestline_region")
        assert not hasattr(bpy.types, "VIEW3D_MT_crestline") and not hasattr(bpy.types, "MESH_OT_crestline_extract")
    finally:
        addon_utils.enable(addon, default_set=False)
    assert len(ours(bpy.app.handlers.depsgraph_update_post)) == 1
    assert len(ours(bpy.app.handlers.load_post)) == 1
    assert hasattr(bpy.types.Scene, "crestline") and bpy.ops.mesh.crestline_extract.poll() in (True, False)
    assert hasattr(bpy.types.Object, "crestline_region")
