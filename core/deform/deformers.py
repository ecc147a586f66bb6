"""Mesh deformation driven by point constraints: Laplacian editing and ARAP.

Constraints are rows ``sum_k w[r, k] V'[idx[r, k]] = target[r]`` (barycentric bindings, see
lines/binding.py); ``fixed`` vertices are hard-pinned at their rest positions (anchor vertex group,
outside the region of interest) and removed from the unknowns.

* Laplacian editing (Sorkine et al. 2004; Hu et al. 2014 §IV):
  ``V' = argmin |L V' - L V|^2 + omega^2 |C V' - c|^2`` with the uniform ``L = I - D^-1 A``
  or the cotangent Laplacian.
* ARAP (Sorkine & Alexa 2007): ``E = 1/4 sum_i sum_j w_ij |(x_i - x_j) - R_i (v_i - v_j)|^2
  + omega^2 / 2 |C x - c|^2`` with cotangent w_ij clamped at 0, alternating the local step (batched
  closest rotations) and the global step ``(L + omega^2 C^T C) x = b(R) + omega^2 C^T c``.
  Optionally with smooth rotations (SR-ARAP, Levi & Gotsman 2015):
  ``+ beta h^2 / 4 sum_ij w_ij |R_i - R_j|_F^2``, whose local step adds ``beta h^2 sum_j w_ij R_j``
  (the neighbours' last rotations) to every covariance; the global step, and so the factorisation,
  is unchanged. It spreads a compression over a few rings where plain ARAP buckles into
  fold-overs (a crease turned towards a pinned neighbour on the shared fandisk).

Soft mode uses omega as the handle weight. Hard mode meets the constraints exactly with the
method of multipliers on the same factorised matrix: ``x_k = A^-1 (b + omega^2 C^T (c + y_k))``,
``y_{k+1} = y_k + c - C x_k`` (every iteration one back-substitution). The matrix only depends
on the mesh, the constraint rows, fixed set and omega: moving the targets never refactorises.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from scipy.sparse import csgraph

from ..errors import OptionError, SolverError
from ..linalg.rows import row_norms
from ..linalg.solvers import SPDSolver, array_key
from ..lines.binding import rows_matrix
from ..mesh import face_edges, vertex_adjacency
from ..mesh.laplacian import cotangent_laplacian, cotangent_weights, uniform_laplacian
from ..progress import checkpoint
from .rotations import closest_rotations, improve_rotations, rotations_to_quaternions

__all__ = ["DeformSystem", "LaplacianDeformer", "ARAPDeformer", "WEIGHTS", "HARD_TOL"]

HARD_TOL = 1e-5  # hard constraints are met when every residual is below this many mean edge lengths

WEIGHTS = ("cotan", "uniform")


@dataclass
class DeformSystem:
    """What a factorisation depends on; ``key`` identifies it."""

    V: np.ndarray
    F: np.ndarray
    idx: np.ndarray
    w: np.ndarray
    fixed: np.ndarray
    omega: float
    key: str = ""
    free: np.ndarray = field(default=None, repr=False)

    def __post_init__(self):
        n = len(self.V)
        self.idx = np.asarray(self.idx, dtype=np.int64).reshape(len(self.idx), -1)
        self.w = np.asarray(self.w, dtype=np.float64).reshape(self.idx.shape)
        fixed = np.zeros(n, dtype=bool)
        fixed[np.asarray(self.fixed, dtype=np.int64)] = True
        self.fixed = fixed
        self.free = np.nonzero(~fixed)[0]
        if not self.omega > 0:
            raise OptionError(f"handle weight omega = {self.omega} must be > 0")


def _check_components(F: np.ndarray, n: int, free: np.ndarray, C: sp.csr_matrix, fixed: np.ndarray) -> None:
    """Every connected component of free vertices needs a constraint or a fixed neighbour."""
    ncomp, lab = csgraph.connected_components(vertex_adjacency(F, n), directed=False)
    held = np.zeros(ncomp, dtype=bool)
    if C.nnz:
        held[lab[C.indices]] = True
    held[lab[fixed]] = True
    used = np.zeros(n, dtype=bool)
    used[F.ravel()] = True
    bad = ~held[lab] & used
    if np.any(bad):
        k = len(np.unique(lab[bad]))
        raise SolverError(f"{k} connected component(s) ({int(bad.sum())} vertices) have no constraint and no "
                          "anchor: add a feature line or an anchor vertex on every part")


class _Base:
    """Shared set-up: restricted matrices and the multiplier loop for hard constraints."""

    def __init__(self, sysd: DeformSystem, Lmat: sp.csr_matrix, *, normal: bool, backend: str, hard: bool):
        self.s = sysd
        n = len(sysd.V)
        self.n = n
        self.hard = hard
        C = rows_matrix(sysd.idx, sysd.w, n)
        _check_components(sysd.F, n, sysd.free, C, np.nonzero(sysd.fixed)[0])
        d = sysd.V[sysd.F] - sysd.V[np.roll(sysd.F, -1, axis=1)]
        self.h = float(np.mean(np.sqrt(np.einsum("mij,mij->mi", d, d))))  # hard constraints' tolerance unit
        U = sysd.free
        K = np.nonzero(sysd.fixed)[0]
        self.U, self.K = U, K
        self.C = C
        self.C_U = C[:, U].tocsr()
        self.C_K = C[:, K].tocsr()
        self.VK = sysd.V[K]
        self.L = Lmat
        if normal:  # least squares |L x - d|^2: the normal matrix L^T L
            LU = Lmat[:, U].tocsc()
            self.LU, self.LK = LU, Lmat[:, K].tocsc()
            Q = (LU.T @ LU).tocsr()
        else:  # L itself is the (PSD) quadratic form
            Q = Lmat[U][:, U].tocsr()
            self.LUK = Lmat[U][:, K].tocsr()
        # soft: the handle weight; hard: a penalty large against the energy's own scale, which
        # makes the multiplier iterations contract by ~1e-4 per back-substitution
        w2 = sysd.omega**2 if not hard else 1e4 * float(np.mean(np.abs(Q.diagonal()))) if Q.shape[0] else 1.0
        A = (Q + w2 * (self.C_U.T @ self.C_U)).tocsr()
        self.key = sysd.key or array_key(n, sysd.F, sysd.idx, sysd.w, sysd.fixed, sysd.omega, hard, type(self).__name__)
        self.solver = SPDSolver(A, backend=backend, key=self.key)
        self.w2 = w2
        self.y = None  # multipliers (warm-started between solves)

    @property
    def backend(self) -> str:
        return self.solver.backend

    def _constraint_targets(self, targets: np.ndarray) -> np.ndarray:
        return targets - (self.C_K @ self.VK if len(self.K) else 0.0)

    def _solve_with(self, b: np.ndarray, targets: np.ndarray, *, tol: float, max_iter: int) -> np.ndarray:
        c = self._constraint_targets(targets)
        if not self.hard:
            return self.solver.solve(b + self.w2 * (self.C_U.T @ c))
        y = np.zeros_like(c) if self.y is None or self.y.shape != c.shape else self.y
        scale = max(1.0, float(np.abs(c).max()) if c.size else 1.0)
        for _ in range(max_iter):
            x = self.solver.solve(b + self.w2 * (self.C_U.T @ (c + y)), refine=0)
            r = c - self.C_U @ x
            y = y + r
            if np.abs(r).max(initial=0.0) <= tol * scale:
                break
        else:  # double precision may stall the multipliers just short of tol: that is met, not a conflict
            if np.abs(r).max(initial=0.0) > HARD_TOL * self.h:
                raise SolverError(f"hard constraints not met after {max_iter} iterations (residual "
                                  f"{np.abs(r).max() / self.h:.1e} h): some constraints contradict each other")
        self.y = y
        return x

    def _assemble(self, xU: np.ndarray) -> np.ndarray:
        if not len(self.K):  # nothing pinned: the unknowns are every vertex, in order
            return xU
        X = self.s.V.copy()
        X[self.U] = xU
        return X

    def constraint_error(self, X: np.ndarray, targets: np.ndarray) -> np.ndarray:
        """Per-constraint distance |C X - c| (p,)."""
        return row_norms(self.C @ X - targets)


class LaplacianDeformer(_Base):
    """Laplacian editing with uniform or cotangent weights (see the module docstring)."""

    def __init__(self, sysd: DeformSystem, *, weights: str = "cotan", hard: bool = False, backend: str = "auto"):
        if weights not in WEIGHTS:
            raise OptionError(f"weights must be one of {WEIGHTS}, not {weights!r}")
        n = len(sysd.V)
        L = uniform_laplacian(n, face_edges(sysd.F)) if weights == "uniform" else cotangent_laplacian(sysd.V, sysd.F)
        self.weights = weights
        super().__init__(sysd, L, normal=True, backend=backend, hard=hard)
        self.delta = L @ sysd.V  # rest Laplacian coordinates
        d = self.delta - (self.LK @ self.VK if len(self.K) else 0.0)
        self.b = self.LU.T @ d  # independent of the targets: computed once

    def solve(self, targets: np.ndarray, *, tol: float = 1e-12, max_iter: int = 200) -> np.ndarray:
        """Deformed positions (n, 3) for constraint targets (p, 3)."""
        return self._assemble(self._solve_with(self.b, np.asarray(targets, float), tol=tol, max_iter=max_iter))


def _edge_cot_weights(V: np.ndarray, F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Undirected edges (k, 2) and their ARAP weights w_ij = max((cot a + cot b) / 2, 0).

    Negative cotangent weights (obtuse triangles) are clamped to zero: with them the ARAP
    energy is not bounded below and even an exactly rigid edit stops being its minimiser.
    """
    IJ, w = cotangent_weights(V, F)
    IJ = np.sort(IJ, axis=1)
    n = len(V)
    key, inv = np.unique(IJ[:, 0] * n + IJ[:, 1], return_inverse=True)
    return np.stack([key // n, key % n], 1), np.maximum(np.bincount(inv.ravel(), w), 0.0)


class ARAPDeformer(_Base):
    """As-rigid-as-possible deformation (see the module docstring).

    Per iteration: covariances S_i = sum_j w_ij x_ij v_ij^T and the right-hand side
    b_i = 1/2 sum_j w_ij (R_i + R_j) v_ij as three precomputed sparse (n, n) products each (no
    per-edge 3 x 3 gathers), closest rotations warm-started from the previous eigenbases, one
    back-substitution.
    """

    def __init__(self, sysd: DeformSystem, *, hard: bool = False, backend: str = "auto",
                 smooth_rotations: float = 0.0):
        if not smooth_rotations >= 0:
            raise OptionError(f"rotation smoothness must be >= 0 (got {smooth_rotations})")
        V, F = sysd.V, sysd.F
        n = len(V)
        self.IJ, self.wij = _edge_cot_weights(V, F)
        i, j = self.IJ[:, 0], self.IJ[:, 1]
        W = sp.coo_matrix((np.concatenate([self.wij, self.wij]), (np.concatenate([i, j]), np.concatenate([j, i]))),
                          shape=(n, n)).tocsr()
        L = (sp.diags(np.asarray(W.sum(1)).ravel()) - W).tocsr()
        super().__init__(sysd, L, normal=False, backend=backend, hard=hard)
        self.W = W
        self.beta = float(smooth_rotations)
        self._R: np.ndarray | None = None  # the last local step's rotations (SR-ARAP's neighbours)
        self._b_of: tuple[np.ndarray, np.ndarray] | None = None  # (R, b(R)) of the last global step
        self.ev = np.take(V, i, axis=0) - np.take(V, j, axis=0)
        # Per rest-edge-vector component b, with c_ij = w_ij (v_i - v_j)_b over directed pairs:
        #   S_i[:, b] = sum_j c_ij (x_i - x_j)          -> S[:, :, b] = M_b @ X
        #   b_i = 1/2 sum_j w_ij (R_i + R_j) v_ij       -> b = 1/2 sum_b N_b @ R[:, :, b]
        # with M_b = diag(sum_j c_ij) - C_b and N_b = diag(sum_j c_ij) + C_b (C_b: the c_ij).
        rows, cols = np.concatenate([i, j]), np.concatenate([j, i])
        self.M, self.N = [], []
        for b in range(3):
            cij = np.concatenate([self.wij * self.ev[:, b], -self.wij * self.ev[:, b]])
            Cb = sp.csr_matrix((cij, (rows, cols)), shape=(n, n))
            dg = sp.diags(np.asarray(Cb.sum(axis=1)).ravel())
            self.M.append((dg - Cb).tocsr())
            self.N.append((dg + Cb).tocsr())
        self.c0 = 0.5 * float(np.sum(self.wij * np.einsum("ij,ij->i", self.ev, self.ev)))
        self.last: np.ndarray | None = None
        self._q: np.ndarray | None = None  # quaternions of the last rotations (warm starts)
        self.energies: list[float] = []

    def rigid_guess(self, targets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Cold start: (X, R) the rest shape moved by the best rigid fit R (Kabsch) of the
        constraint points to their targets; exact when the edit is itself rigid, the identity for
        a local edit whose anchors hold still (and when vertices are pinned).

        R is also every vertex's exact first local step from X: x_i - x_j = R v_ij makes
        S_i = R sum_j w_ij v_ij v_ij^T = R C_i with C_i symmetric PSD (w_ij >= 0), and
        tr(Q^T R C_i) <= tr(C_i) for every rotation Q, so R maximises it."""
        if len(self.K) or len(targets) < 3:
            return self.s.V, np.eye(3)
        P = self.C @ self.s.V
        pc, qc = P.mean(0), targets.mean(0)
        R = closest_rotations(((targets - qc).T @ (P - pc))[None])[0]
        return (self.s.V - pc) @ R.T + qc, R

    def covariances(self, X: np.ndarray) -> np.ndarray:
        """S_i = sum_j w_ij (x_i - x_j)(v_i - v_j)^T (n, 3, 3): three sparse products."""
        S = np.empty((self.n, 3, 3))
        for b in range(3):
            S[:, :, b] = self.M[b] @ X
        return S

    def rotations(self, X: np.ndarray, *, warm: bool = False) -> np.ndarray:
        """Local step. Cold: exact closest rotations (Jacobi). Warm: three power iterations of
        Horn's quaternion matrix from the previous rotations, which never lowers tr(R^T S) (so
        the energy never rises) and converges to the exact rotations over the iterations."""
        S = self.covariances(X)
        if self.beta > 0 and self._R is not None:
            S += (self.beta * self.h**2) * (self.W @ self._R.reshape(self.n, 9)).reshape(self.n, 3, 3)
        if warm and self._q is not None:
            R, self._q = improve_rotations(S, self._q, steps=3)
        else:
            R = closest_rotations(S)
            self._q = rotations_to_quaternions(R)
        self._R = R
        return R

    def _rhs_full(self, R: np.ndarray) -> np.ndarray:
        """b_i = 1/2 sum_j w_ij (R_i + R_j)(v_i - v_j) (n, 3): three sparse products."""
        b = self.N[0] @ np.ascontiguousarray(R[:, :, 0])
        b += self.N[1] @ np.ascontiguousarray(R[:, :, 1])
        b += self.N[2] @ np.ascontiguousarray(R[:, :, 2])
        return 0.5 * b

    def _rhs(self, R: np.ndarray) -> np.ndarray:
        b = self._rhs_full(R)
        self._b_of = (R, b)  # the energy of this step reuses it
        return b[self.U] - self.LUK @ self.VK if len(self.K) else b

    def energy(self, X: np.ndarray, R: np.ndarray, targets: np.ndarray) -> float:
        """E(X, R) = 1/2 x^T L x - x . b(R) + 1/2 sum_e w_e |v_e|^2 (+ the rotation smoothness and
        the soft constraint term)."""
        Xc = X - self.s.V.mean(axis=0)
        b = self._b_of[1] if self._b_of is not None and self._b_of[0] is R else self._rhs_full(R)
        e = 0.5 * float(np.sum(Xc * (self.L @ Xc))) - float(np.sum(Xc * b)) + self.c0
        if self.beta > 0:  # sum_e w_e |R_i - R_j|^2 = sum of R . (L R) over the nine entries (L = D - W)
            R9 = R.reshape(self.n, 9)
            e += 0.25 * self.beta * self.h**2 * float(np.sum(R9 * (self.L @ R9)))
        if self.hard:
            return e
        return e + 0.5 * self.w2 * float(np.sum((self.C @ X - targets) ** 2))

    def solve(self, targets: np.ndarray, *, iterations: int = 20, tol: float = 1e-6, X0: np.ndarray | None = None,
              warm: bool = True, record: bool = False) -> np.ndarray:
        """Iterate local/global steps from X0 (default: the previous result, else a rigid fit of
        the rest shape) until the relative energy decrease is below ``tol`` or ``iterations``
        is reached. ``record`` stores the energy after every iteration (at optimal rotations)."""
        targets = np.asarray(targets, float)
        if not warm:
            self._R = self._q = None  # a cold start carries nothing of earlier solves
        R_start = None
        if X0 is not None:
            X = X0
        elif warm and self.last is not None:
            X = self.last
        else:
            X, R_start = self.rigid_guess(targets)
        self.energies = []
        prev = None
        for it in range(max(1, iterations)):
            checkpoint(it / max(1, iterations))
            if it == 0 and R_start is not None:  # the first local step is known (rigid_guess)
                R = self._R = np.broadcast_to(R_start, (self.n, 3, 3)).copy()
                self._q = np.broadcast_to(rotations_to_quaternions(R_start[None]), (self.n, 4)).copy()
            else:
                R = self.rotations(X, warm=it > 0 or (warm and self._q is not None))
            X = self._assemble(self._solve_with(self._rhs(R), targets, tol=1e-12, max_iter=200))
            if record or tol > 0:
                e = self.energy(X, self.rotations(X, warm=True), targets) if record else self.energy(X, R, targets)
                self.energies.append(e)
                if prev is not None and prev - e <= tol * max(abs(prev), 1e-300):
                    break
                prev = e
        self.last = X
        return X
