"""Curvature-domain optimisation (Eigensatz, Sumner & Pauly 2008; Zhou et al. 2011, eq. 4-7).

    E(X) = k_pc E_pc + k_conf E_conf / h^2

* E_pc = sum_v w_v A_v [(k1_v - a_v)^2 + (k2_v - b_v)^2] with the smooth tensor curvatures of
  tensor.py; targets (a, b) come from the same estimator on the mesh before the edit.
* E_conf = sum_T (E_D,T - A'_T): the Dirichlet energy of the map from the reference triangles
  (cotangent weights of the reference) minus the deformed area; >= 0, zero exactly when every
  triangle is a similarity of its reference (conformal), so unedited parts cost nothing.
* Positional constraints are hard pins: pinned vertices are removed from the unknowns. Soft
  options: vertices (eq. 6), surface points on edges (eq. 6 on C X), a tangential anchor.
* Only the faces that can change the energy are evaluated: those touching a free vertex or
  one of its neighbours (a vertex's tensor depends on its one-ring only).

Solver: L-BFGS (Nocedal & Wright, Alg. 7.4) whose initial inverse Hessian is gamma B^-1 with
one fixed sparse SPD matrix B = k_pc L M^-1 L + 0.5 k_conf L / h^2 + mass (cotangent L and
lumped M of the reference; the soft terms' Hessians added), factorised once per solve. B^-1 g
is kept for every accepted gradient, so the two-loop recursion needs one back-substitution
per iteration. A backtracking Armijo line search rejects any step that flips a triangle
(checked before the energy is evaluated). Converged: the last ``window`` iterations together
lowered E by less than ``tol`` times the decrease so far. Returns the shape and diagnostics,
including the reaction force the pins absorb (large values flag constraints in conflict with
the targets).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from ..errors import OptionError, SolverError
from ..linalg.cache import FactorCache
from ..linalg.solvers import SPDSolver, array_key
from ..mesh import corner_angles, face_normals_areas, grow_rings, submesh
from ..mesh.cleaning import SolverMesh, solver_mesh
from ..mesh.laplacian import cotangent_laplacian
from ..progress import checkpoint
from ..validation import as_indices, as_per_vertex, as_points
from .tensor import (
    CurvatureTopology,
    curvature_energy,
    face_cross,
    scatter_face_cross_grad,
    tensor_curvatures,
)

__all__ = ["OptimizeResult", "optimize_curvature", "target_curvatures"]

PRECOND_CACHE = FactorCache(capacity=2)  # factorised initial Hessians, by content
CRUSHED_DEG = 5.0  # a smallest angle below this (and below half the start's) is reported as crushed
PRECOND_CONF = 0.5  # conformal Laplacian weight in the L-BFGS initial Hessian (measured: 0.5 beats 0.25-2)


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
    warnings: list[str] = field(default_factory=list)  # input repairs (degenerate, re-oriented, loose)


def target_curvatures(X: np.ndarray, F: np.ndarray, where: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(k1, k2) of the tensor estimator on X: the baseline every target is derived from.

    ``where`` (n,) bool: only these vertices are needed (their one-rings are evaluated; the
    other entries are 0; so are those of vertices in no usable triangle)."""
    sm = solver_mesh(X, F, "the curvature targets")
    return targets_on(sm.X, sm, where)


