"""Ridge-constrained smoothing against a noise-free analytic shape (Hu et al. 2014, §V)."""

import numpy as np
import pytest

from core import extract_feature_lines
from core.errors import OptionError
from core.linalg.cache import FactorCache
from core.lines.binding import stack_lines
from core.mesh import face_normals_areas, prepare_mesh
from core.smoothing.ridge_constrained import PAPER_PRESET, smooth_keeping_lines
from samples import shapes


def volume(X, F):
    return np.einsum("ij,ij->i", X[F[:, 0]], np.cross(X[F[:, 1]], X[F[:, 2]])).sum() / 6


@pytest.fixture(scope="module")
def noisy_cylinder():
    V, F = shapes.capped_cylinder(12000)
    m = prepare_mesh(V, F)
    rng = np.random.default_rng(0)
    Vn = V + m.vertex_normals() * rng.normal(scale=0.2 * m.h, size=len(V))[:, None]
    res = extract_feature_lines(Vn, F, neighbours=200, smoothing=30, denoise=False)  # the noise settings, as is
    _, idx, t, pl = stack_lines(res.lines)
    w = np.stack([1 - t, t], 1)
    return V, Vn, F, m.h, idx, w, pl, res


def line_points(X, idx, w):
    return w[:, :1] * X[idx[:, 0]] + w[:, 1:] * X[idx[:, 1]]


def test_rims_are_found_on_the_noisy_cylinder(noisy_cylinder):
    V, Vn, F, h, idx, w, pl, res = noisy_cylinder
    P = line_points(Vn, idx, w)
    near_rim = np.abs(np.abs(P[:, 2]) - 1.0) < 3 * h
    # most points are on the rims; the rest are noise crossings on the side, which is as
    # degenerate as a torus (constant curvature along both line families)
    assert near_rim.mean() > 0.6
    # both rims are mostly covered (in 64 angular sectors)
    for z in (-1.0, 1.0):
        rim = P[np.abs(P[:, 2] - z) < 3 * h]
        sectors = np.unique(((np.arctan2(rim[:, 1], rim[:, 0]) + np.pi) / (2 * np.pi) * 64).astype(int) % 64)
        assert len(sectors) >= 0.8 * 64, len(sectors)


def test_ridge_constrained_smoothing_denoises_and_keeps_the_lines(noisy_cylinder):
    V, Vn, F, h, idx, w, pl, _ = noisy_cylinder
    rms0 = np.sqrt(np.mean(shapes.capped_cylinder_distance(Vn) ** 2))
    ridge = smooth_keeping_lines(Vn, F, idx=idx, w=w, point_line=pl, method="ridge")
    plain = smooth_keeping_lines(Vn, F, idx=idx, w=w, point_line=pl, method="laplacian")
    assert ridge.iterations == plain.iterations
    rms = np.sqrt(np.mean(shapes.capped_cylinder_distance(ridge.X) ** 2))
    assert rms <= 0.5 * rms0, rms / rms0
    move_ridge = np.linalg.norm(line_points(ridge.X, idx, w) - line_points(Vn, idx, w), axis=1).max()
    move_plain = np.linalg.norm(line_points(plain.X, idx, w) - line_points(Vn, idx, w), axis=1).max()
    assert move_ridge <= 0.5 * h < move_plain, (move_ridge / h, move_plain / h)
    v0 = volume(Vn, F)
    loss_ridge = (v0 - volume(ridge.X, F)) / v0
    loss_plain = (v0 - volume(plain.X, F)) / v0
    assert loss_ridge < loss_plain, (loss_ridge, loss_plain)


def test_baselines_run_and_fixed_shrink_holds_line_vertices(noisy_cylinder):
    V, Vn, F, h, idx, w, pl, _ = noisy_cylinder
    fixed = smooth_keeping_lines(Vn, F, idx=idx, w=w, method="normal_shrink_fixed", iterations=3).X
    free = smooth_keeping_lines(Vn, F, idx=idx, w=w, method="normal_shrink", iterations=3).X
    lv = np.unique(idx)
    assert np.array_equal(fixed[lv], Vn[lv])
    assert np.abs(free[lv] - Vn[lv]).max() > 0.05 * h


def test_lambda_one_returns_the_input(noisy_cylinder):
    V, Vn, F, h, idx, w, pl, _ = noisy_cylinder
    X = smooth_keeping_lines(Vn, F, idx=idx, w=w, lam=1.0, omega=0.9, method="ridge").X
    assert np.abs(X - Vn).max() <= 1e-9 * np.abs(Vn).max()


