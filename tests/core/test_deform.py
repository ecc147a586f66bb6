"""Laplacian editing and ARAP against exact answers and an independent reference."""

from pathlib import Path

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from core.deform.deformers import ARAPDeformer, DeformSystem, LaplacianDeformer
from core.deform.job import deform_to_curves
from core.errors import CrestlineError, OptionError, SolverError
from core.linalg.cache import FactorCache
from core.linalg.solvers import SPDSolver, available_backends
from core.lines.binding import rows_matrix, stack_lines
from core.mesh.laplacian import cotangent_laplacian, uniform_laplacian
from samples import shapes
from samples.meshfile import read_mesh

SHARED = Path(__file__).resolve().parents[3] / "shared" / "meshes"


def random_edge_constraints(V, F, k, seed=0):
    rng = np.random.default_rng(seed)
    E = np.unique(np.sort(F[:, [0, 1]], 1), axis=0)
    sel = E[rng.choice(len(E), k, replace=False)]
    t = rng.random(k)
    w = np.stack([1 - t, t], 1)
    return sel, w, w[:, :1] * V[sel[:, 0]] + w[:, 1:] * V[sel[:, 1]]


@pytest.fixture(scope="module")
def egg():
    V, F = shapes.ellipsoid(3000)
    idx, w, P = random_edge_constraints(V, F, 150)
    return V, F, idx, w, P


def deformers(V, F, idx, w, *, omega=10.0, hard=False, fixed=()):
    sysd = DeformSystem(V, F, idx, w, np.asarray(fixed, int), omega)
    return {
        "arap": ARAPDeformer(sysd, hard=hard),
        "laplacian_cotan": LaplacianDeformer(sysd, weights="cotan", hard=hard),
        "laplacian_uniform": LaplacianDeformer(sysd, weights="uniform", hard=hard),
    }


def test_laplacians_are_psd_with_constant_null_space():
    V, F = shapes.ellipsoid(500)
    E = np.unique(np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), 1), axis=0)
    Lc = cotangent_laplacian(V, F)
    assert abs(Lc - Lc.T).max() < 1e-12
    assert np.allclose(Lc @ np.ones(len(V)), 0, atol=1e-12)
    assert np.linalg.eigvalsh(Lc.toarray()).min() > -1e-9
    Lu = uniform_laplacian(len(V), E)
    assert np.allclose(Lu @ np.ones(len(V)), 0) and np.allclose(Lu.diagonal(), 1)


def test_cotangent_laplacian_single_right_triangle():
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)
    L = cotangent_laplacian(V, np.array([[0, 1, 2]])).toarray()
    # angles 90 (at 0), 45, 45: w_12 = cot90/2 = 0, w_01 = w_02 = cot45/2 = 1/2
    assert np.allclose(L, [[1, -0.5, -0.5], [-0.5, 0.5, 0], [-0.5, 0, 0.5]])


@pytest.mark.parametrize("hard", [False, True])
def test_translation_is_reproduced_by_every_method(egg, hard):
    V, F, idx, w, P = egg
    d = np.array([0.3, -0.2, 0.5])
    for name, D in deformers(V, F, idx, w, hard=hard).items():
        X = D.solve(P + d)
        assert np.abs(X - V - d).max() <= 1e-6 * 2.0, name


def test_rigid_rotation_arap_exact_uniform_laplacian_distorts(egg):
    V, F, idx, w, P = egg
    R = shapes.random_rotation(9)
    D = deformers(V, F, idx, w)
    bbox = 2.0
    err = {k: np.abs(D[k].solve(P @ R.T) - V @ R.T).max() / bbox for k in D}
    assert err["arap"] <= 1e-4
    # plain Laplacian coordinates are not rotation invariant: the known distortion, measured
    assert err["laplacian_uniform"] > 1e-2
    assert err["laplacian_cotan"] > 1e-3


