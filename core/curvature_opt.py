"""Curvature-domain optimisation (Eigensatz, Sumner & Pauly 2008; Zhou et al. 2011, eq. 4-7).

    E(X) = k_pc E_pc + k_conf E_conf / h^2

* E_pc = sum_v w_v A_v [(k1_v - a_v)^2 + (k2_v - b_v)^2] with the smooth tensor curvatures of
  curvature_tensor.py; targets (a, b) come from the same estimator on the mesh before the edit.
* E_conf = sum_T (E_D,T - A'_T): the Dirichlet energy of the map from the reference triangles
  (cotangent weights of the reference) minus the deformed area; >= 0, zero exactly when every
  triangle is a similarity of its reference (conformal), so unedited parts cost nothing.
* Positional constraints are hard pins: pinned vertices are removed from the unknowns.

Solver: L-BFGS (two-loop recursion) whose initial inverse Hessian is one fixed sparse SPD
matrix B = k_pc L M^-1 L + k_conf L / h^2 + mass (cotangent L and lumped M of the reference),
factorised once per solve; a backtracking Armijo line search that rejects any step flipping a
triangle. Returns the shape and diagnostics, including the reaction force the pins absorb
(large values flag constraints in conflict with the targets).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from .curvature_tensor import (
    CurvatureTopology,
    _face_cross,
    _scatter_face_cross_grad,
    curvature_energy,
    tensor_curvatures,
)
from .errors import OptionError, SolverError
from .laplacian import cotangent_laplacian
from .mesh import face_normals_areas
from .solvers import SPDSolver

__all__ = ["OptimizeResult", "optimize_curvature", "target_curvatures"]

PRECOND_CONF = 1.0  # weight of the conformal Laplacian in the L-BFGS initial Hessian


@dataclass
class OptimizeResult:
    X: np.ndarray
    converged: bool
    cancelled: bool
    iterations: int
    energies: list[float]
    times: list[float]
    foldovers: int
    worst_angle_deg: float
    pin_force: np.ndarray  # (n,) |dE/dx| at pinned vertices (0 elsewhere)
    factor_seconds: float
    message: str = ""
    diagnostics: dict = field(default_factory=dict)


def target_curvatures(X: np.ndarray, F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(k1, k2) of the tensor estimator on X: the baseline every target is derived from."""
    topo = CurvatureTopology.build(F, len(X))
    k1, k2, _ = tensor_curvatures(X, topo)
    return k1, k2


def _min_angles(X, F):
    P = X[F]
    ang = []
    for k in range(3):
        u = P[:, (k + 1) % 3] - P[:, k]
        v = P[:, (k + 2) % 3] - P[:, k]
        c = np.einsum("ij,ij->i", u, v) / np.maximum(np.linalg.norm(u, axis=1) * np.linalg.norm(v, axis=1), 1e-300)
        ang.append(np.degrees(np.arccos(np.clip(c, -1, 1))))
    return np.min(np.stack(ang, 1), axis=1)