def test_per_line_lambda_changes_only_that_lines_neighbourhood(noisy_cylinder):
    V, Vn, F, h, idx, w, pl, res = noisy_cylinder
    k = int(np.argmax([ln.length for ln in res.lines]))
    base = smooth_keeping_lines(Vn, F, idx=idx, w=w, point_line=pl, iterations=3, method="ridge").X
    lam = np.full(len(res.lines), np.nan)
    lam[k] = 1.0  # keep that line's neighbourhood as it is
    alt = smooth_keeping_lines(Vn, F, idx=idx, w=w, point_line=pl, iterations=3, line_lambda=lam,
                               method="ridge").X
    diff = np.linalg.norm(alt - base, axis=1)
    P = res.lines[k].points
    d = np.min(np.linalg.norm(Vn[:, None, :] - P[None, ::4, :], axis=2), axis=1)
    assert diff[d < 2 * h].max() > 0.05 * h  # near the line: measurably different
    assert diff[d > 10 * h].max() < 0.01 * diff[d < 2 * h].max()  # far away: unchanged


def test_paper_preset_and_cache(noisy_cylinder):
    V, Vn, F, h, idx, w, pl, _ = noisy_cylinder
    cache = FactorCache()
    a = smooth_keeping_lines(Vn, F, idx=idx, w=w, cache=cache, method="ridge", **PAPER_PRESET)
    b = smooth_keeping_lines(Vn, F, idx=idx, w=w, cache=cache, method="ridge", **{**PAPER_PRESET, "lam": 0.5})
    assert a.factorised and not b.factorised  # lambda only changes the right-hand side
    move = np.linalg.norm(line_points(a.X, idx, w) - line_points(Vn, idx, w), axis=1)
    assert np.median(move) < 0.5 * h  # omega = 0.9 holds the lines softly


def test_bad_options_raise():
    V, F = shapes.ellipsoid(300)
    with pytest.raises(OptionError, match="lambda"):
        smooth_keeping_lines(V, F, idx=np.zeros((0, 2), int), w=np.zeros((0, 2)), lam=2.0)
    with pytest.raises(OptionError, match="method"):
        smooth_keeping_lines(V, F, idx=np.zeros((0, 2), int), w=np.zeros((0, 2)), method="blur")


def _denoised(V, F, sigma_h, lines_from_noisy=True):
    from samples.metrics import crease_band, denoise_errors, noisy

    Vn, h = noisy(V, F, sigma_h)
    if lines_from_noisy:  # the lines a user gets from the noisy mesh with the defaults
        res = extract_feature_lines(Vn, F)
        _, E, t, cur = stack_lines(res.lines)
    else:
        E, t, cur = np.zeros((0, 2), int), np.zeros(0), np.zeros(0, int)
    X = smooth_keeping_lines(Vn, F, idx=E, w=np.stack([1 - t, t], 1), point_line=cur).X
    plain = smooth_keeping_lines(Vn, F, idx=E, w=np.stack([1 - t, t], 1), point_line=cur, method="laplacian").X
    band = crease_band(V, F)
    return denoise_errors(X, V, F, band, h), denoise_errors(plain, V, F, band, h)


def test_default_smoothing_recovers_the_sharp_rims_of_a_noisy_cylinder():
    V, F = shapes.capped_cylinder(6000)
    e, plain = _denoised(V, F, 0.3)
    assert e["crease_deg"] <= 8.0 and e["flat_deg"] <= 4.0, e
    assert e["rms_h"] <= 0.12 and abs(e["volume_pct"]) <= 0.5, e
    assert e["crease_deg"] < 0.5 * plain["crease_deg"] and e["rms_h"] < plain["rms_h"], (e, plain)