def test_smooth_rotations_keep_rigid_motions_and_add_their_energy(egg):
    """SR-ARAP (beta > 0): a rigid edit is still reproduced exactly (equal rotations cost
    nothing), the energy holds beta h^2 / 4 sum_ij w_ij |R_i - R_j|^2 (checked by a loop over
    the edges), and a bend comes out with smoother rotations than plain ARAP's."""
    V, F, idx, w, P = egg
    sysd = DeformSystem(V, F, idx, w, np.zeros(0, int), 10.0)
    R = shapes.random_rotation(9)
    D = ARAPDeformer(sysd, smooth_rotations=2.0)
    assert np.abs(D.solve(P @ R.T, warm=False) - V @ R.T).max() <= 2e-4
    target = P.copy()
    top = P[:, 2] > 0.3
    target[top] = P[top] @ shapes.random_rotation(4).T * 0.9
    plain = ARAPDeformer(sysd)
    Xp = plain.solve(target, iterations=40, warm=False)
    Xs = D.solve(target, iterations=40, warm=False)
    Rs, Rp = D.rotations(Xs), plain.rotations(Xp)
    e_plain_part = ARAPDeformer(sysd).energy(Xs, Rs, target)
    by_loop = sum(wij * np.sum((Rs[i] - Rs[j]) ** 2) for (i, j), wij in zip(D.IJ, D.wij, strict=True))
    assert abs(D.energy(Xs, Rs, target) - e_plain_part - 0.25 * 2.0 * D.h**2 * by_loop) <= 1e-9 * abs(by_loop)

    def roughness(Rx):
        d = (Rx[D.IJ[:, 0]] - Rx[D.IJ[:, 1]]).reshape(-1, 9)
        return float(np.sum(D.wij * np.einsum("ij,ij->i", d, d)))
    assert roughness(Rs) < 0.5 * roughness(Rp)  # measured 0.19
    with pytest.raises(OptionError, match="rotation smoothness"):
        ARAPDeformer(sysd, smooth_rotations=-1.0)


def test_soft_handle_error_decreases_with_omega_and_hard_is_exact(egg):
    V, F, idx, w, P = egg
    target = P.copy()
    target[:20] += [0.0, 0.0, 0.2]  # move some, the rest anchor
    C = rows_matrix(idx, w, len(V))
    for method in ("arap", "laplacian_cotan", "laplacian_uniform"):
        errs = []
        for om in (0.3, 1.0, 3.0, 10.0, 100.0):
            D = deformers(V, F, idx, w, omega=om)[method]
            X = D.solve(target, **({"iterations": 30} if method == "arap" else {}))
            errs.append(np.abs(C @ X - target).max())
        assert all(a > b for a, b in zip(errs, errs[1:], strict=False)), (method, errs)
        D = deformers(V, F, idx, w, omega=1.0, hard=True)[method]
        X = D.solve(target, **({"iterations": 30} if method == "arap" else {}))
        assert np.abs(C @ X - target).max() <= 1e-9 * np.abs(target).max(), method


def test_arap_energy_never_increases(egg):
    V, F, idx, w, P = egg
    target = P.copy()
    target[:40] = target[:40] @ shapes.random_rotation(2).T * 1.1
    D = deformers(V, F, idx, w, omega=3.0)["arap"]
    D.solve(target, iterations=40, tol=0, record=True)
    e = np.array(D.energies)
    assert len(e) == 40 and np.all(np.diff(e) <= 1e-12 * abs(e[0])), np.diff(e).max()
    assert e[-1] < e[0]


def reference_arap(V, F, idx, w, target, omega, iterations):
    """Independent ARAP: dense-free, per-half-edge loops replaced by plain numpy SVD and
    scipy's spsolve on the penalised global system (no shared code with core.deform)."""
    n = len(V)
    rows, cols, vals = [], [], []
    W = {}
    for f in F:
        for k in range(3):
            i, j, o = f[(k + 1) % 3], f[(k + 2) % 3], f[k]
            a, b = V[i] - V[o], V[j] - V[o]
            cot = a @ b / np.linalg.norm(np.cross(a, b))
            key = (min(i, j), max(i, j))
            W[key] = W.get(key, 0.0) + 0.5 * cot
    E = np.array(list(W.keys()))
    we = np.maximum(np.array(list(W.values())), 0.0)  # the spec: negative weights clamped
    for (i, j), x in zip(E, we, strict=True):
        rows += [i, j, i, j]
        cols += [j, i, i, j]
        vals += [-x, -x, x, x]
    L = sp.csr_matrix((vals, (rows, cols)), shape=(n, n))
    C = sp.csr_matrix((w.ravel(), (np.repeat(np.arange(len(idx)), 2), idx.ravel())), shape=(len(idx), n))
    A = (L + omega**2 * C.T @ C).tocsc()
    X = V.copy()
    for _ in range(iterations):
        S = np.zeros((n, 3, 3))
        ev = V[E[:, 0]] - V[E[:, 1]]
        ex = X[E[:, 0]] - X[E[:, 1]]
        outer = we[:, None, None] * ex[:, :, None] * ev[:, None, :]
        np.add.at(S, E[:, 0], outer)
        np.add.at(S, E[:, 1], outer)
        U, _, Vt = np.linalg.svd(S)
        d = np.sign(np.linalg.det(U @ Vt))
        U[:, :, 2] *= d[:, None]
        R = U @ Vt
        b = np.zeros((n, 3))
        t = 0.5 * we[:, None] * np.einsum("nab,nb->na", R[E[:, 0]] + R[E[:, 1]], ev)
        np.add.at(b, E[:, 0], t)
        np.add.at(b, E[:, 1], -t)
        X = spla.spsolve(A, b + omega**2 * (C.T @ target))
    ev = V[E[:, 0]] - V[E[:, 1]]
    ex = X[E[:, 0]] - X[E[:, 1]]
    Ri, Rj = R[E[:, 0]], R[E[:, 1]]
    ri, rj = np.einsum("nab,nb->na", Ri, ev), np.einsum("nab,nb->na", Rj, ev)
    energy = 0.25 * np.sum(we * (np.sum((ex - ri) ** 2, 1) + np.sum((ex - rj) ** 2, 1)))
    energy += 0.5 * omega**2 * np.sum((C @ X - target) ** 2)
    return X, energy