def targets_on(X: np.ndarray, sm: SolverMesh, where: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """``target_curvatures`` of positions X on a mesh already through ``solver_mesh`` (the edits
    clean their mesh once and pass it on)."""
    F = sm.F
    if where is None:
        k1, k2, _ = tensor_curvatures(X, CurvatureTopology.build(F, len(X)))
        return np.where(sm.loose, 0.0, k1), np.where(sm.loose, 0.0, k2)
    where = np.asarray(where, bool)
    sub, Fs = submesh(F, where[F].any(axis=1), len(X))
    j1, j2, _ = tensor_curvatures(X[sub], CurvatureTopology.build(Fs, len(sub)))
    k1, k2 = np.zeros(len(X)), np.zeros(len(X))
    k1[sub], k2[sub] = j1, j2
    return np.where(where, k1, 0.0), np.where(where, k2, 0.0)


# The vector algebra below avoids BLAS on purpose: one BLAS call wakes OpenBLAS's worker threads,
# which then spin between calls; measured on this 2-core machine, a solve ran 1.9x slower in
# wall time (and used 3.6x the CPU time) than with plain ufuncs.


def _vdot(x: np.ndarray, y: np.ndarray) -> float:
    return float(np.einsum("i,i->", x.ravel(), y.ravel()))


def _axpy(a: float, x: np.ndarray, y: np.ndarray, tmp: np.ndarray) -> None:
    """y += a x in place, through the scratch array tmp (no allocation)."""
    np.multiply(x, a, out=tmp)
    y += tmp


def _min_angles(X, F):
    """Smallest corner angle of every triangle (degrees)."""
    return corner_angles(X, F).min(axis=1)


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
    tol: float = 1e-4,
    window: int = 5,
    memory: int = 10,
    smooth_energy: bool = False,
    progress: Callable[[int, float], bool | None] | None = None,
    cache: FactorCache | None = PRECOND_CACHE,
) -> OptimizeResult:
    """Minimise E over the unpinned vertices, starting from X0 (see the module docstring).

    ``soft`` vertex indices are held at their start positions by the soft term
    k_pos * sum_i A_i |x_i - x0_i|^2 / (A h^2) (Zhou et al. eq. 6) instead of hard pins.
    ``points`` = (C (p, n), P (p, 3)) holds surface points, e.g. feature-line points on their
    edges (C from binding.rows_matrix), softly at P with the same normalisation (A_i = |C| M).
    ``k_tangent`` > 0 adds k_tangent * sum_i A_i |P_i (x_i - x0_i)|^2 / (A h^2), P_i the tangent
    projector at the start normal: vertices slide little along the surface, move freely along
    the normal. ``weight`` (n,) selects the vertices with curvature targets (default all).
    ``reference`` is the shape whose triangles the conformal term preserves (default X0).
    ``progress(it, E)`` is called every iteration; returning True cancels (the start shape is
    then returned). Converged: the last ``window`` iterations together lowered E by less than
    ``tol`` times the decrease so far (or E reached 1e-12 of its start). ``cache`` keeps the
    factorised initial Hessian keyed by its entries, so re-running an edit with other targets
    (a redo-panel tweak) skips the factorisation; None disables it.
    """
    sm = solver_mesh(X0, F, "the curvature solve")
    return optimize_on(sm.X, sm, a, b, weight=weight, pinned=pinned, soft=soft, points=points, k_pos=k_pos,
                       k_tangent=k_tangent, reference=reference, k_pc=k_pc, k_conf=k_conf,
                       max_iterations=max_iterations, tol=tol, window=window, memory=memory,
                       smooth_energy=smooth_energy, progress=progress, cache=cache)