@pytest.mark.parametrize("k, radius", [(24, 0.25), (40, 0.15), (60, 0.1)])
def test_default_smoothing_of_a_noisy_box_with_rounded_edges(k, radius):
    """A box with filleted edges and corners (regular grid, fillet radius 2.8-4.6 h), sigma
    0.3 h normal noise, the defaults with the lines extracted from the noisy mesh: the fillet
    faces' normals within 8 degrees, the flat faces' within 4, RMS to the exact surface
    <= 0.12 h, volume kept (measured: 5.0-6.0 deg, 2.1-3.3 deg, 0.068-0.079 h)."""
    from samples.metrics import denoise_errors, noisy

    V, F = shapes.filleted_box(k, radius=radius)
    assert shapes.filleted_box_distance(V, radius=radius).max() < 1e-12  # the mesh is on the surface
    Vn, h = noisy(V, F, 0.3)
    res = extract_feature_lines(Vn, F)
    _, E, t, cur = stack_lines(res.lines)
    X = smooth_keeping_lines(Vn, F, idx=E, w=np.stack([1 - t, t], 1), point_line=cur).X
    flat = (np.abs(V[F]) >= 1 - 1e-9).any(axis=2).all(axis=1)  # all three corners on one box face plane
    e = denoise_errors(X, V, F, ~flat, h)
    rms = float(np.sqrt(np.mean(shapes.filleted_box_distance(X, radius=radius) ** 2)) / h)
    assert e["crease_deg"] <= 8.0 and e["flat_deg"] <= 4.0, e
    assert rms <= 0.12 and abs(e["volume_pct"]) <= 0.5, (rms, e)
    noisy_e = denoise_errors(Vn, V, F, ~flat, h)
    assert e["crease_deg"] < 0.4 * noisy_e["crease_deg"], (e, noisy_e)


def test_default_smoothing_of_the_noisy_fandisk(shared_meshes):
    from samples.meshfile import read_mesh

    V, faces = read_mesh(shared_meshes / "libigl_fandisk.off")
    m = prepare_mesh(V, faces)
    e, plain = _denoised(m.V, m.F, 0.3)
    assert e["crease_deg"] <= 8.0 and e["flat_deg"] <= 4.0, e
    assert e["rms_h"] <= 0.12 and abs(e["volume_pct"]) <= 0.5, e
    assert e["rms_h"] < plain["rms_h"] and e["crease_deg"] < plain["crease_deg"], (e, plain)


@pytest.mark.parametrize("shape, expect", [
    (lambda: shapes.capped_cylinder(6000), "bilateral"),  # smooth patches, sharp rims
    (lambda: shapes.ellipsoid(6000), "bilateral"),  # finely tessellated: the filter wins there too
    (lambda: shapes.rounded_box(6000), "laplacian"),  # coarse rounded edges: normals bend everywhere
])
def test_auto_smoothing_picks_the_method_closer_to_the_clean_surface(shape, expect):
    from samples.metrics import crease_band, denoise_errors, noisy

    V, F = shape()
    m = prepare_mesh(V, F)
    V, F = m.V, m.F
    Vn, h = noisy(V, F, 0.3)
    E0, w0 = np.zeros((0, 2), int), np.zeros((0, 2))
    runs = {k: smooth_keeping_lines(Vn, F, idx=E0, w=w0, method=k) for k in ("auto", "bilateral", "laplacian")}
    assert runs["auto"].method == expect
    # that method's result: exactly, or the plain Laplacian with as many solves as cross-validation
    # chose (its CG stops at a 1e-7 relative residual, the named method's at 1e-10)
    if expect == "bilateral":
        assert np.array_equal(runs["auto"].X, runs[expect].X)
    else:
        same = smooth_keeping_lines(Vn, F, idx=E0, w=w0, method="laplacian", iterations=runs["auto"].iterations)
        assert np.abs(runs["auto"].X - same.X).max() <= 1e-4 * h
    band = crease_band(V, F)
    rms = {k: denoise_errors(r.X, V, F, band, h)["rms_h"] for k, r in runs.items()}
    other = "laplacian" if expect == "bilateral" else "bilateral"
    assert rms[expect] < rms[other], rms
    assert rms["auto"] <= rms["laplacian"], rms


def test_auto_smoothing_on_the_noisy_bunny_and_fandisk(shared_meshes):
    """The shared bunny (coarse, organic): the plain Laplacian; the fandisk: the filter."""
    from samples.meshfile import read_mesh
    from samples.metrics import noisy

    for name, expect in (("libigl_bunny.off", "laplacian"), ("libigl_fandisk.off", "bilateral")):
        V, faces = read_mesh(shared_meshes / name)
        m = prepare_mesh(V, faces)
        Vn, _ = noisy(m.V, m.F, 0.3)
        res = smooth_keeping_lines(Vn, m.F, idx=np.zeros((0, 2), int), w=np.zeros((0, 2)))
        assert res.method == expect, name


