"""Read the feature object's per-point data into numpy (foreach_get only)."""

from __future__ import annotations

import bpy

import zlib

import numpy as np


def _attr(cv, name: str, width: int, dtype, key: str, default=None):
    a = cv.attributes.get(name)
    n = len(cv.points)
    if a is None:
        return default
    out = np.empty(n * width, dtype=dtype)
    a.data.foreach_get(key, out)
    return out.reshape(n, width) if width > 1 else out


def point_vectors(cv: bpy.types.Curves, name: str = "position") -> np.ndarray:
    """(n, 3) float64 per-point vectors (positions by default)."""
    return _attr(cv, name, 3, np.float32, "vector").astype(np.float64)


def set_point_vectors(cv: bpy.types.Curves, P: np.ndarray, name: str = "position") -> None:
    """Write (n, 3) per-point vectors (stored as float32) and tag the curves for redraw."""
    cv.attributes[name].data.foreach_set("vector", np.ascontiguousarray(P, dtype=np.float32).ravel())
    cv.update_tag()


def read_feature_points(cv: bpy.types.Curves) -> dict[str, np.ndarray]:
    """position, rest, edges, t and the curve index of every point of a Curves datablock.

    Points without a binding (added in Edit Mode) read as edge (0, 0), which core projects.
    """
    n = len(cv.points)
    pos = _attr(cv, "position", 3, np.float32, "vector").astype(np.float64)
    rest = _attr(cv, "crest_rest", 3, np.float32, "vector", default=pos.astype(np.float32)).astype(np.float64)
    edges = _attr(cv, "crest_edge", 2, np.int32, "value", default=np.zeros((n, 2), np.int32)).astype(np.int64)
    t = _attr(cv, "crest_t", 1, np.float32, "value", default=np.zeros(n, np.float32)).astype(np.float64)
    curve = np.repeat(np.arange(len(cv.curves)), np.diff(curve_offsets(cv)))
    return {"position": pos, "rest": rest, "edges": edges, "t": t, "curve_of_point": curve}


def curve_offsets(cv: bpy.types.Curves) -> np.ndarray:
    """(c + 1,) first point of every curve, then the point count."""
    offs = np.empty(len(cv.curves) + 1, dtype=np.int32)
    cv.curve_offset_data.foreach_get("value", offs)
    return offs


def curve_cyclic(cv: bpy.types.Curves) -> np.ndarray:
    """(c,) bool: closed curves."""
    cyc = np.zeros(len(cv.curves), bool)
    if "cyclic" in cv.attributes:
        cv.attributes["cyclic"].data.foreach_get("value", cyc)
    return cyc


def binding_signature(cv: bpy.types.Curves) -> str:
    """A stable hash (crc32, hex) of which mesh edges the curves cross: segmentation depends on
    this only, so a stored segmentation is current while it is unchanged."""
    pts = read_feature_points(cv)
    crc = zlib.crc32(curve_offsets(cv).tobytes())
    crc = zlib.crc32(pts["edges"].astype(np.int64).tobytes(), crc)
    return f"{crc:08x}"


def positions_signature(cv: bpy.types.Curves) -> int:
    """A hash of the point positions (detects real edits among depsgraph updates)."""
    pos = np.empty(len(cv.points) * 3, dtype=np.float32)
    cv.attributes["position"].data.foreach_get("vector", pos)
    return hash(pos.tobytes())