def optimize_on(X0: np.ndarray, sm: SolverMesh, a, b, *, weight=None, pinned=None, soft=None, points=None,
                k_pos: float = 1e3, k_tangent: float = 0.0, reference=None, k_pc: float = 1.0, k_conf: float = 1.0,
                max_iterations: int = 200, tol: float = 1e-4, window: int = 5, memory: int = 10,
                smooth_energy: bool = False, progress=None, cache: FactorCache | None = PRECOND_CACHE
                ) -> OptimizeResult:
    """``optimize_curvature`` from X0 (n, 3) on a mesh already through ``solver_mesh``: its usable
    triangles, its loose vertices (pinned) and its repair warnings (carried into the result)."""
    F = sm.F
    n = len(X0)
    if k_pc < 0 or k_conf < 0 or k_tangent < 0 or k_pos < 0:
        raise OptionError("energy weights must be >= 0")
    w = np.ones(n) if weight is None else as_per_vertex(weight, n, "weight")
    ref = X0 if reference is None else as_points(reference, "reference shape", n)
    a, b = as_per_vertex(a, n, "target k1"), as_per_vertex(b, n, "target k2")
    pin = sm.loose.copy()  # vertices in no usable triangle never move
    if pinned is not None:
        pin[as_indices(pinned, n, "pinned vertices")] = True
    soft_idx = np.zeros(0, np.int64) if soft is None else np.unique(as_indices(soft, n, "soft vertices"))
    pin[soft_idx] = False
    if pin.all():
        raise OptionError("every vertex is pinned: nothing to optimise")
    mf, d01, _ = face_cross(np.ascontiguousarray(ref.T), tuple(np.ascontiguousarray(F[:, k]) for k in range(3)))
    h2 = float(np.mean(d01[0] ** 2 + d01[1] ** 2 + d01[2] ** 2))  # mean squared length of edges (x0, x1)
    area = 0.5 * float(np.sqrt(mf[0] ** 2 + mf[1] ** 2 + mf[2] ** 2).sum())

    near, keep_f, sub, Fs = _active_submesh(F, pin, n)
    Cs, Ps = _points_on_submesh(points, sub, X0)
    res = _solve(X0[sub], Fs, np.asarray(a, float)[sub], np.asarray(b, float)[sub], (w * near)[sub], pin[sub],
                 np.searchsorted(sub, soft_idx), (Cs, Ps), ref[sub], h2, area, k_pos=k_pos, k_tangent=k_tangent,
                 k_pc=k_pc, k_conf=k_conf, max_iterations=max_iterations, tol=tol, window=window, memory=memory,
                 smooth=smooth_energy, progress=progress, cache=cache)
    Xs, G, pin_s, cached = res.pop("X"), res.pop("G"), pin[sub], res.pop("factor_cached")
    X = X0.copy()
    X[sub] = Xs
    pin_force = np.zeros(n)
    pin_force[sub[pin_s]] = np.linalg.norm(G[pin_s], axis=1)
    diagnostics = {"active_vertices": int((~pin_s).sum()), "evaluated_faces": int(keep_f.sum()),
                   "factor_cached": cached,
                   "worst_angle_before_deg": float(_min_angles(X0[sub], Fs).min())}
    if len(soft_idx):
        diagnostics["soft_drift_h"] = float(np.linalg.norm(X[soft_idx] - X0[soft_idx], axis=1).max() / np.sqrt(h2))
    if Cs is not None:
        diagnostics["point_drift_h"] = float(np.linalg.norm(Cs @ Xs - Ps, axis=1).max() / np.sqrt(h2))
    foldovers, worst = _quality(Xs, ref[sub], Fs)
    warnings = list(sm.warnings)
    before = diagnostics["worst_angle_before_deg"]
    if worst < min(0.5 * before, CRUSHED_DEG):
        warnings.append(f"triangles were crushed: the smallest angle fell from {before:.1f} to {worst:.1f} degrees; "
                        "the edited band may reach across a thin part: narrow it (Band Width) or edit less")
    return OptimizeResult(X=X, foldovers=foldovers, worst_angle_deg=worst, pin_force=pin_force,
                          diagnostics=diagnostics, warnings=warnings, **res)


def _active_submesh(F: np.ndarray, pin: np.ndarray, n: int):
    """The sub-mesh whose energy can change: faces touching a free vertex or a neighbour of one
    (a vertex's tensor depends on its one-ring). (near vertices, kept faces, sub vertices, sub F)."""
    near = grow_rings(F, ~pin, 1)
    keep_f = near[F].any(axis=1)
    sub, Fs = submesh(F, keep_f, n)
    return near, keep_f, sub, Fs


def _points_on_submesh(points, sub: np.ndarray, X0: np.ndarray):
    """Soft surface-point rows (C, P) restricted to the sub-mesh's columns, the fixed part of
    every row moved to its target; (None, None) without points."""
    if points is None or not points[0].shape[0]:
        return None, None
    n = len(X0)
    C = sp.csr_matrix(points[0])
    P = np.asarray(points[1], float).reshape(-1, 3)
    if C.shape != (len(P), n):
        raise OptionError(f"points: C is {C.shape}, expected ({len(P)}, {n})")
    out = np.setdiff1d(np.arange(n), sub)
    rows = np.unique(C[:, sub].tocoo().row)
    return C[rows][:, sub], P[rows] - C[rows][:, out] @ X0[out]


