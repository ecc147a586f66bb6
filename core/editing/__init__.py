"""Curvature-domain editing: prescribe principal curvatures, let the shape follow.

Enters: the mesh (current and reference shapes), feature lines or regions, an edit. Leaves:
new vertex positions with solver diagnostics (converged, fold-overs, worst angle, pin forces).
``tensor`` holds the differentiable normal-cycle curvatures (Cohen-Steiner & Morvan 2003),
``engine`` the optimisation of prescribed curvatures + conformal energy + positional
constraints (Eigensatz, Sumner & Pauly 2008; Zhou et al. 2011, eq. 4-7), and on it ``lines``
(sharpen, blur, erase, add a feature; §3.1), ``regions`` (flatten, scale, invert a region
bounded by lines; §3.2) and ``restore`` (the curvature of the mesh before a deformation; §3.3).
"""
