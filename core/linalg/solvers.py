"""The one place a sparse SPD backend is picked: cholespy (CHOLMOD) when importable, else
scipy's SuperLU configured for symmetric matrices. Factorise once; solve many right-hand sides."""

from __future__ import annotations

import hashlib
import time

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..errors import SolverError, StaleFactorizationError

__all__ = ["SPDSolver", "available_backends", "array_key"]

try:  # pragma: no cover - depends on the environment
    import cholespy as _cholespy
except Exception:  # noqa: BLE001 - any import failure means "not available"
    _cholespy = None


def available_backends() -> list[str]:
    return (["cholespy"] if _cholespy is not None else []) + ["splu"]


def array_key(*arrays) -> str:
    """A short content hash of arrays and scalars (for cache keys)."""
    h = hashlib.blake2b(digest_size=12)
    for a in arrays:
        if isinstance(a, np.ndarray):
            h.update(str(a.dtype).encode() + str(a.shape).encode())
            h.update(np.ascontiguousarray(a).tobytes())
        else:
            h.update(repr(a).encode())
    return h.hexdigest()


class SPDSolver:
    """Factorisation of a sparse symmetric positive-definite (n, n) matrix.

    ``backend``: "auto" (cholespy if importable, else "splu"), "cholespy" or "splu". SuperLU is
    configured for SPD input: ``permc_spec='MMD_AT_PLUS_A', diag_pivot_thresh=0,
    SymmetricMode`` (2-3x faster than scipy's default COLAMD ordering on Laplacian systems).
    """

    def __init__(self, A: sp.spmatrix, *, backend: str = "auto", key: str = ""):
        A = sp.csr_matrix(A)
        if A.shape[0] != A.shape[1]:
            raise SolverError(f"matrix is {A.shape}, not square")
        self.n = A.shape[0]
        self.key = key
        self.A = A
        if backend == "auto":
            backend = available_backends()[0]
        if backend == "cholespy" and _cholespy is None:
            raise SolverError("cholespy is not installed; use backend='splu'")
        self.backend = backend
        t = time.perf_counter()
        if backend == "cholespy":
            C = A.tocoo()
            try:
                self._f = _cholespy.CholeskySolverD(self.n, C.row.astype(np.int32), C.col.astype(np.int32),
                                                    C.data.astype(np.float64), _cholespy.MatrixType.COO)
            except Exception as ex:  # CHOLMOD reports a non-SPD matrix as an exception
                raise SolverError(f"Cholesky factorisation failed ({ex}); the system is singular") from ex
        elif backend == "splu":
            try:
                self._f = spla.splu(A.tocsc(), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                                    options={"SymmetricMode": True})
            except RuntimeError as ex:
                raise SolverError(f"factorisation failed ({ex}); the system is singular") from ex
        else:
            raise SolverError(f"unknown backend {backend!r}")
        self.factor_seconds = time.perf_counter() - t

    def solve(self, B: np.ndarray, *, key: str | None = None, refine: int = 0) -> np.ndarray:
        """A^-1 B for B (n,) or (n, k). ``key``, when given, must match the factorised key.

        ``refine`` steps of iterative refinement (x += A^-1 (B - A x), one more back-substitution
        each) recover the digits that the conditioning of Laplacian systems costs."""
        X = self._solve(B, key)
        for _ in range(refine):
            X = X + self._solve(np.asarray(B, np.float64) - self.A @ X, None)
        return X

    def _solve(self, B: np.ndarray, key: str | None) -> np.ndarray:
        if key is not None and key != self.key:
            raise StaleFactorizationError("the cached factorisation belongs to a different system")
        B = np.ascontiguousarray(B, dtype=np.float64)
        if B.shape[0] != self.n:
            raise SolverError(f"right-hand side has {B.shape[0]} rows, the system {self.n}")
        if self.backend == "cholespy":
            X = np.zeros_like(B)
            self._f.solve(B, X)
        else:
            X = self._f.solve(B)
        if not np.all(np.isfinite(X)):
            raise SolverError("the solve produced non-finite values; the system is singular")
        return X
