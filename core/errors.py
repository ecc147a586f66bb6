"""Exceptions raised by :mod:`core`; operators turn them into Blender reports."""

__all__ = [
    "CrestlineError",
    "OptionError",
    "MeshError",
    "NonManifoldError",
    "DegenerateFaceError",
    "SolverError",
    "StaleFactorizationError",
]


class CrestlineError(Exception):
    """Base class: every error core raises on purpose derives from it."""


class OptionError(CrestlineError, ValueError):
    """An option is out of its valid range."""


class MeshError(CrestlineError):
    """The input mesh cannot be processed (empty, bad indices, no area...)."""


class NonManifoldError(MeshError):
    """Raised only where a method cannot treat non-manifold edges as boundaries."""


class DegenerateFaceError(MeshError):
    """Every face of the input is degenerate."""


class SolverError(CrestlineError):
    """A linear or non-linear solve failed."""


class StaleFactorizationError(SolverError):
    """A cached factorisation was used for a different system than it was built for."""