def test_the_filter_stops_where_its_normals_already_say_organic(shared_meshes):
    """filter_normals' ``stop`` hands over the normals after k iterations, exactly those of a
    k-iteration run, and returns them when told to; Auto stops its decision filter there on the
    noisy bunny (bent fraction above BENT_EARLY after 20 of 40 iterations) and still runs the
    plain Laplacian, while the fandisk's filter runs on to 40 (its normals flatten)."""
    from core.smoothing import normal_filter as nf
    from samples.meshfile import read_mesh
    from samples.metrics import noisy

    V, faces = read_mesh(shared_meshes / "libigl_bunny.off")
    m = prepare_mesh(V, faces)
    Vn, _ = noisy(m.V, m.F, 0.3)
    mn = prepare_mesh(Vn, m.F)
    seen = []
    N20 = nf.filter_normals(mn, mn.V, iterations=40, stop=(20, lambda N: seen.append(N) or True))
    assert len(seen) == 1 and np.array_equal(N20, nf.filter_normals(mn, mn.V, iterations=20))
    N40 = nf.filter_normals(mn, mn.V, iterations=40, stop=(20, lambda N: False))
    assert np.array_equal(N40, nf.filter_normals(mn, mn.V, iterations=40))
    assert nf.bent_fraction(mn, N20) > nf.BENT_EARLY and nf.bent_fraction(mn, N40) > nf.BENT_MAX
    calls = []
    real = nf.filter_normals

    def spy(*a, stop=None, **kw):  # records each early test's answer
        if stop is None:
            return real(*a, **kw)
        k, test = stop
        return real(*a, stop=(k, lambda N: calls.append((k, test(N))) or calls[-1][1]), **kw)

    import core.smoothing.ridge_constrained as rc

    E0, w0 = np.zeros((0, 2), int), np.zeros((0, 2))
    rc.filter_normals = spy
    try:
        assert smooth_keeping_lines(Vn, m.F, idx=E0, w=w0).method == "laplacian"
        Vf, ff = read_mesh(shared_meshes / "libigl_fandisk.off")
        fm = prepare_mesh(Vf, ff)
        Fn, _ = noisy(fm.V, fm.F, 0.3)
        fan = smooth_keeping_lines(Fn, fm.F, idx=E0, w=w0)
        assert fan.method == "bilateral"
        assert np.array_equal(fan.X, smooth_keeping_lines(Fn, fm.F, idx=E0, w=w0, method="bilateral").X)
    finally:
        rc.filter_normals = real
    assert calls == [(nf.BENT_EARLY_AT, True), (nf.BENT_EARLY_AT, False)]  # the bunny stopped, the fandisk ran on


def test_auto_does_not_use_a_filter_result_that_folds_thin_triangles():
    """The analytic rounded box's tessellation has long thin triangles (a tenth over 47:1, as in
    CAD exports). With 0.1 h noise its filtered normals bend little (Auto's first test says
    "filter"), but the vertices cannot follow them there: the filter's result folds 1 % of the
    triangles (395). Auto then runs the plain Laplacian (no fold, closer to the clean surface)
    and says why; the named filter method still runs, and warns."""
    from core.smoothing.normal_filter import FOLDED_MAX
    from samples.metrics import crease_band, denoise_errors, noisy

    m = prepare_mesh(*shapes.rounded_box(20000))
    Vn, h = noisy(m.V, m.F, 0.1)
    E0, w0 = np.zeros((0, 2), int), np.zeros((0, 2))
    Nc = face_normals_areas(m.V, m.F)[0]

    def flips(X):
        return int(np.sum(np.einsum("ij,ij->i", face_normals_areas(X, m.F)[0], Nc) < 0))

    auto = smooth_keeping_lines(Vn, m.F, idx=E0, w=w0)
    named = smooth_keeping_lines(Vn, m.F, idx=E0, w=w0, method="bilateral")
    assert auto.method == "laplacian" and auto.filter_folded > 5 * FOLDED_MAX * len(m.F) and not auto.warnings
    assert named.method == "bilateral" and named.filter_folded == auto.filter_folded
    assert flips(named.X) > 100 and any("triangles folded" in w for w in named.warnings)
    assert flips(auto.X) == 0
    band = crease_band(m.V, m.F)
    rms = [denoise_errors(r.X, m.V, m.F, band, h)["rms_h"] for r in (auto, named)]
    assert rms[0] < rms[1], rms


