"""The face regions of a mesh (Segment by Feature Lines): the ``crest_region`` face attribute and
the signature of the lines it came from."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from . import feature_io, mesh_io

REGION_ATTR = "crest_region"

REGION_KEY = "crest_region_lines"  # mesh property: the lines' binding signature the regions came from
SIZES_KEY = "crest_region_sizes"  # mesh property: faces per region (readable in Edit Mode, for the panel)


def write_regions(mesh_obj, fo, poly_region: np.ndarray) -> None:
    """Store the face regions (INT face attribute) with the signature of the lines they come from."""
    me = mesh_obj.data
    with mesh_io.outside_edit_mode(mesh_obj):
        a = me.attributes.get(REGION_ATTR)
        if a is not None and (a.domain != "FACE" or a.data_type != "INT"):
            me.attributes.remove(a)
            a = None
        if a is None:
            a = me.attributes.new(REGION_ATTR, "INT", "FACE")
        a.data.foreach_set("value", poly_region.astype(np.int32))
        me[REGION_KEY] = feature_io.binding_signature(fo.data)
        me[SIZES_KEY] = np.bincount(poly_region[poly_region >= 0]).astype(np.int32).tolist()
        me.update()


def region_sizes(mesh_obj) -> np.ndarray | None:
    """(r,) faces per region as last written (works in Edit Mode, where face attributes cannot be
    read), or None when there are no regions."""
    me = mesh_obj.data
    if REGION_ATTR not in me.attributes:
        return None
    sizes = me.get(SIZES_KEY)
    if sizes is None:  # regions written by an older version: count them (Object Mode only)
        reg = read_regions(mesh_obj)
        return None if reg is None else np.bincount(reg[reg >= 0])
    return np.asarray(list(sizes), np.int64)


def regions_current(mesh_obj, fo) -> bool:
    """The stored regions were computed from the feature object's current lines."""
    me = mesh_obj.data
    return REGION_ATTR in me.attributes and me.get(REGION_KEY) == feature_io.binding_signature(fo.data)


def read_regions(mesh_obj) -> np.ndarray | None:
    """(P,) int region label of every face, or None when the mesh has no (valid) regions."""
    me = mesh_obj.data
    a = me.attributes.get(REGION_ATTR)
    if a is None or a.domain != "FACE" or a.data_type != "INT":
        return None
    if len(a.data) != len(me.polygons):  # Edit Mode: the attribute's data is not available
        return None
    reg = np.empty(len(me.polygons), np.int32)
    if len(reg):
        a.data.foreach_get("value", reg)
    return reg.astype(np.int64)


def regions_for(mesh_obj, fo, segment: Callable[[], np.ndarray]) -> tuple[np.ndarray, bool]:
    """((P,) region of every face, whether ``segment()`` made them now): the stored regions while
    they come from the feature object's current lines, so an edit acts on the regions the panel
    lists, as segmented with the options the user chose; else ``segment()`` (Object Mode)."""
    if regions_current(mesh_obj, fo):
        reg = read_regions(mesh_obj)
        if reg is not None:
            return reg, False
    return segment(), True
