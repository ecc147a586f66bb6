"""Headless Blender never draws panels: draw them into a recording layout instead, so a wrong
property name or operator id fails here rather than in the user's sidebar."""

import bpy

import importlib

import pytest
from helpers import mesh_object

from samples import shapes


class RecordingLayout:
    def __init__(self, calls):
        self.calls = calls
        self.use_property_split = self.use_property_decorate = False

    def prop(self, data, name, **kw):
        assert hasattr(data, name), name
        self.calls.append(("prop", name))

    def operator(self, idname, **kw):
        mod, op = idname.split(".")
        getattr(getattr(bpy.ops, mod), op).get_rna_type()  # raises if unknown
        self.calls.append(("operator", idname))
        return type("Props", (), {})()

    def box(self, **kw):
        return RecordingLayout(self.calls)

    def label(self, **kw):
        self.calls.append(("label", kw.get("text")))

    def row(self, **kw):
        return RecordingLayout(self.calls)

    column = row


@pytest.mark.parametrize("active", ["none", "mesh", "features", "mesh_edit"])
def test_every_panel_draws(addon, active):
    if active != "none":
        ob = mesh_object("Egg", *shapes.ellipsoid(2000))
        bpy.ops.mesh.crestline_extract()
        bpy.ops.mesh.crestline_segment()
        if active == "features":
            bpy.context.view_layer.objects.active = bpy.data.objects["Egg Features"]
        if active == "mesh_edit":  # where the region tools are used: the region list must still draw
            bpy.ops.object.mode_set(mode="EDIT")
    panels = importlib.import_module(addon + ".panels")
    for cls in panels.classes:
        if not issubclass(cls, bpy.types.Panel):
            continue
        calls = []
        holder = type("P", (), {"layout": RecordingLayout(calls)})()
        cls.draw(holder, bpy.context)
        if getattr(cls, "bl_parent_id", ""):  # an options sub-panel: fields of its parent's operator
            assert calls and all(c[0] == "prop" for c in calls), cls.__name__
        else:
            assert any(c[0] == "operator" for c in calls), cls.__name__
        if active in ("mesh", "mesh_edit") and cls.__name__ == "VIEW3D_PT_crestline_features":
            assert any(c[0] == "label" and str(c[1]).endswith(" regions") for c in calls)  # the region list
    if active == "mesh_edit":
        bpy.ops.object.mode_set(mode="OBJECT")
    if active in ("mesh", "mesh_edit"):
        del ob
