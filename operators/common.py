"""Shared operator plumbing: option sets declared once, scene defaults copied on invoke, polls."""

from __future__ import annotations

ROLE = "crestline_features"  # custom property marking a feature object (as feature_io.ROLE)


def _say(cls, text: str) -> bool:
    if hasattr(cls, "poll_message_set"):
        cls.poll_message_set(text)
    return False


def poll_mesh(cls, context) -> bool:
    """Active object is a mesh."""
    ob = context.active_object
    return (ob is not None and ob.type == "MESH") or _say(cls, "Select a mesh object")


def poll_lines(cls, context) -> bool:
    """Active object is a mesh (with feature lines, checked when run) or a feature object."""
    ob = context.active_object
    if ob is not None and (ob.type == "MESH" or (ob.type == "CURVES" and ob.get(ROLE))):
        return True
    return _say(cls, "Select a mesh with feature lines, or its feature object")


def poll_curves(cls, context) -> bool:
    """Active object is a Curves object."""
    ob = context.active_object
    return (ob is not None and ob.type == "CURVES") or _say(cls, "Select the feature curves (a Curves object)")


def with_props(props: dict):
    """Class decorator adding bpy property annotations (one option set, used by an operator
    and by the scene settings the sidebar shows)."""

    def deco(cls):
        ann = dict(cls.__dict__.get("__annotations__", {}))
        ann.update(props)
        cls.__annotations__ = ann
        return cls

    return deco


class SceneDefaults:
    """Mixin: ``invoke`` takes unset options from ``scene.crestline`` (the sidebar's values);
    scripts calling the operator directly get its own defaults."""

    option_names: tuple[str, ...] = ()

    @classmethod
    def poll(cls, context):
        return poll_lines(cls, context)

    def take_scene_defaults(self, context) -> None:
        s = getattr(context.scene, "crestline", None)
        if s is not None:
            for k in self.option_names:
                if not self.properties.is_property_set(k):
                    setattr(self, k, getattr(s, k))

    def invoke(self, context, event):
        self.take_scene_defaults(context)
        return self.execute(context)
