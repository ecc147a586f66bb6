"""The extraction options of the command: the operator's names, the core's defaults.

One source of truth: names, defaults and allowed values come from the signature of
``core.extract_feature_lines`` (the operator's properties are tested to agree with it).
"""

from __future__ import annotations

import argparse
import inspect

from .core import extract_feature_lines
from .core.lines.curvature import MAX_NEIGHBOURS, MIN_NEIGHBOURS

__all__ = ["MODES", "OPTION_NAMES", "add_arguments", "defaults", "from_namespace", "to_core"]

#: the options the Extract operator shows, in its order
OPTION_NAMES = ("mode", "neighbours", "smoothing", "min_strength", "min_sharpness", "min_length",
                "min_mean_sharpness", "creases", "crease_angle", "denoise")
MODES = ("salient", "ridges", "valleys", "both", "all")
CREASE_CHOICES = {"auto": "auto", "on": True, "off": False}

_HELP = {
    "mode": "which extremality lines: salient ridges and valleys (default), ridges, valleys, "
            "both (salient or not), all (hyperbolic lines too)",
    "neighbours": f"vertices per local jet fit, {MIN_NEIGHBOURS}-{MAX_NEIGHBOURS}; raise it on noisy meshes",
    "smoothing": "Laplacian smoothing passes on the extremality (noisy meshes)",
    "min_strength": "minimum line strength (integral of |curvature| along it)",
    "min_sharpness": "minimum scale-free sharpness (CGAL's definition)",
    "min_length": "minimum line length in mean edge lengths",
    "min_mean_sharpness": "minimum sharpness per scale-free length",
    "creases": "sharp creases as exact lines along mesh edges: auto (CAD-clean meshes only), on, off",
    "crease_angle": "dihedral angle in degrees above which an edge is a crease",
    "denoise": "trace the lines on a feature-preserving smoothed copy: auto (noisy meshes only), on, off",
}


def defaults() -> dict:
    """Option name -> default, read from ``extract_feature_lines``'s signature (creases as a word)."""
    sig = inspect.signature(extract_feature_lines).parameters
    out = {name: sig[name].default for name in OPTION_NAMES}
    for name in ("creases", "denoise"):
        out[name] = {v: k for k, v in CREASE_CHOICES.items()}[out[name]]
    return out


def _neighbours(text: str) -> int:
    k = int(text)
    if not MIN_NEIGHBOURS <= k <= MAX_NEIGHBOURS:
        raise argparse.ArgumentTypeError(f"must be between {MIN_NEIGHBOURS} and {MAX_NEIGHBOURS}, not {k}")
    return k


def _non_negative(kind):
    def parse(text: str):
        x = kind(text)
        if not x >= 0:
            raise argparse.ArgumentTypeError(f"must be >= 0, not {text}")
        return x
    return parse


def _angle(text: str) -> float:
    a = float(text)
    if not 1.0 <= a <= 179.0:
        raise argparse.ArgumentTypeError(f"must be between 1 and 179 degrees, not {text}")
    return a


_TYPES = {"neighbours": _neighbours, "smoothing": _non_negative(int), "crease_angle": _angle}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """``--mode``, ``--neighbours``, ... ``--crease-angle`` with the core's defaults."""
    group = parser.add_argument_group("extraction options (the Extract Feature Lines operator's)")
    for name, default in defaults().items():
        flag = "--" + name.replace("_", "-")
        kw = dict(default=default, help=f"{_HELP[name]} (default: {default})")
        if name == "mode":
            kw["choices"] = MODES
        elif name in ("creases", "denoise"):
            kw["choices"] = tuple(CREASE_CHOICES)
        else:
            kw["type"] = _TYPES.get(name, _non_negative(float))
        group.add_argument(flag, dest=name, **kw)


def from_namespace(ns: argparse.Namespace) -> dict:
    """The options as a plain dict (JSON-ready: what the lines file records and hashes)."""
    return {name: getattr(ns, name) for name in OPTION_NAMES}


def to_core(options: dict) -> dict:
    """Keyword arguments for ``extract_feature_lines``."""
    out = dict(options)
    for name in ("creases", "denoise"):
        out[name] = CREASE_CHOICES[out[name]]
    return out
