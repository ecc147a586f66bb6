"""Sparse linear algebra shared by every solver: the one place a backend is picked.

``solvers.SPDSolver`` factorises a sparse SPD matrix once (CHOLMOD through cholespy when
importable, else SuperLU) and back-substitutes many right-hand sides; ``cache.FactorCache``
keeps factorisations keyed by everything the matrix depends on, so a changed input is a miss
and a changed right-hand side a hit.
"""
