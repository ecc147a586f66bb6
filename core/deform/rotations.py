"""Batched closest rotations (the ARAP local step) without a Python loop or LAPACK per matrix.

For covariances S (n, 3, 3) the rotation R in SO(3) maximising tr(R^T S) (i.e. minimising
sum_j w_j |x_j - R v_j|^2 for S = sum_j w_j x_j v_j^T) is R = U diag(1, 1, det) V^T from
S = U Sigma V^T (Kabsch; Sorkine & Alexa 2007, §3). V and Sigma^2 come from cyclic Jacobi
sweeps on S^T S; U's first two columns from S V by Gram-Schmidt, u3 = u1 x u2 and
v3 = v1 x v2, which gives det(R) = +1 directly and stays well defined for rank-2 S (flat
neighbourhoods). Everything runs on structure-of-arrays copies of the 3 x 3 entries, so each
step is one contiguous vector operation over the batch. ``improve_rotations`` is the cheap
warm-started variant ARAP uses after its first iteration.
"""

from __future__ import annotations

import numpy as np

__all__ = ["closest_rotations", "improve_rotations", "rotations_to_quaternions"]

_PAIRS = ((0, 1, 2), (0, 2, 1), (1, 2, 0))


def _jacobi(a: dict, v: list, sweeps: int) -> None:
    """In-place cyclic Jacobi on the symmetric entries a[(i, j)], i <= j; rotations go into v."""

    def key(i, j):
        return (i, j) if i <= j else (j, i)

    with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
        for _ in range(sweeps):
            for p, q, r in _PAIRS:
                apq = a[(p, q)]
                theta = (a[(q, q)] - a[(p, p)]) / (2.0 * apq)
                t = np.sign(theta) / (np.abs(theta) + np.sqrt(theta * theta + 1.0))
                t[theta == 0] = 1.0
                t[~np.isfinite(theta)] = 0.0  # apq == 0: nothing to rotate
                c = 1.0 / np.sqrt(t * t + 1.0)
                s = t * c
                a[(p, p)] = a[(p, p)] - t * apq
                a[(q, q)] = a[(q, q)] + t * apq
                a[(p, q)] = np.zeros_like(apq)
                arp, arq = a[key(r, p)], a[key(r, q)]
                a[key(r, p)] = c * arp - s * arq
                a[key(r, q)] = s * arp + c * arq
                for k in range(3):
                    vp, vq = v[3 * k + p], v[3 * k + q]
                    v[3 * k + p] = c * vp - s * vq
                    v[3 * k + q] = s * vp + c * vq


def _cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _normalise(a):
    nrm = np.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])
    inv = 1.0 / np.maximum(nrm, 1e-300)
    return [a[0] * inv, a[1] * inv, a[2] * inv], nrm


CHUNK = 4096  # cache-sized blocks: temporaries stay in L2 instead of fresh pages


def closest_rotations(S: np.ndarray, sweeps: int = 5) -> np.ndarray:
    """R (n, 3, 3) in SO(3) maximising tr(R^T S) for each S (n, 3, 3) (exact: Jacobi sweeps)."""
    n = len(S)
    R = np.empty((n, 3, 3))
    for s0 in range(0, n, CHUNK):
        sl = slice(s0, min(n, s0 + CHUNK))
        R[sl] = _block(S[sl], sweeps)
    return R


def _block(S, sweeps):
    n = len(S)
    s = [np.ascontiguousarray(S[:, i, j]) for i in range(3) for j in range(3)]  # row-major SoA
    # A = S^T S
    a = {(i, j): s[i] * s[j] + s[3 + i] * s[3 + j] + s[6 + i] * s[6 + j] for i in range(3) for j in range(i, 3)}
    v = [np.ones(n) if i == j else np.zeros(n) for i in range(3) for j in range(3)]
    _jacobi(a, v, sweeps)
    lam = np.stack([a[(0, 0)], a[(1, 1)], a[(2, 2)]], axis=1)
    order = np.argsort(-lam, axis=1)
    # eigenvector columns of the two largest eigenvalues: v[3 * i + j] is component i of column j
    v1 = [np.choose(order[:, 0], [v[3 * i], v[3 * i + 1], v[3 * i + 2]]) for i in range(3)]
    v2 = [np.choose(order[:, 1], [v[3 * i], v[3 * i + 1], v[3 * i + 2]]) for i in range(3)]
    v3 = _cross(v1, v2)
    b1 = [s[3 * i] * v1[0] + s[3 * i + 1] * v1[1] + s[3 * i + 2] * v1[2] for i in range(3)]
    b2 = [s[3 * i] * v2[0] + s[3 * i + 1] * v2[1] + s[3 * i + 2] * v2[2] for i in range(3)]
    u1, s1 = _normalise(b1)
    d = u1[0] * b2[0] + u1[1] * b2[1] + u1[2] * b2[2]
    u2, s2 = _normalise([b2[i] - d * u1[i] for i in range(3)])
    rank1 = s2 <= 1e-12 * np.maximum(s1, 1e-300)
    if np.any(rank1):  # any unit vector orthogonal to u1 completes the frame
        helper = np.where(np.abs(u1[0][rank1]) < 0.6, 0, 1)
        e = [np.where(helper == 0, 1.0, 0.0), np.where(helper == 1, 1.0, 0.0), np.zeros(int(rank1.sum()))]
        w, _ = _normalise(_cross([u1[i][rank1] for i in range(3)], e))
        for i in range(3):
            u2[i][rank1] = w[i]
    u3 = _cross(u1, u2)
    R = np.empty((n, 3, 3))
    for i in range(3):
        for j in range(3):
            R[:, i, j] = u1[i] * v1[j] + u2[i] * v2[j] + u3[i] * v3[j]
    R[s1 <= 1e-300] = np.eye(3)
    return R


