"""Curvature and feature lines, with their bindings to the mesh and the regions they bound.

Enters: a prepared mesh. Leaves: principal curvatures and their derivatives from degree-4 jet
fits (``curvature``; Cazals & Pouget 2005), ridge and valley lines traced as zero crossings of
the extremalities, filtered by strength and sharpness (``ridges``; Hildebrandt et al. 2005,
Ohtake et al. 2004), every line point bound to a mesh edge (a, b, t) or a triangle
(``binding``), the face regions the lines cut the mesh into (``segmentation``; Zhou et al.
2011, §3.2) and the adjustments of a line's points (``adjust``; Zhou et al. 2011, Fig. 1).
Sharp creases are exact lines along mesh edges (``creases``); traced lines that only follow
the facets of a curved face are left out (``facets``), and the others straightened along
themselves (``wobble``); a noisy mesh is traced on a smoothed copy (``noisy``).
"""
