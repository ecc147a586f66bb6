"""Meshes from files for the command: OBJ, OFF, PLY and STL through trimesh.

Vertices keep the file's order and precision (``process=False``); STL, which stores each
triangle's corners separately, has its equal corners merged so the triangles share edges.
Every failure is a :class:`MeshFileError` naming the file and what is wrong with it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .core.errors import MeshError

__all__ = ["SUFFIXES", "MeshFileError", "load_mesh"]

SUFFIXES = (".obj", ".off", ".ply", ".stl")


class MeshFileError(MeshError):
    """A mesh file that cannot be read: missing, empty, corrupt or of an unknown format."""


def load_mesh(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """(V (n, 3) float64, F (m, 3) int64) of the triangle mesh in ``path`` (polygons fan-split)."""
    import trimesh  # the command's dependency, never the extension's

    p = Path(path)
    suffix = p.suffix.lower()
    if suffix not in SUFFIXES:
        raise MeshFileError(f"{p.name}: unsupported format '{suffix}' (Crestline reads {', '.join(SUFFIXES)})")
    if not p.is_file():
        raise MeshFileError(f"{p}: no such file")
    if p.stat().st_size == 0:
        raise MeshFileError(f"{p.name}: the file is empty")
    try:
        mesh = trimesh.load(p, file_type=suffix[1:], process=False, force="mesh")
    except Exception as ex:  # trimesh raises whatever its parsers raise
        raise MeshFileError(f"{p.name}: not a readable {suffix[1:].upper()} file ({type(ex).__name__}: {ex})") from ex
    if not isinstance(mesh, trimesh.Trimesh):
        raise MeshFileError(f"{p.name}: holds no triangle mesh (found {type(mesh).__name__})")
    if suffix == ".stl":
        mesh.merge_vertices()
    V = np.asarray(mesh.vertices, dtype=np.float64)
    F = np.asarray(mesh.faces, dtype=np.int64).reshape(-1, 3)
    if len(F) == 0:
        raise MeshFileError(f"{p.name}: has no faces ({len(V)} vertices)")
    return V, F
