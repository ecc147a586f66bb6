"""Blender scenes the benchmarks share (imported by the bench scripts beside it, which put
``scripts/`` on the path: the object is built as the demo builds its sample)."""

from __future__ import annotations

import bpy

from demo import mesh_object

from samples import shapes


def two_bumps_object(vertices: int, name: str = "Bumps") -> bpy.types.Object:
    """A fresh file with one active mesh object: two Gaussian bumps on a disc of ``vertices``."""
    bpy.ops.wm.read_homefile(use_empty=True)
    V, F = shapes.gaussian_bump(vertices, 0.3, 0.18, 1.6, centres=((-0.7, 0), (0.7, 0)))
    return mesh_object(name, V, F)
