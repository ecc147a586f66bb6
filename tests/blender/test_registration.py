import bpy

import addon_utils
import numpy as np
import pytest
from helpers import curve_attr, mesh_object

from core import shapes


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