def rotations_to_quaternions(R: np.ndarray) -> np.ndarray:
    """Unit quaternions (n, 4) = (w, x, y, z) of rotations R (n, 3, 3) (Shepperd's method)."""
    m = R
    tr = m[:, 0, 0] + m[:, 1, 1] + m[:, 2, 2]
    cand = np.stack([tr, m[:, 0, 0], m[:, 1, 1], m[:, 2, 2]], axis=1)
    k = np.argmax(cand, axis=1)
    q = np.empty((len(R), 4))
    for case in range(4):
        s_ = k == case
        if not np.any(s_):
            continue
        a = m[s_]
        if case == 0:
            t = np.sqrt(1.0 + a[:, 0, 0] + a[:, 1, 1] + a[:, 2, 2]) * 2
            q[s_] = np.stack([0.25 * t, (a[:, 2, 1] - a[:, 1, 2]) / t, (a[:, 0, 2] - a[:, 2, 0]) / t,
                              (a[:, 1, 0] - a[:, 0, 1]) / t], 1)
        elif case == 1:
            t = np.sqrt(1.0 + a[:, 0, 0] - a[:, 1, 1] - a[:, 2, 2]) * 2
            q[s_] = np.stack([(a[:, 2, 1] - a[:, 1, 2]) / t, 0.25 * t, (a[:, 0, 1] + a[:, 1, 0]) / t,
                              (a[:, 0, 2] + a[:, 2, 0]) / t], 1)
        elif case == 2:
            t = np.sqrt(1.0 - a[:, 0, 0] + a[:, 1, 1] - a[:, 2, 2]) * 2
            q[s_] = np.stack([(a[:, 0, 2] - a[:, 2, 0]) / t, (a[:, 0, 1] + a[:, 1, 0]) / t, 0.25 * t,
                              (a[:, 1, 2] + a[:, 2, 1]) / t], 1)
        else:
            t = np.sqrt(1.0 - a[:, 0, 0] - a[:, 1, 1] + a[:, 2, 2]) * 2
            q[s_] = np.stack([(a[:, 1, 0] - a[:, 0, 1]) / t, (a[:, 0, 2] + a[:, 2, 0]) / t,
                              (a[:, 1, 2] + a[:, 2, 1]) / t, 0.25 * t], 1)
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def improve_rotations(S: np.ndarray, q: np.ndarray, steps: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """Warm-started local step: ``steps`` power iterations on Horn's (1987) 4 x 4 matrix N(S),
    shifted to be positive semi-definite, from the quaternions q (n, 4) of the previous rotations.

    The Rayleigh quotient q^T N q = tr(R^T S) never decreases under a power iteration of a PSD
    matrix, so the ARAP energy never increases through this step; repeated over iterations it
    converges to the exact closest rotation. Returns (R (n, 3, 3), q (n, 4)).
    """
    n = len(S)
    R = np.empty((n, 3, 3))
    Q = np.empty((n, 4))
    for s0 in range(0, n, CHUNK):
        sl = slice(s0, min(n, s0 + CHUNK))
        R[sl], Q[sl] = _improve_block(S[sl], q[sl], steps)
    return R, Q


def _improve_block(S, q, steps):
    # M = S^T: Horn's correlation sum_j v_j x_j^T for S = sum_j x_j v_j^T
    s = [np.ascontiguousarray(S[:, i, j]) for i in range(3) for j in range(3)]
    xx, xy, xz, yx, yy, yz, zx, zy, zz = s[0], s[3], s[6], s[1], s[4], s[7], s[2], s[5], s[8]
    n00 = xx + yy + zz
    n01 = yz - zy
    n02 = zx - xz
    n03 = xy - yx
    n11 = xx - yy - zz
    n12 = xy + yx
    n13 = zx + xz
    n22 = -xx + yy - zz
    n23 = yz + zy
    n33 = -xx - yy + zz
    shift = np.sqrt(3.0 * sum(v * v for v in s))  # >= |every eigenvalue of N|
    n00, n11, n22, n33 = n00 + shift, n11 + shift, n22 + shift, n33 + shift
    w, x, y, z = (np.ascontiguousarray(q[:, k]) for k in range(4))
    for _ in range(steps):
        w, x, y, z = (n00 * w + n01 * x + n02 * y + n03 * z, n01 * w + n11 * x + n12 * y + n13 * z,
                      n02 * w + n12 * x + n22 * y + n23 * z, n03 * w + n13 * x + n23 * y + n33 * z)
        inv = 1.0 / np.maximum(np.sqrt(w * w + x * x + y * y + z * z), 1e-300)
        w, x, y, z = w * inv, x * inv, y * inv, z * inv
    R = np.empty((len(S), 3, 3))
    R[:, 0, 0] = 1 - 2 * (y * y + z * z)
    R[:, 0, 1] = 2 * (x * y - z * w)
    R[:, 0, 2] = 2 * (x * z + y * w)
    R[:, 1, 0] = 2 * (x * y + z * w)
    R[:, 1, 1] = 1 - 2 * (x * x + z * z)
    R[:, 1, 2] = 2 * (y * z - x * w)
    R[:, 2, 0] = 2 * (x * z - y * w)
    R[:, 2, 1] = 2 * (y * z + x * w)
    R[:, 2, 2] = 1 - 2 * (x * x + y * y)
    return R, np.stack([w, x, y, z], axis=1)
