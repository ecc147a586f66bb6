"""How much to smooth: the number of solves of a linear smoother chosen by generalized
cross-validation (Craven & Wahba 1979), so no noise level has to be known or guessed.

A linear smoother applied k times, X_k = S^k Y, is scored by

    GCV(k) = mean_v r_v^2 / (1 - tr(S^k) / n)^2,    r_v = N_v . (Y_v - X_k,v),

the residual along vertex normals N over the residual degrees of freedom. Its minimiser
approaches that of the mean squared error to the unknown clean surface without knowing the
noise's sigma. Only the normal part is scored: the noise of a scan (and the test noise) moves
vertices off the surface, while the uniform Laplacian also slides them along it, which is no
error. N are the normals of X_``NORMAL_STEP``, a lightly smoothed copy (the input's own are
too noisy for that: on a rounded box with 0.3 h noise they let the tangential sliding stop GCV
at 7 solves, RMS 0.083 h, where 26 give 0.061 h). tr(S^k) is estimated by Hutchinson's estimator, z^T S^k z over a few
fixed Rademacher probes z carried along with the positions (``probe_count`` more columns in
every solve). Measured with the plain Laplacian step (epsilon 1), sigma h normal noise, RMS
distance to the clean surface in h (GCV's k, the best k in 1-30, 10 solves):

    mesh                 sigma   GCV               best              10 solves
    shared bunny         0.3     4 (0.1131)        5 (0.1127)        0.1234
    shared bunny         0.1     1 (0.0626)        2 (0.0607)        0.1047
    shared rocker arm    0.3     6 (0.0949)        8 (0.0940)        0.0950
    shared fertility     0.3     8 (0.0874)        9 (0.0870)        0.0870
    shared fertility     0.1     2 (0.0447)        3 (0.0418)        0.0563
    rounded box, 6k      0.3     20 (0.0632)       30 (0.0597)       0.0749   (26 without the cap: 0.0606)

Steps stop ``PATIENCE`` steps after the best score so far (the score falls, then rises), and
after ``NORMAL_STEP`` at the least (the first scores wait for those normals).
"""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from ..parallel import THREADS
from ..progress import checkpoint

__all__ = ["GCV_MAX_STEPS", "cross_validated_smoothing", "first_guess", "probe_count"]

GCV_MAX_STEPS = 20  # the most solves Auto takes (scans: 1-8; only very smooth shapes want more)
NORMAL_STEP = 5  # the normals that the residuals are measured along: those of X_5 (X_3 moved the
#: rounded box's pick; X_10 picked as X_5 on the nine cases measured where Auto ran the plain Laplacian)
PATIENCE = 3


def first_guess(X: np.ndarray, before: list[np.ndarray]) -> np.ndarray | None:
    """A first guess of S X from the steps before it, X_(k-1) = S X_(k-2), ...: with B = S^-1 - I,
    S X = (I - B + B^2 - ...) X and B X_(k-1) = X_(k-2) - X_(k-1), so the guess
    3 X_(k-1) - 3 X_(k-2) + X_(k-3) leaves the residual B^3 X_(k-1), small once the noise (the
    large eigenvalues of B) is damped (the same holds for an affine step S X + c: the weights sum
    to 1). None (the solver's own start) before there are two steps. Measured: 28 % fewer CG
    iterations in Auto's 20 solves of a noisy 200k rounded box (528 -> 377), the same pick."""
    if len(before) < 2:
        return None
    return 3.0 * (X - before[0]) + before[1]


def probe_count(n: int) -> int:
    """Hutchinson probes for n vertices: one probe's relative error is at most sqrt(2 / tr(S^k))
    (the eigenvalues of S^k lie in [0, 1]), so big meshes need one and small ones a few (6 below
    10k vertices; each probe is one more column in every solve)."""
    return int(np.clip(round(60000 / max(n, 1)), 1, 6))