def test_auto_on_organic_meshes_takes_the_solves_cross_validation_picks(shared_meshes):
    """Auto's plain Laplacian takes as many solves as generalized cross-validation picks, so it
    neither keeps the noise of a noisy scan nor smooths a clean one away: closer to the clean
    surface than the fixed 10 solves at every noise level (bunny measured: sigma 0.3 h 0.113
    against 0.123 h, 0.1 h 0.063 against 0.105, clean 0.030 against 0.102), and on an analytic
    rounded box with 0.3 h noise (0.063 against 0.075 h: it wants more than 10)."""
    from samples.meshfile import read_mesh
    from samples.metrics import crease_band, denoise_errors, noisy

    E0, w0 = np.zeros((0, 2), int), np.zeros((0, 2))
    V, faces = read_mesh(shared_meshes / "libigl_bunny.off")
    m = prepare_mesh(V, faces)
    box = prepare_mesh(*shapes.rounded_box(6000))
    for mesh, sigma, most in ((m, 0.3, 0.95), (m, 0.1, 0.7), (m, 0.0, 0.4), (box, 0.3, 0.9)):
        Vn, h = noisy(mesh.V, mesh.F, sigma) if sigma else (mesh.V, mesh.h)
        band = crease_band(mesh.V, mesh.F)
        auto = smooth_keeping_lines(Vn, mesh.F, idx=E0, w=w0)
        plain = smooth_keeping_lines(Vn, mesh.F, idx=E0, w=w0, method="laplacian")
        assert auto.method == "laplacian" and plain.iterations == 10
        a, p = (denoise_errors(r.X, mesh.V, mesh.F, band, h)["rms_h"] for r in (auto, plain))
        assert a <= most * p, (sigma, auto.iterations, a, p)
        if sigma == 0:
            assert auto.iterations <= 2  # a clean mesh is barely touched
        if mesh is box:
            assert auto.iterations > 10


def test_cross_validation_scores_match_the_exact_trace():
    """GCV with Hutchinson's trace estimate against GCV with the exact tr(S^k) (dense S on a
    small noisy mesh): the scores agree within 5 % and pick the same number of solves."""
    import dataclasses

    import scipy.sparse as sp

    from core.mesh.laplacian import uniform_laplacian
    from core.smoothing.cross_validation import cross_validated_smoothing
    from samples.metrics import noisy

    V, F = shapes.rounded_box(600)
    Vn, _ = noisy(V, F, 0.3)
    m = prepare_mesh(Vn, F)
    L = uniform_laplacian(len(Vn), m.E)
    S = np.linalg.inv((L.T @ L + sp.identity(len(Vn))).toarray())  # one solve of the plain Laplacian
    normals_of = lambda P: dataclasses.replace(m, V=P).vertex_normals()  # noqa: E731
    X, k, scores = cross_validated_smoothing(lambda Y: S @ Y, Vn, normals_of, max_steps=15, probes=64)
    N = normals_of(S @ S @ S @ S @ S @ Vn)  # the 5-solve copy's normals, as the module takes them
    exact, Sk, Xk = [], np.eye(len(Vn)), Vn
    for _ in range(len(scores)):
        Sk, Xk = S @ Sk, S @ Xk
        r = np.einsum("ij,ij->i", Vn - Xk, N)
        exact.append(np.mean(r * r) / (1 - np.trace(Sk) / len(Vn)) ** 2)
    assert np.allclose(scores, exact, rtol=0.05), (scores, exact)
    assert k == int(np.argmin(exact)) + 1 and k > 1
    assert np.allclose(X, np.linalg.matrix_power(S, k) @ Vn)