def _quality(X: np.ndarray, ref: np.ndarray, F: np.ndarray) -> tuple[int, float]:
    """(triangles whose normal turned against the reference's, smallest corner angle in degrees)."""
    Nf = face_normals_areas(X, F)[0]
    Nref = face_normals_areas(ref, F)[0]
    return int(np.sum(np.einsum("ij,ij->i", Nf, Nref) < 0)), float(_min_angles(X, F).min())


def _solve(X0, F, a, b, w, pin, soft_idx, points, ref, h2, area, *, k_pos, k_tangent, k_pc, k_conf,
           max_iterations, tol, window, memory, smooth, progress, cache) -> dict:
    """L-BFGS on one (sub-)mesh; h2 and area are the whole mesh's normalisation."""
    free = np.nonzero(~pin)[0]
    T = _terms(X0, F, a, b, w, soft_idx, points, ref, h2, area, k_pos=k_pos, k_tangent=k_tangent, k_pc=k_pc,
               k_conf=k_conf, smooth=smooth)
    pre, cached, fac = _initial_hessian(T, free, cache)
    res = _lbfgs(T, free, pre, max_iterations=max_iterations, tol=tol, window=window, memory=memory,
                 progress=progress)
    return dict(res, factor_seconds=fac, factor_cached=cached)


@dataclass
class _Terms:
    """The energy's pieces on one (sub-)mesh: topology, reference operators, soft-term weights."""

    X0: np.ndarray
    F: np.ndarray
    ref: np.ndarray
    topo: CurvatureTopology
    a: np.ndarray
    b: np.ndarray
    w: np.ndarray
    h2: float
    k_pc: float
    k_conf: float
    smooth: bool
    Lr: sp.csr_matrix | None  # cotangent Laplacian of the reference (conformal term)
    Mv: np.ndarray  # lumped vertex areas of the reference
    soft_w: np.ndarray | None  # soft positional weights per vertex
    Cp: sp.csr_matrix | None  # soft surface-point rows, their targets and weights
    Pp: np.ndarray | None
    wp: np.ndarray | None
    tan_w: np.ndarray | None  # tangential anchor weights and the start normals
    N0: np.ndarray | None


def _terms(X0, F, a, b, w, soft_idx, points, ref, h2, area, *, k_pos, k_tangent, k_pc, k_conf, smooth) -> _Terms:
    """Reference operators and the weights of the soft terms (normalised by A h^2, eq. 6)."""
    n = len(X0)
    topo = CurvatureTopology.build(F, n)
    Lr = cotangent_laplacian(ref, F) if k_conf > 0 else None
    mref = face_cross(np.ascontiguousarray(ref.T), topo.corners)[0]
    Aref = 0.5 * np.sqrt(mref[0] ** 2 + mref[1] ** 2 + mref[2] ** 2)
    Mv = np.bincount(F.ravel(), np.repeat(Aref / 3.0, 3), minlength=n)
    soft_w = None
    if len(soft_idx):
        soft_w = np.zeros(n)
        soft_w[soft_idx] = k_pos * Mv[soft_idx] / (area * h2)
    Cp, Pp = points
    wp = None if Cp is None else k_pos * (abs(Cp) @ Mv) / (area * h2)
    tan_w = N0 = None
    if k_tangent > 0:
        tan_w = k_tangent * Mv / (area * h2)
        m0 = face_cross(np.ascontiguousarray(X0.T), topo.corners)[0]
        N0 = np.stack([np.bincount(F.ravel(), np.repeat(m0[c], 3), n) for c in range(3)], 1)
        N0 /= np.maximum(np.linalg.norm(N0, axis=1, keepdims=True), 1e-300)
    return _Terms(X0=X0, F=F, ref=ref, topo=topo, a=a, b=b, w=w, h2=h2, k_pc=k_pc, k_conf=k_conf, smooth=smooth,
                  Lr=Lr, Mv=Mv, soft_w=soft_w, Cp=Cp, Pp=Pp, wp=wp, tan_w=tan_w, N0=N0)


