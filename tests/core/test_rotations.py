import numpy as np

from core.deform.rotations import closest_rotations, improve_rotations, rotations_to_quaternions


def svd_reference(S):
    U, _, Vt = np.linalg.svd(S)
    d = np.sign(np.linalg.det(U @ Vt))
    U[:, :, 2] *= d[:, None]
    return U @ Vt


def test_closest_rotations_match_svd_including_rank_deficient_cases():
    rng = np.random.default_rng(0)
    S = rng.normal(size=(3000, 3, 3))
    S[:100, :, 2] = 0  # rank 2 (flat neighbourhoods)
    S[100:200] = np.einsum("ni,nj->nij", rng.normal(size=(100, 3)), rng.normal(size=(100, 3)))  # rank 1
    S[200:300] = np.eye(3) * 2.0  # repeated singular values
    R = closest_rotations(S)
    assert np.allclose(np.einsum("nki,nkj->nij", R, R), np.eye(3), atol=1e-12)
    assert np.allclose(np.linalg.det(R), 1.0, atol=1e-12)
    tr = lambda X: np.einsum("nij,nij->n", X, S)  # noqa: E731
    assert np.all(tr(R) >= tr(svd_reference(S)) - 1e-10)  # as good as the SVD optimum
    full = slice(300, None)
    assert np.allclose(R[full], svd_reference(S[full]), atol=1e-9)


def test_quaternion_round_trip_and_warm_improvement_is_monotone():
    rng = np.random.default_rng(1)
    S = rng.normal(size=(2000, 3, 3)) + 3 * np.eye(3)  # well-conditioned, like ARAP covariances
    R0 = closest_rotations(S)
    q = rotations_to_quaternions(R0)
    R1, _ = improve_rotations(S, q, steps=0)
    assert np.allclose(R1, R0, atol=1e-12)
    S2 = S + 0.3 * rng.normal(size=S.shape)
    tr = lambda X: np.einsum("nij,nij->n", X, S2)  # noqa: E731
    prev = tr(R0)
    R, qq = R0, q
    for _ in range(6):
        R, qq = improve_rotations(S2, qq, steps=1)
        now = tr(R)
        assert np.all(now >= prev - 1e-12)  # never worse: the ARAP energy cannot rise
        prev = now
    R, _ = improve_rotations(S2, qq, steps=200)  # and it converges to the exact rotations
    err = np.abs(R - closest_rotations(S2)).max(axis=(1, 2))
    assert np.percentile(err, 99) < 1e-6, np.percentile(err, 99)
