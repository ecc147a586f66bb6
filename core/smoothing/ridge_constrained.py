"""Feature-preserving smoothing: ridge-constrained Laplacian smoothing (Hu et al. 2014, §V).

Least squares, per coordinate:

    [ L      ]       [ Lambda W ]        L = I - D^-1 A (uniform), W = L V0,
    [ Omega C] V  =  [ Omega c  ]        C: barycentric rows of the line points, c = C V0,
    [ eps I  ]       [ eps V0   ]        eps: weak positional term (Nealen et al. 2006).

Lambda is diagonal: each vertex touched by a line takes that line's lambda, the others the
global one; Omega holds each line point's weight omega. With lambda = 0 every free vertex moves
towards the centroid of its neighbours as far as the constraints allow (the paper's setting,
with omega = 0.9 and eps = 0). ``iterations`` > 1 re-solves with W and V0 taken from the
current shape: the matrix stays the same, so the factorisation is reused.

Baselines (Hu et al., Table II): ``normal_shrink`` moves every vertex along its normal by the
normal part of its umbrella vector; ``normal_shrink_fixed`` does so with the line vertices held;
``laplacian`` is the system above without the line rows.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field
from functools import partial

import numpy as np
import scipy.sparse as sp

from ..errors import OptionError, SolverError, StaleFactorizationError
from ..linalg.cache import DEFAULT_CACHE, FactorCache
from ..linalg.solvers import SPDSolver, array_key
from ..lines.binding import rows_matrix
from ..mesh import TriMesh, prepare_mesh
from ..mesh.laplacian import uniform_laplacian
from ..parallel import blocks, map_blocks
from ..progress import checkpoint, stage
from ..validation import as_indices, as_points
from .cross_validation import cross_validated_smoothing, first_guess
from .normal_filter import (
    BENT_EARLY,
    BENT_EARLY_AT,
    BENT_MAX,
    FOLDED_MAX,
    SIGMA_R,
    bent_fraction,
    denoise,
    filter_normals,
    folded_faces,
)

__all__ = ["SMOOTH_METHODS", "PAPER_PRESET", "SmoothResult", "smooth_keeping_lines"]

SMOOTH_METHODS = ("auto", "bilateral", "ridge", "normal_shrink", "normal_shrink_fixed", "laplacian")
#: Hu et al. 2014, §V: omega = 0.9, lambda = 0, no positional term, one solve
PAPER_PRESET = {"omega": 0.9, "lam": 0.0, "epsilon": 0.0, "iterations": 1}
GCV_RTOL = 1e-7  # CG's relative residual in Auto's cross-validated solves (named methods: 1e-10): an error
#: of about 1e-7 of the positions' size, 1e-4 h on a mesh 1000 h across, at half the CG iterations
PROBE_RTOL = 1e-4  # ... and in its trace probes' solves: 1e-4 of a trace whose estimate is good to ~1 %


@dataclass
class SmoothResult:
    X: np.ndarray
    factorised: bool
    backend: str
    factor_seconds: float
    solve_seconds: float
    iterations: int
    method: str = ""  # the method that ran ("auto" resolves to "bilateral" or "laplacian")
    #: triangles the filter's vertex update turned against their filtered normals (bilateral; for
    #: Auto, also when that made it run the plain Laplacian instead)
    filter_folded: int = 0
    warnings: list[str] = field(default_factory=list)
    #: Auto found the filtered normals bending everywhere (BENT_MAX) and ran the plain Laplacian
    organic: bool = False


def _line_vertex_lambda(n, idx, w, point_line, line_lambda, lam):
    """Per-vertex lambda: vertices of a line's constraint rows take that line's value."""
    lv = np.full(n, float(lam))
    if line_lambda is not None and len(idx):
        per_point = np.asarray(line_lambda, float)[point_line]
        rows = np.repeat(per_point, idx.shape[1])
        used = (w != 0).ravel()
        lv[idx.ravel()[used]] = rows[used]
    return lv


def _pcg(A: sp.csr_matrix, d: np.ndarray, b: np.ndarray, x: np.ndarray, rtol: float, maxiter: int = 2000) -> np.ndarray:
    """Jacobi-preconditioned conjugate gradients (Saad, Alg. 9.1) from x until
    ||b - A x|| <= rtol ||b||. The dot products are ufunc reductions, not BLAS calls (those wake
    OpenBLAS's spinning threads, which the column threads then wait on; see editing/engine.py)."""
    b = np.asarray(b, dtype=np.float64)
    bb = float(np.einsum("i,i->", b, b))
    if bb == 0.0:  # b = 0: A is SPD, so x = 0 (as scipy's cg answers)
        return np.zeros_like(b)
    tol2 = rtol * rtol * bb
    x = np.array(x, dtype=np.float64)
    r = b - A @ x
    z = r / d
    p = z.copy()
    tmp = np.empty_like(p)
    rz = float(np.einsum("i,i->", r, z))
    for _ in range(maxiter):
        if float(np.einsum("i,i->", r, r)) <= tol2:
            return x
        q = A @ p
        alpha = rz / float(np.einsum("i,i->", p, q))
        x += np.multiply(p, alpha, out=tmp)
        r -= np.multiply(q, alpha, out=tmp)
        np.divide(r, d, out=z)
        rz, rz_old = float(np.einsum("i,i->", r, z)), rz
        p *= rz / rz_old
        p += z
    raise SolverError(f"conjugate gradients did not converge in {maxiter} iterations; use solver='direct'")


class _CG:
    """Jacobi-preconditioned CG on a well-conditioned SPD matrix (no factorisation). The
    columns are independent solves, run side by side on the thread pool (the sparse products,
    which take nearly all the time, release the GIL); each column's result is the same as alone."""

    backend = "cg"

    def __init__(self, A: sp.csr_matrix, key: str):
        t = time.perf_counter()
        self.A, self.key = A, key
        self.d = A.diagonal()
        self.factor_seconds = time.perf_counter() - t

    def solve(self, B: np.ndarray, *, key: str, x0: np.ndarray, rtol: float = 1e-10) -> np.ndarray:
        if key != self.key:
            raise StaleFactorizationError("the cached CG system belongs to a different mesh or weights")
        X = np.empty_like(B)

        def column(c: slice) -> None:
            X[:, c.start] = _pcg(self.A, self.d, B[:, c.start], x0[:, c.start], rtol)

        for _ in map_blocks(column, blocks(B.shape[1], 1)):
            pass
        return X


def _umbrella_shrink(mesh: TriMesh, X: np.ndarray, L: sp.csr_matrix, fixed: np.ndarray, step: float, n_it: int):
    for _ in range(n_it):
        N = TriMesh(**{**mesh.__dict__, "V": X}).vertex_normals()
        d = -(L @ X)  # umbrella vector: centroid - x
        move = step * np.einsum("ij,ij->i", d, N)[:, None] * N
        move[fixed] = 0.0
        X = X + move
    return X


def _check_options(method: str, omega: float, lam: float, epsilon: float, iterations: int, solver: str) -> str:
    """Refuse invalid options; returns the solver that "auto" stands for."""
    if method not in SMOOTH_METHODS:
        raise OptionError(f"method must be one of {', '.join(SMOOTH_METHODS)}, not {method!r}")
    if not 0.0 <= lam <= 1.0:
        raise OptionError(f"lambda = {lam} must be in [0, 1]")
    if omega < 0 or epsilon < 0 or iterations < 1:
        raise OptionError("omega and epsilon must be >= 0 and iterations >= 1")
    if solver not in ("auto", "direct", "cg"):
        raise OptionError(f"solver must be auto, direct or cg, not {solver!r}")
    if solver == "auto":
        solver = "cg" if epsilon >= 0.25 else "direct"
    return solver


def _line_rows(idx, w, point_line, n: int):
    """Validated constraint rows: (p, k) vertex indices, (p, k) finite weights, (p,) line labels."""
    idx = np.asarray(idx)
    if idx.size == 0:
        return np.zeros((0, 3), np.int64), np.zeros((0, 3)), np.zeros(0, np.int64)
    idx = idx.reshape(len(idx), -1)
    idx = as_indices(idx, n, "line point vertex indices", width=idx.shape[1])
    w = as_points(np.asarray(w, float).reshape(idx.shape), "line point weights", len(idx), width=idx.shape[1])
    point_line = (np.zeros(len(idx), np.int64) if point_line is None
                  else as_indices(point_line, 2**62, "point_line"))
    if len(point_line) != len(idx):
        raise OptionError(f"point_line: expected {len(idx)} labels (one per line point), got {len(point_line)}")
    return idx, w, point_line


def _cut_edges(mesh: TriMesh, idx: np.ndarray, w: np.ndarray, point_line: np.ndarray,
               line_omega: np.ndarray | None, barrier_lines: np.ndarray | None) -> np.ndarray | None:
    """(k,) bool over mesh.E: the edges the barrier lines' points lie on (two-vertex rows; for a
    crease, whose points sit on vertices, the edges between consecutive points), except those of
    lines whose per-line weight is 0."""
    if not len(idx) or barrier_lines is None:
        return None
    barrier = np.asarray(barrier_lines, bool)
    on = barrier[np.clip(point_line, 0, len(barrier) - 1)] & (point_line < len(barrier))
    vtx = (w != 0).sum(axis=1) == 1  # points on vertices (creases): join consecutive ones of a line
    pairs = []
    rows = np.flatnonzero(on & vtx)
    if len(rows) > 1:
        v = idx[rows][w[rows] != 0]
        same = point_line[rows[1:]] == point_line[rows[:-1]]
        pairs.append(np.sort(np.stack([v[:-1][same], v[1:][same]], 1), axis=1))
    two = on & ((w != 0).sum(axis=1) == 2)
    if line_omega is not None:
        lo = np.asarray(line_omega, float)[point_line]
        two &= ~(lo == 0)  # NaN: the global value, which blocks
    rows = np.flatnonzero(two)
    if len(rows):
        pairs.append(np.sort(idx[rows][w[rows] != 0].reshape(-1, 2), axis=1))
    if not pairs:
        return None
    pairs = np.concatenate(pairs)
    n = mesh.n_vertices
    keys = mesh.E[:, 0] * n + mesh.E[:, 1]
    k = pairs[:, 0] * n + pairs[:, 1]
    pos = np.clip(np.searchsorted(keys, k), 0, len(keys) - 1)
    cut = np.zeros(len(mesh.E), bool)
    cut[pos[keys[pos] == k]] = True
    return cut


def _check_every_part_has_a_line(mesh, idx: np.ndarray) -> None:
    """With no positional term, a connected part without a line point is singular (it may slide
    anywhere): refuse it by name."""
    k, label = mesh.parts()
    has = np.zeros(k, bool)
    has[label[np.unique(idx)]] = True
    used = np.zeros(k, bool)
    used[label[mesh.F.ravel()]] = True
    free = used & ~has
    if free.any():
        raise OptionError(f"{int(free.sum())} of {int(used.sum())} connected parts have no feature line; with "
                          "Shape Keeping 0 nothing holds them; raise Shape Keeping above 0")


def _line_weights(n, idx, w, point_line, omega, lam, line_omega, line_lambda, use_lines):
    """(omega per line point (p,), lambda per vertex (n,)): the global values overridden per line
    where ``line_omega`` / ``line_lambda`` are not NaN."""
    om = np.full(len(idx), float(omega))
    if line_omega is not None:
        lo = np.asarray(line_omega, float)[point_line]
        om = np.where(np.isnan(lo), om, lo)
    lla = None
    if line_lambda is not None:
        lla = np.where(np.isnan(np.asarray(line_lambda, float)), lam, np.asarray(line_lambda, float))
    lv = _line_vertex_lambda(n, idx, w, point_line, lla, lam) if use_lines else np.full(n, float(lam))
    return om, lv


def smooth_keeping_lines(
    vertices,
    faces,
    *,
    idx: np.ndarray,
    w: np.ndarray,
    point_line: np.ndarray | None = None,
    method: str = "auto",
    omega: float = 1.0,
    lam: float = 0.0,
    epsilon: float = 1.0,
    iterations: int = 10,
    line_omega: np.ndarray | None = None,
    line_lambda: np.ndarray | None = None,
    cache: FactorCache | None = None,
    backend: str = "auto",
    solver: str = "auto",
    filter_iterations: int = 40,
    sigma_r: float = SIGMA_R,
    barrier_lines: np.ndarray | None = None,
    cross_validate: bool = True,
) -> SmoothResult:
    """Smooth a mesh while keeping its features; the feature lines (constraint rows ``idx``,
    ``w``) guide it.

    ``method`` "auto" (default): "bilateral" on meshes of smooth patches meeting at sharp creases
    (CAD parts), "laplacian" on meshes whose filtered normals still bend everywhere (organic
    shapes, scans), told apart by normal_filter.bent_fraction of the bilateral filter's normals
    (``BENT_MAX``); ``SmoothResult.method`` says which ran. Auto's "laplacian" takes as many
    solves as generalized cross-validation picks (cross_validation.py: no noise level needed; a
    clean mesh gets one), ``SmoothResult.iterations`` says how many; ``iterations`` applies to
    the named methods, and to Auto's with ``cross_validate`` False.
    "bilateral" (normal_filter.py): bilateral filtering of the face normals
    over ``filter_iterations`` steps of range width ``sigma_r``, never across an edge that one of
    the ``barrier_lines`` (c,) bool by line (e.g. the exact creases) lies on (a line with
    ``line_omega`` 0 does not block), then the vertices follow the normals and a closed mesh
    keeps its volume; ``lam`` blends the input back in. Lines extracted from a noisy mesh are no
    barrier by default: they carry the noise (measured on the noisy fandisk: crease error 10.4
    instead of 6.9 degrees with them). "ridge": Hu
    et al.'s system (the module docstring), whose parameters follow; the others are baselines.

    Parameters
    ----------
    idx, w : (p, k) vertex indices and barycentric weights of the line points.
    point_line : (p,) the line of every point (for ``line_omega`` / ``line_lambda``).
    omega, lam : global constraint weight and detail-keeping factor (0: full smoothing,
        1: keep the input).
    epsilon : weak positional weight keeping the shape between lines (0 = the paper's system).
        Each solve damps a Laplacian eigenmode of eigenvalue mu by eps^2 / (mu^2 + eps^2):
        noise (mu ~ 1) halves per solve at eps = 1, the shape (mu << 1) stays.
    iterations : number of solves, each from the previous result (same factorisation).
        The defaults (omega 1, lambda 0, eps 1, 10 solves) denoise a scanned mesh without
        shrinking it; ``PAPER_PRESET`` gives Hu et al.'s values.
    line_omega, line_lambda : per-line overrides (NaN = use the global value).
    solver : "direct" (cached sparse Cholesky), "cg" (Jacobi-preconditioned conjugate gradients
        warm-started from the current shape, 1e-10 relative residual) or "auto": CG when
        eps >= 0.25, where the system's condition number is bounded by about
        (4 + max omega^2 + eps^2) / eps^2 and CG needs a few dozen matrix products, no
        factorisation; direct otherwise (eps = 0, the paper's system, is ill-conditioned).
    """
    solver = _check_options(method, omega, lam, epsilon, iterations, solver)
    if method in ("auto", "bilateral") and (filter_iterations < 1 or not 0 < sigma_r < 2):
        raise OptionError("filter_iterations must be >= 1 and sigma_r in (0, 2)")
    cache = DEFAULT_CACHE if cache is None else cache
    mesh = prepare_mesh(vertices, faces)
    V0 = mesh.V
    n = len(V0)
    idx, w, point_line = _line_rows(idx, w, point_line, n)
    t0 = time.perf_counter()
    if method in ("auto", "bilateral"):  # no Laplacian, no factorisation
        cut = _cut_edges(mesh, idx, w, point_line, line_omega, barrier_lines)
        early, said = None, []  # said: the early test's answer, once asked
        if method == "auto" and BENT_EARLY_AT < filter_iterations <= 2 * BENT_EARLY_AT:
            early = (BENT_EARLY_AT, lambda N: said.append(bent_fraction(mesh, N) > BENT_EARLY) or said[-1])
        with stage(0.0, 0.8):
            N = filter_normals(mesh, V0, iterations=filter_iterations, sigma_r=sigma_r, cut_edges=cut, stop=early)
        folded = 0
        organic = said == [True] or (method == "auto" and bent_fraction(mesh, N) > BENT_MAX)
        if method == "bilateral" or not organic:
            with stage(0.8, 1.0):
                X = denoise(mesh, normals=N)
            folded = folded_faces(X, mesh.F, N)
            if method == "bilateral" or folded <= FOLDED_MAX * len(mesh.F):
                if lam > 0:
                    X = lam * V0 + (1.0 - lam) * X
                warn = [f"{folded} triangles folded: the vertices could not follow the filtered normals there "
                        "(long thin triangles); Auto or Plain Laplacian smooth them without folds"] if folded else []
                return SmoothResult(X, False, "normal filter", 0.0, time.perf_counter() - t0, filter_iterations,
                                    "bilateral", folded, warn)
        # organic (the filter would keep the noise, see BENT_MAX), or a tessellation whose thin
        # triangles the filter's vertex update folds (FOLDED_MAX): the plain Laplacian
        method = "laplacian"
        fallback = True
    else:
        fallback = organic = False
    L = uniform_laplacian(n, mesh.E)
    line_vertices = np.unique(idx[w != 0]) if len(idx) else np.zeros(0, np.int64)
    if method in ("normal_shrink", "normal_shrink_fixed"):
        fixed = line_vertices if method == "normal_shrink_fixed" else np.zeros(0, np.int64)
        X = _umbrella_shrink(mesh, V0.copy(), L, fixed, 0.5, iterations)
        return SmoothResult(X, False, "explicit", 0.0, time.perf_counter() - t0, iterations, method)
    use_lines = method == "ridge" and len(idx) > 0 and omega > 0
    if epsilon == 0 and not use_lines:
        raise OptionError("with Shape Keeping 0 (the Paper Preset) nothing holds the mesh but the feature lines, "
                          f"and {'this method uses none' if method != 'ridge' else 'there are none'}: the "
                          "mesh would collapse to a point; use Keep Feature Lines with lines, or Shape Keeping > 0")
    if epsilon == 0:
        _check_every_part_has_a_line(mesh, idx[w != 0] if len(idx) else idx)
    om, lv = _line_weights(n, idx, w, point_line, omega, lam, line_omega, line_lambda, use_lines)
    key = array_key("smooth", solver, V0, mesh.F, idx if use_lines else 0, w if use_lines else 0,
                    om if use_lines else 0, epsilon)
    built = []

    def build():
        built.append(True)
        A = (L.T @ L).tocsr()
        if use_lines:
            C = rows_matrix(idx, w, n)
            A = A + C.T @ sp.diags(om**2) @ C
        if epsilon > 0:
            A = A + epsilon**2 * sp.identity(n, format="csr")
        A = A.tocsr()
        return SPDSolver(A, backend=backend, key=key) if solver == "direct" else _CG(A.tocsr(), key)

    sol = cache.get(key, build)
    t1 = time.perf_counter()
    C = rows_matrix(idx, w, n) if use_lines else None
    c = C @ V0 if use_lines else None  # the lines hold their (input) positions
    X = V0

    detail = bool(lv.any())  # lambda 0 everywhere (the default): no L^T Lambda L Y term to form

    def step(Y, rtol=1e-10, guess=None):  # one solve; linear in Y without line rows (the cross-validated path)
        rhs = L.T @ (lv[:, None] * (L @ Y)) if detail else np.zeros_like(Y)
        if use_lines:
            rhs = rhs + C.T @ ((om**2)[:, None] * c)
        if epsilon > 0:
            rhs = rhs + epsilon**2 * Y
        if not isinstance(sol, _CG):
            return sol.solve(rhs, key=key)
        return sol.solve(rhs, key=key, x0=Y if guess is None else guess, rtol=rtol)

    with stage(0.8 if fallback else 0.0, 1.0):  # after the filter's 0-0.8 when Auto fell back
        if fallback and cross_validate:  # Auto on an organic mesh: as many plain Laplacian solves as GCV picks
            X, iterations, _ = cross_validated_smoothing(
                partial(step, rtol=GCV_RTOL), V0, lambda P: dataclasses.replace(mesh, V=P).vertex_normals(),
                probe_step=partial(step, rtol=PROBE_RTOL) if isinstance(sol, _CG) else None, guesses=True)
        else:
            before: list[np.ndarray] = []
            for it in range(iterations):
                checkpoint(it / iterations)
                X, before = step(X, guess=first_guess(X, before)), [X, *before][:2]
    loose = ~mesh.referenced()
    if loose.any():  # vertices in no face are not smoothed
        X = X.copy()
        X[loose] = V0[loose]
    return SmoothResult(X, bool(built), sol.backend, sol.factor_seconds if built else 0.0,
                        time.perf_counter() - t1, iterations, method, folded if fallback else 0, organic=organic)