def _energy(T: _Terms, X: np.ndarray, m_prev):
    """(E, G, face cross products) at X, or None when a triangle flips against m_prev."""
    k_conf, k_pc, h2 = T.k_conf, T.k_pc, T.h2
    Xt = np.ascontiguousarray(X.T)
    fc = face_cross(Xt, T.topo.corners)
    m = fc[0]
    if m_prev is not None and np.any(m[0] * m_prev[0] + m[1] * m_prev[1] + m[2] * m_prev[2] <= 0):
        return None
    gm_extra = None
    E = G = 0.0
    if k_conf > 0:
        # E_conf = E_D - A': Dirichlet energy against the reference minus the deformed area
        LX = T.Lr @ X
        mlen = np.sqrt(m[0] ** 2 + m[1] ** 2 + m[2] ** 2)
        E = k_conf * (0.5 * float(np.sum(X * LX)) - 0.5 * float(mlen.sum())) / h2
        G = (k_conf / h2) * LX
        gm_extra = (-0.5 * k_conf / (h2 * k_pc if k_pc > 0 else h2)) * m / np.maximum(mlen, 1e-300)
    if k_pc > 0:
        Epc, Gpc = curvature_energy(Xt, T.topo, T.a, T.b, T.w, smooth=T.smooth, face_cross_t=fc,
                                    extra_face_grad=gm_extra, transposed=True)
        E, G = E + k_pc * Epc, G + k_pc * Gpc.T
    elif gm_extra is not None:
        Gc = np.zeros_like(Xt)
        scatter_face_cross_grad(Gc, T.topo, fc[1], fc[2], gm_extra)
        G = G + Gc.T
    if T.soft_w is not None:
        dX = X - T.X0
        E += float(np.sum(T.soft_w[:, None] * dX * dX))
        G = G + 2.0 * T.soft_w[:, None] * dX
    if T.tan_w is not None:
        dX = X - T.X0
        dT = dX - np.sum(dX * T.N0, axis=1, keepdims=True) * T.N0
        E += float(np.sum(T.tan_w[:, None] * dT * dT))
        G = G + 2.0 * T.tan_w[:, None] * dT
    if T.Cp is not None:
        R = T.Cp @ X - T.Pp
        E += float(np.sum(T.wp[:, None] * R * R))
        G = G + 2.0 * (T.Cp.T @ (T.wp[:, None] * R))
    return E, G, m


def _initial_hessian(T: _Terms, free: np.ndarray, cache: FactorCache | None):
    """(factorised B on the free vertices, whether it came from the cache, seconds), with
    B = k_pc L M^-1 L + PRECOND_CONF k_conf L / h^2 + mass + the soft terms' Hessians."""
    t = time.perf_counter()
    k_pc, k_conf, h2, Mv, Lr = T.k_pc, T.k_conf, T.h2, T.Mv, T.Lr
    Lp = Lr if Lr is not None else cotangent_laplacian(T.ref, T.F)
    B = k_pc * (Lp @ sp.diags(1.0 / np.maximum(Mv, 1e-300)) @ Lp) + sp.diags(1e-6 * (k_pc + k_conf) * Mv / h2**2)
    if k_conf > 0:
        B = B + PRECOND_CONF * (k_conf / h2) * Lr
    diag = np.zeros(len(Mv))
    for extra in (T.soft_w, T.tan_w):
        if extra is not None:
            diag += 2.0 * extra
    B = B + sp.diags(diag)
    if T.Cp is not None:
        B = B + 2.0 * (T.Cp.T @ sp.diags(T.wp) @ T.Cp)
    Bff = sp.csr_matrix(B)[free][:, free].tocsr()

    def factorise():
        try:
            return SPDSolver(Bff)
        except SolverError:  # a free part with no pinned neighbour: regularise more
            return SPDSolver(Bff + sp.identity(len(free)) * 1e-6 * float(np.abs(Bff.diagonal()).mean()))

    hits = cache.hits if cache is not None else 0
    pre = factorise() if cache is None else cache.get(array_key(Bff.indptr, Bff.indices, Bff.data), factorise)
    cached = cache is not None and cache.hits > hits
    return pre, cached, time.perf_counter() - t