def optimize_curvature(
    X0: np.ndarray,
    F: np.ndarray,
    a: np.ndarray,
    b: np.ndarray,
    *,
    weight: np.ndarray | None = None,
    pinned: np.ndarray | None = None,
    soft: np.ndarray | None = None,
    points: tuple[sp.spmatrix, np.ndarray] | None = None,
    k_pos: float = 1e3,
    k_tangent: float = 0.0,
    reference: np.ndarray | None = None,
    k_pc: float = 1.0,
    k_conf: float = 1.0,
    max_iterations: int = 200,
    tol: float = 1e-6,
    memory: int = 10,
    smooth_energy: bool = False,
    progress: Callable[[int, float], bool | None] | None = None,
) -> OptimizeResult:
    """Minimise E over the unpinned vertices, starting from X0 (see the module docstring).

    ``soft`` vertex indices are held at their start positions by the soft term
    k_pos * sum_i A_i |x_i - x0_i|^2 / (A h^2) (Zhou et al. eq. 6) instead of hard pins.
    ``points`` = (C (p, n), P (p, 3)) holds surface points, e.g. feature-line points on their
    edges (C from binding.rows_matrix), softly at P with the same normalisation (A_i = C M).
    ``weight`` (n,) selects the vertices with curvature targets (default all). ``reference``
    is the shape whose triangles the conformal term preserves (default X0). ``progress(it, E)``
    is called every iteration; returning True cancels (the start shape is then returned).
    """
    X0 = np.asarray(X0, float)
    F = np.asarray(F, np.int64)
    n = len(X0)
    if k_pc < 0 or k_conf < 0:
        raise OptionError("energy weights must be >= 0")
    w = np.ones(n) if weight is None else np.asarray(weight, float)
    ref = X0 if reference is None else np.asarray(reference, float)
    pin = np.zeros(n, dtype=bool)
    if pinned is not None:
        pin[np.asarray(pinned, np.int64)] = True
    free = np.nonzero(~pin)[0]
    if len(free) == 0:
        raise OptionError("every vertex is pinned: nothing to optimise")
    topo = CurvatureTopology.build(F, n)
    Lr = cotangent_laplacian(ref, F)
    _, Aref = face_normals_areas(ref, F)
    h2 = float(np.mean(np.sum((ref[F[:, 0]] - ref[F[:, 1]]) ** 2, axis=1)))

    def energy(X):
        Epc, Gpc = curvature_energy(X, topo, a, b, w, smooth=smooth_energy)
        E, G = k_pc * Epc, k_pc * Gpc
        if k_conf > 0:
            LX = Lr @ X
            ED = 0.5 * float(np.sum(X * LX))
            m, aa, bb = _face_cross(X, F)
            mlen = np.linalg.norm(m, axis=1)
            Ec = ED - 0.5 * float(mlen.sum())
            # gradient of the deformed area: d|m|/2 = mu . dm / 2
            gm = 0.5 * m / np.maximum(mlen, 1e-300)[:, None]
            GA = np.zeros_like(X)
            _scatter_face_cross_grad(GA, F, aa, bb, gm)
            E += k_conf * Ec / h2
            G = G + k_conf * (LX - GA) / h2
        if soft_w is not None:
            dX = X - X0
            E += float(np.sum(soft_w[:, None] * dX * dX))
            G = G + 2.0 * soft_w[:, None] * dX
        if tan_w is not None:
            dX = X - X0
            dT = dX - np.sum(dX * N0v, axis=1, keepdims=True) * N0v
            E += float(np.sum(tan_w[:, None] * dT * dT))
            G = G + 2.0 * tan_w[:, None] * dT
        if Cp is not None:
            R = Cp @ X - Pp
            E += float(np.sum(wp[:, None] * R * R))
            G = G + 2.0 * (Cp.T @ (wp[:, None] * R))
        return E, G

    Mv = np.bincount(F.ravel(), np.repeat(Aref / 3.0, 3), minlength=n)
    soft_w = None
    if soft is not None and len(soft):
        soft_w = np.zeros(n)
        soft_w[np.asarray(soft, np.int64)] = k_pos * Mv[np.asarray(soft, np.int64)] / (Aref.sum() * h2)
        pin[np.asarray(soft, np.int64)] = False
        free = np.nonzero(~pin)[0]
    Cp = Pp = wp = tan_w = N0v = None
    if k_tangent > 0:
        tan_w = k_tangent * Mv / (Aref.sum() * h2)
        fn = face_normals_areas(X0, F)[0] * face_normals_areas(X0, F)[1][:, None]
        N0v = np.stack([np.bincount(F.ravel(), np.repeat(fn[:, c], 3), minlength=n) for c in range(3)], 1)
        N0v /= np.maximum(np.linalg.norm(N0v, axis=1, keepdims=True), 1e-300)
    if points is not None and points[0].shape[0]:
        Cp = sp.csr_matrix(points[0])
        Pp = np.asarray(points[1], float).reshape(-1, 3)
        if Cp.shape != (len(Pp), n):
            raise OptionError(f"points: C is {Cp.shape}, expected ({len(Pp)}, {n})")
        wp = k_pos * (abs(Cp) @ Mv) / (Aref.sum() * h2)
    # preconditioner on the free vertices
    t = time.perf_counter()
    Minv = sp.diags(1.0 / np.maximum(Mv, 1e-300))
    B = (k_pc * (Lr @ Minv @ Lr) + PRECOND_CONF * (k_conf / h2) * Lr
         + sp.diags(1e-6 * (k_pc + k_conf) * Mv / h2**2)).tocsr()
    if soft_w is not None:
        B = (B + sp.diags(2.0 * soft_w)).tocsr()
    if Cp is not None:
        B = (B + 2.0 * (Cp.T @ sp.diags(wp) @ Cp)).tocsr()
    if tan_w is not None:
        B = (B + sp.diags(2.0 * tan_w)).tocsr()
    Bff = B[free][:, free].tocsr()
    try:
        pre = SPDSolver(Bff)
    except SolverError:  # a free part with no pinned neighbour: regularise more
        Bff = Bff + sp.identity(len(free)) * 1e-6 * float(np.abs(Bff.diagonal()).mean())
        pre = SPDSolver(Bff)
    fac = time.perf_counter() - t

    X = X0.copy()
    E, G = energy(X)
    g = G[free]
    S, Yh, rho = [], [], []
    gamma = 1.0
    energies, times = [E], [0.0]
    t0 = time.perf_counter()
    converged = cancelled = False
    msg = ""
    n0 = face_normals_areas(X, F)[0]
    it = 0
    for it in range(1, max_iterations + 1):
        # two-loop recursion with H0 = B^-1
        qv = g.copy()
        alphas = []
        for s_, y_, r_ in zip(reversed(S), reversed(Yh), reversed(rho), strict=True):
            al = r_ * np.sum(s_ * qv)
            alphas.append(al)
            qv -= al * y_
        r = gamma * pre.solve(qv)
        for (s_, y_, r_), al in zip(zip(S, Yh, rho, strict=True), reversed(alphas), strict=True):
            be = r_ * np.sum(y_ * r)
            r += (al - be) * s_
        d = -r
        slope = float(np.sum(g * d))
        if slope >= 0:  # not a descent direction: restart from the preconditioned gradient
            S, Yh, rho = [], [], []
            d = -gamma * pre.solve(g)
            slope = float(np.sum(g * d))
        step = 1.0
        accepted = False
        for _ in range(30):
            Xn = X.copy()
            Xn[free] += step * d
            nn = face_normals_areas(Xn, F)[0]
            if np.all(np.einsum("ij,ij->i", nn, n0) > 0):
                En, Gn = energy(Xn)
                if np.isfinite(En) and En <= E + 1e-4 * step * slope:
                    accepted = True
                    break
            step *= 0.5
        if not accepted:
            msg = "stalled: the line search found no decrease without folding a triangle"
            break
        gn = Gn[free]
        s_, y_ = Xn[free] - X[free], gn - g
        sy = float(np.sum(s_ * y_))
        if sy > 1e-300:
            # scale H0 = gamma B^-1 to the observed curvature (Nocedal & Wright, eq. 7.20)
            gamma = sy / max(float(np.sum(y_ * pre.solve(y_))), 1e-300)
            S.append(s_)
            Yh.append(y_)
            rho.append(1.0 / sy)
            if len(S) > memory:
                S.pop(0)
                Yh.pop(0)
                rho.pop(0)
        dE = E - En
        X, E, G, g, n0 = Xn, En, Gn, gn, nn
        energies.append(E)
        times.append(time.perf_counter() - t0)
        if progress is not None and progress(it, E):
            cancelled = True
            X = X0.copy()
            msg = "cancelled: the original shape is kept"
            break
        if dE <= tol * max(energies[0], 1e-300):
            converged = True
            msg = "converged"
            break
    else:
        msg = f"stopped after {max_iterations} iterations"
    Nf = face_normals_areas(X, F)[0]
    Nref = face_normals_areas(ref, F)[0]
    fold = int(np.sum(np.einsum("ij,ij->i", Nf, Nref) < 0))
    pin_force = np.zeros(n)
    pin_force[pin] = np.linalg.norm(G[pin], axis=1)
    diagnostics = {}
    if Cp is not None:
        diagnostics["point_drift_h"] = float(np.linalg.norm(Cp @ X - Pp, axis=1).max() / np.sqrt(h2))
    return OptimizeResult(X=X, converged=converged, cancelled=cancelled, iterations=it, energies=energies,
                          times=times, foldovers=fold, worst_angle_deg=float(_min_angles(X, F).min()),
                          pin_force=pin_force, factor_seconds=fac, message=msg,
                          diagnostics=diagnostics)
