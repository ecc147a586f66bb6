# SPDX-License-Identifier: GPL-3.0-or-later
"""Crestline: feature-line-driven mesh editing. Registration only; see core/ for the maths."""

from . import operators, panels

_modules = (operators, panels)


def register() -> None:
    for m in _modules:
        m.register()


def unregister() -> None:
    for m in reversed(_modules):
        m.unregister()