@pytest.mark.skipif(not (SHARED / "libigl_bunny.off").exists(), reason="../shared/meshes is not present")
def test_arap_matches_an_independent_reference_on_a_shared_mesh():
    V, faces = read_mesh(SHARED / "libigl_bunny.off")
    F = np.array(faces)
    V = V / np.ptp(V, axis=0).max()
    idx, w, P = random_edge_constraints(V, F, 80, seed=3)
    target = P.copy()
    top = P[:, 1] > np.percentile(P[:, 1], 70)
    target[top] += [0.05, 0.02, 0.0]
    omega = 5.0
    Xr, er = reference_arap(V, F, idx, w, target, omega, 150)
    D = deformers(V, F, idx, w, omega=omega)["arap"]
    X = D.solve(target, iterations=150, tol=0, X0=V)
    e = D.energy(X, D.rotations(X), target)
    assert e >= 0 and abs(e - er) <= 1e-6 * er, (e, er)
    assert np.abs(X - Xr).max() < 1e-4


def test_fixed_vertices_stay_and_free_component_without_constraint_is_an_error():
    V1, F1 = shapes.ellipsoid(800)
    V = np.vstack([V1, V1 + [3, 0, 0]])
    F = np.vstack([F1, F1 + len(V1)])
    idx, w, P = random_edge_constraints(V1, F1, 20)
    with pytest.raises(SolverError, match="1 connected component"):
        LaplacianDeformer(DeformSystem(V, F, idx, w, np.zeros(0, int), 10.0))
    fixed = np.arange(len(V1), len(V1) + 5)  # one anchor vertex group on the second part
    D = ARAPDeformer(DeformSystem(V, F, idx, w, fixed, 10.0))
    X = D.solve(P + [0, 0, 0.1])
    assert np.array_equal(X[fixed], V[fixed])


def test_solver_backends_agree_and_a_stale_key_is_refused():
    A = sp.random(200, 200, density=0.02, random_state=1)
    A = (A @ A.T + sp.identity(200)).tocsr()
    B = np.random.default_rng(0).normal(size=(200, 3))
    sols = [SPDSolver(A, backend=b, key="k").solve(B) for b in available_backends()]
    for X in sols:
        assert np.abs(A @ X - B).max() < 1e-10
    from core.errors import StaleFactorizationError

    with pytest.raises(StaleFactorizationError):
        SPDSolver(A, backend="splu", key="k").solve(B, key="other")


def two_bumps():
    V, F = shapes.gaussian_bump(8000, 0.3, 0.18, 1.6, centres=((-0.7, 0), (0.7, 0)))
    from core import extract_feature_lines

    res = extract_feature_lines(V, F)
    pos, edges, t, cur = stack_lines(res.lines)
    return V, F, res, pos, edges, t, cur


def test_moving_one_line_keeps_the_anchored_lines_in_place():
    V, F, res, pos, edges, t, cur = two_bumps()
    ring = next(i for i, ln in enumerate(res.lines) if ln.kind == "valley" and ln.points[:, 0].mean() > 0)
    moved = pos.copy()
    moved[cur == ring] += [0.0, 0.0, 0.1]
    cache = FactorCache()
    for method in ("arap", "laplacian_cotan", "laplacian_uniform"):
        r = deform_to_curves(V, F, position=moved, rest=pos, edges=edges, t=t, curve_of_point=cur,
                             method=method, omega=100.0, cache=cache)
        assert r.anchor_error <= 1e-3 * res.h, (method, r.anchor_error / res.h)
        assert r.handle_error <= 0.05 * 0.1, (method, r.handle_error)
        assert r.n_handles == int(np.sum(cur == ring))


