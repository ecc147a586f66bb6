"""The live preview: every edit of a feature object re-solves the deformation of its mesh
(depsgraph_update_post), reusing the cached factorisation."""

from __future__ import annotations

import bpy
from bpy.app.handlers import persistent

from ..core import CrestlineError
from ..core.linalg.cache import DEFAULT_CACHE
from . import feature_io
from .deform import OPTION_NAMES, run

# ---------------------------------------------------------------- live preview
_busy = False

LIVE_STATS = {"updates": 0, "errors": 0, "last_error": ""}

_last_positions: dict[str, int] = {}  # feature data name -> hash of the positions last solved

_live_anchors: dict = {}  # anchor vertices per (mesh, group, topology) while live

def _settings(scene):
    return getattr(scene, "crestline", None)

@persistent
def live_update(scene, depsgraph):
    """depsgraph_update_post: re-solve when a feature object of a live scene changed."""
    global _busy
    s = _settings(scene)
    if _busy or s is None or not s.live:
        return
    changed = set()
    for u in depsgraph.updates:
        idt = u.id.original if hasattr(u.id, "original") else u.id
        if isinstance(idt, bpy.types.Curves) and (u.is_updated_geometry or u.is_updated_transform):
            changed.add(idt.name)
    if not changed:
        return
    _busy = True
    try:
        for ob in scene.objects:
            if ob.type == "CURVES" and ob.get(feature_io.ROLE) and ob.data.name in changed:
                mesh_obj = ob.data.surface
                if mesh_obj is None:
                    continue
                sig = feature_io.positions_signature(ob.data)
                if _last_positions.get(ob.data.name) == sig:
                    continue  # selection or mode change: nothing moved since the last solve
                _last_positions[ob.data.name] = sig
                try:
                    run(bpy.context, mesh_obj, ob, {k: getattr(s, k) for k in OPTION_NAMES}, require_moved=False,
                        anchor_cache=_live_anchors)
                    LIVE_STATS["updates"] += 1
                except CrestlineError as ex:
                    LIVE_STATS["errors"] += 1
                    LIVE_STATS["last_error"] = str(ex)
    finally:
        _busy = False

def live_toggled(_settings, _context) -> None:
    """Toggling Live starts afresh: the anchor group and positions are read again."""
    _live_anchors.clear()
    _last_positions.clear()

@persistent
def on_load(*_args):
    DEFAULT_CACHE.clear()
    _last_positions.clear()
    _live_anchors.clear()
    arm_live()

def arm_live():
    if live_update not in bpy.app.handlers.depsgraph_update_post:
        bpy.app.handlers.depsgraph_update_post.append(live_update)

def disarm_live():
    while live_update in bpy.app.handlers.depsgraph_update_post:
        bpy.app.handlers.depsgraph_update_post.remove(live_update)

def register():
    arm_live()
    if on_load not in bpy.app.handlers.load_post:
        bpy.app.handlers.load_post.append(on_load)

def unregister():
    disarm_live()
    while on_load in bpy.app.handlers.load_post:
        bpy.app.handlers.load_post.remove(on_load)
    DEFAULT_CACHE.clear()
