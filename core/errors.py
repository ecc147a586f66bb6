"""Exceptions raised by :mod:`core`; operators turn them into Blender reports."""

__all__ = [
    "CrestlineError",
    "OptionError",
    "InputError",
    "EmptyInputError",
    "IndexRangeError",
    "NonFiniteError",
    "FeatureDataError",
    "NoLinesError",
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


class InputError(CrestlineError, ValueError):
    """An array argument has the wrong shape, dtype or values; the message names it and the fix."""


class EmptyInputError(InputError):
    """An input that must have entries has none."""


class IndexRangeError(InputError):
    """Indices point outside the array they index."""


class NonFiniteError(InputError):
    """NaN or infinite values where positions or parameters are needed."""


class FeatureDataError(CrestlineError):
    """The feature lines' stored data is missing, of the wrong type or out of range."""


class NoLinesError(CrestlineError):
    """The operation needs feature lines and there are none."""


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
