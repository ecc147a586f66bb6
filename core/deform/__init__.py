"""Deformation: the mesh follows its edited feature curves.

Enters: the mesh, the feature curves' current and rest points with their bindings. Leaves:
deformed vertex positions. ``constraints`` turns curve points into handle and anchor rows,
``deformers`` holds Laplacian editing (Sorkine et al. 2004; uniform and cotangent weights, soft
or hard constraints) and As-Rigid-As-Possible (Sorkine & Alexa 2007) on one factorisation,
``rotations`` the batched closest rotations of ARAP's local step, and ``job`` one request as the
operator and the live preview issue it, through the factorisation cache.
"""