def _two_loop(g, pg, S, Yh, PY, rho, gamma, tmp) -> np.ndarray:
    """The L-BFGS direction -H g by the two-loop recursion with H0 = gamma B^-1, applied as
    B^-1 (g - sum a_i y_i) from the stored B^-1 g and B^-1 y (no back-substitution here)."""
    alphas = []
    pq = pg.copy()
    qv = g.copy()
    for s_, y_, py_, r_ in zip(reversed(S), reversed(Yh), reversed(PY), reversed(rho), strict=True):
        al = r_ * _vdot(s_, qv)
        alphas.append(al)
        _axpy(-al, y_, qv, tmp)
        _axpy(-al, py_, pq, tmp)
    r = gamma * pq
    for (s_, y_, r_), al in zip(zip(S, Yh, rho, strict=True), reversed(alphas), strict=True):
        _axpy(al - r_ * _vdot(y_, r), s_, r, tmp)
    return -r


def _line_search(T: _Terms, X, free, d, E, slope, m):
    """Backtracking Armijo search (c = 1e-4, halving, 30 tries) that rejects any step folding a
    triangle: (step, new shape, (E, G, m) or None when no step was accepted)."""
    step = 1.0
    for _ in range(30):
        Xn = X.copy()
        Xn[free] += step * d
        out = _energy(T, Xn, m)
        if out is not None and np.isfinite(out[0]) and out[0] <= E + 1e-4 * step * slope:
            return step, Xn, out
        step *= 0.5
    return step, None, None


def _lbfgs(T: _Terms, free: np.ndarray, pre, *, max_iterations, tol, window, memory, progress) -> dict:
    """L-BFGS (Nocedal & Wright, Alg. 7.4) with H0 = gamma B^-1 and a fold-over-rejecting Armijo
    line search, from T.X0 over the ``free`` vertices."""
    X0 = T.X0
    X = X0.copy()
    E, G, m = _energy(T, X, None)
    g = G[free]
    tmp = np.empty_like(g)
    pg = pre.solve(g)  # B^-1 g: with B^-1 y = B^-1 g' - B^-1 g stored, one solve per iteration
    S, Yh, PY, rho = [], [], [], []
    gamma = 1.0
    energies, times = [E], [0.0]
    t0 = time.perf_counter()
    converged = cancelled = False
    msg = ""
    it = 0
    for it in range(1, max_iterations + 1):
        checkpoint((it - 1) / max_iterations)
        d = _two_loop(g, pg, S, Yh, PY, rho, gamma, tmp)
        slope = _vdot(g, d)
        if slope >= 0:  # not a descent direction: restart from the preconditioned gradient
            S, Yh, PY, rho = [], [], [], []
            d = -gamma * pg
            slope = _vdot(g, d)
        step, Xn, found = _line_search(T, X, free, d, E, slope, m)
        if found is None:
            msg = "stalled: the line search found no decrease without folding a triangle"
            break
        En, Gn, mn = found
        gn = Gn[free]
        pgn = pre.solve(gn)
        s_, y_, py_ = step * d, gn - g, pgn - pg
        sy = _vdot(s_, y_)
        if sy > 1e-300:
            # scale H0 = gamma B^-1 to the observed curvature (Nocedal & Wright, eq. 7.20, with B)
            gamma = sy / max(_vdot(y_, py_), 1e-300)
            S.append(s_)
            Yh.append(y_)
            PY.append(py_)
            rho.append(1.0 / sy)
            if len(S) > memory:
                for lst in (S, Yh, PY, rho):
                    lst.pop(0)
        X, E, G, g, pg, m = Xn, En, Gn, gn, pgn, mn
        energies.append(E)
        times.append(time.perf_counter() - t0)
        if progress is not None and progress(it, E):
            cancelled = True
            X = X0.copy()
            msg = "cancelled: the original shape is kept"
            break
        gained = energies[0] - E
        recent = energies[max(len(energies) - 1 - window, 0)] - E
        if E <= 1e-12 * energies[0] or (it >= window and recent <= tol * gained):
            converged = True
            msg = "converged"
            break
    else:
        msg = "not converged (iteration limit reached)"
    return dict(X=X, G=G, converged=converged, cancelled=cancelled, iterations=it, energies=energies, times=times,
                message=msg)
