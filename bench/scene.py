"""Blender scenes the benchmarks share (imported by the bench scripts beside it)."""

from __future__ import annotations

import bpy

from samples import shapes


def two_bumps_object(vertices: int, name: str = "Bumps") -> bpy.types.Object:
    """A fresh file with one active mesh object: two Gaussian bumps on a disc of ``vertices``."""
    bpy.ops.wm.read_homefile(use_empty=True)
    V, F = shapes.gaussian_bump(vertices, 0.3, 0.18, 1.6, centres=((-0.7, 0), (0.7, 0)))
    me = bpy.data.meshes.new(name)
    me.from_pydata(V.tolist(), [], F.tolist())
    ob = bpy.data.objects.new(name, me)
    bpy.context.scene.collection.objects.link(ob)
    bpy.context.view_layer.objects.active = ob
    return ob