def test_first_guesses_from_the_steps_before_save_iterations_and_change_nothing():
    """Auto's solves start from 3 X_(k-1) - 3 X_(k-2) + X_(k-3) (cross_validation.first_guess)
    instead of X_(k-1): the same pick and the same shape to the solver's tolerance, in fewer
    CG iterations (a noisy rounded box, the plain Laplacian step)."""
    import dataclasses

    import scipy.sparse as sp
    import scipy.sparse.linalg as spla

    from core.mesh.laplacian import uniform_laplacian
    from core.smoothing.cross_validation import cross_validated_smoothing, first_guess
    from samples.metrics import noisy

    V, F = shapes.rounded_box(6000)
    Vn, _ = noisy(V, F, 0.3)
    m = prepare_mesh(Vn, F)
    L = uniform_laplacian(len(Vn), m.E)
    A = (L.T @ L + sp.identity(len(Vn))).tocsr()
    count = [0]

    def step(Y, guess=None):
        x0 = Y if guess is None else guess
        out = np.empty_like(Y)
        for c in range(Y.shape[1]):
            out[:, c] = spla.cg(A, Y[:, c], x0=x0[:, c], rtol=1e-7, atol=0.0,  # GCV_RTOL
                                callback=lambda _: count.__setitem__(0, count[0] + 1))[0]
        return out

    normals_of = lambda P: dataclasses.replace(m, V=P).vertex_normals()  # noqa: E731
    runs = {}
    for guesses in (False, True):
        count[0] = 0
        X, k, scores = cross_validated_smoothing(step, Vn, normals_of, probes=2, guesses=guesses)
        runs[guesses] = (X, k, scores, count[0])
    (X0, k0, s0, n0), (X1, k1, s1, n1) = runs[False], runs[True]
    assert k0 == k1 > 3 and np.allclose(s0, s1, rtol=1e-6)
    assert np.abs(X0 - X1).max() <= 1e-5 * np.abs(Vn).max()  # 20 solves to 1e-7 each (condition <= 5)
    assert n1 < 0.9 * n0, (n0, n1)  # measured: 822 -> 684, 17 % fewer
    # the guess itself: much nearer the next step than the current shape is
    Xs = [Vn]
    for _ in range(4):
        Xs.append(spla.spsolve(A.tocsc(), Xs[-1]))
    nxt = spla.spsolve(A.tocsc(), Xs[-1])
    g = first_guess(Xs[-1], [Xs[-2], Xs[-3]])
    assert np.linalg.norm(g - nxt) < 0.3 * np.linalg.norm(Xs[-1] - nxt)
    assert first_guess(Xs[-1], [Xs[-2]]) is None


def test_cg_columns_on_threads_solve_as_alone(monkeypatch):
    """The CG solver runs its columns side by side on the thread pool, and the probes' solve
    beside the positions': each column is the same as solved alone on one thread, to the last
    bit, and meets its tolerance; the whole Auto smoothing gives the same shape either way."""
    import scipy.sparse as sp

    import core.parallel as par
    import core.smoothing.cross_validation as cv
    import core.smoothing.ridge_constrained as rc
    from core.mesh.laplacian import uniform_laplacian
    from samples.metrics import noisy

    V, F = shapes.rounded_box(6000)
    Vn, _ = noisy(V, F, 0.3)
    m = prepare_mesh(Vn, F)
    A = (uniform_laplacian(len(Vn), m.E).T @ uniform_laplacian(len(Vn), m.E) + sp.identity(len(Vn))).tocsr()
    B = np.random.default_rng(1).normal(size=(len(Vn), 4))
    cg = rc._CG(A, "k")
    X = cg.solve(B, key="k", x0=np.zeros_like(B), rtol=1e-9)
    for c in range(4):
        alone = rc._pcg(A, A.diagonal(), B[:, c], np.zeros(len(Vn)), 1e-9)
        assert np.array_equal(X[:, c], alone)
        assert np.linalg.norm(B[:, c] - A @ X[:, c]) <= 1e-9 * np.linalg.norm(B[:, c])
    assert not rc._pcg(A, A.diagonal(), np.zeros(len(Vn)), B[:, 0], 1e-9).any()  # b = 0: x = 0 at once
    with pytest.raises(rc.SolverError, match="did not converge"):
        rc._pcg(A, A.diagonal(), B[:, 0], np.zeros(len(Vn)), 1e-12, maxiter=3)

    kw = dict(idx=np.zeros((0, 2), np.int64), w=np.zeros((0, 2)), method="auto", cache=FactorCache())
    threaded = smooth_keeping_lines(Vn, F, **kw)
    for mod in (par, cv):
        monkeypatch.setattr(mod, "THREADS", 1)
    monkeypatch.setattr(rc, "map_blocks", lambda fn, sl: par.map_blocks(fn, sl, threads=1))
    single = smooth_keeping_lines(Vn, F, **{**kw, "cache": FactorCache()})
    assert threaded.method == single.method == "laplacian" and threaded.iterations == single.iterations > 3
    assert np.array_equal(threaded.X, single.X)