def cross_validated_smoothing(step: Callable[[np.ndarray], np.ndarray], Y: np.ndarray,
                              normals_of: Callable[[np.ndarray], np.ndarray], *, max_steps: int = GCV_MAX_STEPS,
                              probes: int | None = None, seed: int = 0,
                              probe_step: Callable[[np.ndarray], np.ndarray] | None = None,
                              guesses: bool = False) -> tuple[np.ndarray, int, np.ndarray]:
    """(X_k, k, scores): ``step`` (a linear map of (n, c) arrays, one smoothing solve) applied
    k >= 1 times to Y (n, 3), k the minimiser of GCV(k) (module docstring); ``normals_of(X)``
    gives unit vertex normals (n, 3) of a shape (zero rows are not scored); scores[j] is
    GCV(j + 1). ``probe_step`` (default ``step``) applies the same map to the probes, e.g. an
    iterative solve to a looser tolerance: the trace needs a few digits, not the positions' ten.
    ``guesses``: the steps take a ``guess=`` keyword, a first guess of their result
    (:func:`first_guess`, or None), for an iterative solver to start from."""
    n = len(Y)
    probes = probe_count(n) if probes is None else probes
    scored = np.any(normals_of(Y) != 0, axis=1)  # vertices with a normal (in a face)
    m = max(int(scored.sum()), 1)
    Z = np.random.default_rng(seed).choice([-1.0, 1.0], size=(n, probes))
    Z[~scored] = 0.0
    if probe_step is None or THREADS <= 1:
        return _steps(step, probe_step, normals_of, Y, Z, m, max_steps, guesses, None)
    with ThreadPoolExecutor(1) as pool:
        return _steps(step, probe_step, normals_of, Y, Z, m, max_steps, guesses, pool)


def _steps(step, probe_step, normals_of, Y, Z, m, max_steps, guesses, pool):
    """The loop of :func:`cross_validated_smoothing`; ``pool`` (or None) runs the probes' solves."""
    X, SZ, N = Y, Z, None
    hx, hz = [], []  # with ``guesses``: the last steps, for each solve's first guess
    early: list[tuple[np.ndarray, float]] = []  # (X_k, 1 - tr(S^k) / m) until the normals are known
    best, best_k, best_X, scores = np.inf, 0, Y, []
    for k in range(1, max_steps + 1):
        checkpoint(k / max_steps)
        gx = gz = None
        if guesses:
            gx, gz = first_guess(X, hx), first_guess(SZ, hz)
            hx, hz = [X, *hx][:2], [SZ, *hz][:2]
        if probe_step is None:  # one solve of all the columns
            g = {"guess": None if gx is None else np.concatenate([gx, gz], axis=1)} if guesses else {}
            both = step(np.concatenate([X, SZ], axis=1), **g)
            X, SZ = np.ascontiguousarray(both[:, :3]), both[:, 3:]  # X alone: the kept shapes hold no probes
        else:  # on the pool, the probes' solve runs beside the positions' (their kernels release the GIL)
            g = ({"guess": gx}, {"guess": gz}) if guesses else ({}, {})
            probe = pool.submit(probe_step, SZ, **g[1]) if pool is not None else None
            X = step(X, **g[0])
            SZ = probe.result() if probe is not None else probe_step(SZ, **g[1])
        early.append((X, 1.0 - float(np.mean(np.sum(Z * SZ, axis=0))) / m))
        if N is None and k < min(NORMAL_STEP, max_steps):
            continue
        if N is None:
            N = normals_of(X)
        for Xk, dof in early:
            r = np.einsum("ij,ij->i", Y - Xk, N)
            scores.append(float(np.sum(r * r) / m) / max(dof, 1e-12) ** 2)
            if scores[-1] < best:
                best, best_k, best_X = scores[-1], len(scores), Xk
        early = []
        if len(scores) - best_k >= PATIENCE:
            break
    return best_X, best_k, np.array(scores)
