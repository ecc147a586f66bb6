"""Smoothing a noisy mesh while keeping its feature lines.

Enters: the mesh and the feature-line points with their bindings. Leaves: smoothed vertex
positions. ``normal_filter`` (the default) filters the face normals bilaterally (Zheng et al.
2011) without averaging across a feature line, then moves the vertices to them (Sun et al.
2007); ``ridge_constrained`` holds the entry point and Hu et al. 2014's ``[L; wC] V =
[lambda W; w c]`` (§V) with a weak positional term (Nealen et al. 2006), plus the baselines.
"""

from .ridge_constrained import PAPER_PRESET, SMOOTH_METHODS, SmoothResult, smooth_keeping_lines

__all__ = ["PAPER_PRESET", "SMOOTH_METHODS", "SmoothResult", "smooth_keeping_lines"]