def test_cache_reuses_the_factorisation_while_only_targets_change():
    V, F, res, pos, edges, t, cur = two_bumps()
    cache = FactorCache()
    kw = dict(rest=pos, edges=edges, t=t, curve_of_point=cur, method="laplacian_cotan", cache=cache)
    flags = []
    for dz in (0.02, 0.04, 0.06):
        moved = pos.copy()
        moved[cur == 0] += [0, 0, dz]
        flags.append(deform_to_curves(V, F, position=moved, **kw).factorised)
    assert flags == [True, False, False] and cache.misses == 1 and cache.hits == 2
    # a different handle weight is a different system: never reuse the stale factor
    assert deform_to_curves(V, F, position=moved, omega=7.0, **kw).factorised


def test_no_moved_point_and_bad_bindings_are_clear_errors():
    V, F, res, pos, edges, t, cur = two_bumps()
    with pytest.raises(CrestlineError, match="no feature curve point has moved"):
        deform_to_curves(V, F, position=pos, rest=pos, edges=edges, t=t, curve_of_point=cur)
    Vs, Fs = shapes.ellipsoid(100)  # "the mesh was edited": fewer vertices than the bindings use
    with pytest.raises(CrestlineError, match="edited after extraction"):
        deform_to_curves(Vs, Fs, position=pos + 1, rest=pos, edges=edges, t=t, curve_of_point=cur)


def test_unbound_points_are_projected_and_pull_the_surface():
    V, F, res, pos, edges, t, cur = two_bumps()
    new = np.array([[0.0, 0.5, 0.2]])  # a drawn point above the flat part
    r = deform_to_curves(V, F, position=np.vstack([pos, new]), rest=np.vstack([pos, new]),
                         edges=np.vstack([edges, [[0, 0]]]), t=np.append(t, 0),
                         curve_of_point=np.append(cur, cur.max() + 1),
                         method="laplacian_cotan", omega=100.0)
    assert any("projected onto the surface" in w for w in r.warnings)
    assert r.n_handles == 1 and r.handle_error < 0.01


def test_region_of_interest_anchors_and_free_unmoved_lines():
    V, F, res, pos, edges, t, cur = two_bumps()
    ring = next(i for i, ln in enumerate(res.lines) if ln.kind == "valley" and ln.points[:, 0].mean() > 0)
    moved = pos.copy()
    moved[cur == ring] += [0.0, 0.0, 0.1]
    kw = dict(position=moved, rest=pos, edges=edges, t=t, curve_of_point=cur, cache=FactorCache())
    r = deform_to_curves(V, F, roi_distance=6.0, **kw)
    centres = np.concatenate([pos[cur == ring], moved[cur == ring]])
    d = np.min(np.linalg.norm(V[:, None, :] - centres[None, :, :], axis=2), axis=1)
    far = d > 6.0 * res.h
    assert far.any() and np.array_equal(r.X[far], V[far])  # outside the region: pinned exactly
    assert np.abs(r.X[d < 2 * res.h, 2] - V[d < 2 * res.h, 2]).max() > 0.05
    anchors = np.nonzero(V[:, 0] < -1.2)[0]
    r = deform_to_curves(V, F, anchors=anchors, method="laplacian_cotan", **kw)
    assert np.array_equal(r.X[anchors], V[anchors])
    r = deform_to_curves(V, F, free_unmoved_lines=True, method="laplacian_cotan", **kw)
    assert r.n_anchors == 0 and r.n_handles == int(np.sum(cur == ring))


def test_region_of_interest_by_touched_regions():
    V, F, res, pos, edges, t, cur = two_bumps()
    ring = next(i for i, ln in enumerate(res.lines) if ln.kind == "valley" and ln.points[:, 0].mean() > 0)
    moved = pos.copy()
    moved[cur == ring] += [0.0, 0.0, 0.05]
    r = deform_to_curves(V, F, position=moved, rest=pos, edges=edges, t=t, curve_of_point=cur, roi_regions=True,
                         method="laplacian_cotan", cache=FactorCache())
    left_bump = np.linalg.norm(V[:, :2] - [-0.7, 0], axis=1) < 0.3  # another region, untouched
    assert np.array_equal(r.X[left_bump], V[left_bump])
    right = np.linalg.norm(V[:, :2] - [0.7, 0], axis=1) < 0.3
    assert np.abs(r.X[right] - V[right]).max() > 0.01
