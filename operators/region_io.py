"""The face regions of a mesh (Segment by Feature Lines): the ``crest_region`` face attribute and
the signature of the lines it came from."""

from __future__ import annotations

import numpy as np

from . import feature_io, mesh_io

REGION_ATTR = "crest_region"

REGION_KEY = "crest_region_lines"  # mesh property: the lines' binding signature the regions came from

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
        me.update()

def regions_current(mesh_obj, fo) -> bool:
    """The stored regions were computed from the feature object's current lines."""
    me = mesh_obj.data
    return REGION_ATTR in me.attributes and me.get(REGION_KEY) == feature_io.binding_signature(fo.data)
