"""Shared operator plumbing: option sets declared once, scene defaults copied on invoke."""

from __future__ import annotations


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
        return context.active_object is not None

    def invoke(self, context, event):
        s = getattr(context.scene, "crestline", None)
        if s is not None:
            for k in self.option_names:
                if not self.properties.is_property_set(k):
                    setattr(self, k, getattr(s, k))
        return self.execute(context)
