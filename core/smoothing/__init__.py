"""Smoothing a noisy mesh while keeping its feature lines.

Enters: the mesh and the feature-line points with their bindings. Leaves: smoothed vertex
positions. ``ridge_constrained`` solves Hu et al. 2014's ``[L; wC] V = [lambda W; w c]`` (§V)
with a weak positional term (Nealen et al. 2006), plus the paper's baselines.
"""

from .ridge_constrained import PAPER_PRESET, SMOOTH_METHODS, SmoothResult, smooth_keeping_lines

__all__ = ["PAPER_PRESET", "SMOOTH_METHODS", "SmoothResult", "smooth_keeping_lines"]
