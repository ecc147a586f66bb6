"""Analytic test surfaces, irregularly sampled (no latitude/longitude grids).

Used by the demo, the tests and the benchmarks; each returns ``(V, F)`` with outward,
consistently oriented triangles.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull, Delaunay

__all__ = [
    "fibonacci_sphere",
    "ellipsoid",
    "torus",
    "gaussian_bump",
    "random_rotation",
    "ellipsoid_umbilics",
    "rounded_roof",
]


def fibonacci_sphere(n: int, *, jitter: float = 0.3, seed: int = 0) -> np.ndarray:
    """(n, 3) nearly uniform points on the unit sphere (Fibonacci spiral, jittered)."""
    rng = np.random.default_rng(seed)
    i = np.arange(n) + 0.5 + jitter * (rng.random(n) - 0.5)
    z = 1 - 2 * np.clip(i, 0.01, n - 0.01) / n
    phi = np.pi * (1 + 5**0.5) * np.arange(n) + jitter * (rng.random(n) - 0.5) * 2.4 / np.sqrt(n)
    r = np.sqrt(1 - z * z)
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)


def _hull_faces(P: np.ndarray) -> np.ndarray:
    """Outward triangles of the convex hull of points on a star-shaped convex surface."""
    F = ConvexHull(P).simplices.astype(np.int64)
    c = np.cross(P[F[:, 1]] - P[F[:, 0]], P[F[:, 2]] - P[F[:, 0]])
    flip = np.einsum("ij,ij->i", c, P[F].mean(1)) < 0
    F[flip] = F[flip][:, ::-1]
    return F


def ellipsoid(n: int, a: float = 1.0, b: float = 0.7, c: float = 0.5, *, seed: int = 0):
    """Triaxial ellipsoid x^2/a^2 + y^2/b^2 + z^2/c^2 = 1 with about n vertices.

    A jittered Fibonacci lattice on the unit sphere mapped by diag(a, b, c) (density varies
    smoothly by about 2x, which keeps the sampling irregular); triangulated by its convex hull.
    """
    S = fibonacci_sphere(n, seed=seed)
    V = S * [a, b, c]
    return V, _hull_faces(V)


def ellipsoid_umbilics(a: float = 1.0, b: float = 0.7, c: float = 0.5) -> np.ndarray:
    """The 4 umbilics (4, 3) of the triaxial ellipsoid a > b > c."""
    x = a * np.sqrt((a * a - b * b) / (a * a - c * c))
    z = c * np.sqrt((b * b - c * c) / (a * a - c * c))
    return np.array([[sx * x, 0.0, sz * z] for sx in (1, -1) for sz in (1, -1)])


def _periodic_delaunay(uv: np.ndarray, period: np.ndarray) -> np.ndarray:
    """Triangles of a doubly periodic point set in [0, period) (indices into uv)."""
    n = len(uv)
    offs = np.array([[i, j] for i in (-1, 0, 1) for j in (-1, 0, 1)], dtype=float) * period
    P = (uv[None, :, :] + offs[:, None, :]).reshape(-1, 2)
    T = Delaunay(P).simplices
    cen = P[T].mean(1)
    keep = np.all((cen >= 0) & (cen < period), axis=1)
    F = T[keep] % n
    return F.astype(np.int64)


def torus(n: int, R: float = 1.0, r: float = 0.4, *, seed: int = 0):
    """Torus of radii (R, r) with about n vertices, irregular (jittered) periodic Delaunay."""
    rng = np.random.default_rng(seed)
    ratio = R / r
    nv = max(4, int(round(np.sqrt(n / ratio))))
    nu = max(4, int(round(n / nv)))
    # jittered hexagonal-ish lattice in (theta, phi)
    i, j = np.meshgrid(np.arange(nu), np.arange(nv), indexing="ij")
    u = (i + 0.5 * (j % 2) + 0.35 * (rng.random(i.shape) - 0.5)) / nu
    v = (j + 0.35 * (rng.random(j.shape) - 0.5)) / nv
    uv = np.stack([u.ravel() % 1.0, v.ravel() % 1.0], axis=1)
    # scale so that the metric is roughly isotropic in the Delaunay (R vs r)
    period = np.array([ratio, 1.0])
    F = _periodic_delaunay(uv * period, period)
    th, ph = 2 * np.pi * uv[:, 0], 2 * np.pi * uv[:, 1]
    V = np.stack([(R + r * np.cos(ph)) * np.cos(th), (R + r * np.cos(ph)) * np.sin(th), r * np.sin(ph)], 1)
    c = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    tube = np.stack([R * np.cos(th), R * np.sin(th), 0 * th], 1)
    outward = V[F].mean(1) - tube[F].mean(1)
    flip = np.einsum("ij,ij->i", c, outward) < 0
    F[flip] = F[flip][:, ::-1]
    return V, F


def gaussian_bump(n: int, height: float = 0.3, sigma: float = 0.25, radius: float = 1.0, *, seed: int = 0,
                  centres=((0.0, 0.0),)):
    """z = height * sum_c exp(-|xy - c|^2 / (2 sigma^2)) over a disc of the given radius,
    about n vertices (sunflower lattice, jittered inside, round rim)."""
    rng = np.random.default_rng(seed)
    k = np.arange(n) + 0.5
    rr = radius * np.sqrt(k / n)
    th = np.pi * (1 + 5**0.5) * np.arange(n)
    jit = 0.25 * radius / np.sqrt(n) * (rng.random((n, 2)) - 0.5)
    xy = np.stack([rr * np.cos(th), rr * np.sin(th)], 1)
    xy[:-int(2 * np.sqrt(n))] += jit[:-int(2 * np.sqrt(n))]  # keep the rim round
    F = Delaunay(xy).simplices.astype(np.int64)
    # drop slivers on the convex-hull rim
    P = xy[F]
    u, v = P[:, 1] - P[:, 0], P[:, 2] - P[:, 0]
    c = u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]  # 2-D cross product (np.cross takes 3-vectors only in NumPy 2)
    F[c < 0] = F[c < 0][:, ::-1]
    e = np.linalg.norm(P - np.roll(P, -1, axis=1), axis=2)
    area = 0.5 * np.abs(c)
    q = 4 * np.sqrt(3) * area / np.sum(e**2, axis=1)
    F = F[q > 0.05]
    z = sum(height * np.exp(-((xy - np.asarray(c)) ** 2).sum(1) / (2 * sigma**2)) for c in centres)
    return np.column_stack([xy, z]), F


def random_rotation(seed: int = 0) -> np.ndarray:
    """A uniformly random (3, 3) rotation matrix."""
    rng = np.random.default_rng(seed)
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    w, x, y, z = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def capped_cylinder(n: int, radius: float = 1.0, height: float = 2.0, *, seed: int = 0):
    """Closed cylinder x^2 + y^2 = r^2, |z| <= height / 2, with flat caps and sharp rims; about n
    vertices, irregular (jittered periodic Delaunay on the side, jittered sunflower on the caps),
    the rim circles shared by side and caps."""
    rng = np.random.default_rng(seed)
    area_side = 2 * np.pi * radius * height
    area_cap = np.pi * radius**2
    spacing = np.sqrt((area_side + 2 * area_cap) / n / 0.866)
    nr = max(8, int(round(2 * np.pi * radius / spacing)))  # rim vertices
    nz = max(2, int(round(height / spacing)))
    th_rim = (np.arange(nr) + 0.3 * (rng.random(nr) - 0.5)) * 2 * np.pi / nr
    # side: rows of jittered points between the rims, plus the two rims
    rows = []
    for k in range(1, nz):
        th = (np.arange(nr) + 0.5 * (k % 2) + 0.3 * (rng.random(nr) - 0.5)) * 2 * np.pi / nr
        z = -height / 2 + (k + 0.25 * (rng.random(nr) - 0.5)) * height / nz
        rows.append(np.stack([th, z], 1))
    bottom = np.stack([th_rim, np.full(nr, -height / 2)], 1)
    top_th = th_rim + np.pi / nr
    top = np.stack([top_th, np.full(nr, height / 2)], 1)
    side = np.concatenate([bottom, top] + rows)
    # Delaunay in (arc length, z), periodic in arc length; keep triangles inside the band
    per = 2 * np.pi * radius
    uv = np.stack([side[:, 0] % (2 * np.pi) * radius, side[:, 1]], 1)
    P = np.concatenate([uv + [o, 0] for o in (-per, 0, per)])
    T = Delaunay(P).simplices
    cen = P[T].mean(1)
    T = T[(cen[:, 0] >= 0) & (cen[:, 0] < per)] % len(side)
    V_side = np.stack([radius * np.cos(side[:, 0]), radius * np.sin(side[:, 0]), side[:, 1]], 1)
    Vs = [V_side]
    Fs = [T]
    off = len(side)
    for rim_idx, rim_th, z in ((np.arange(nr), th_rim, -height / 2), (np.arange(nr, 2 * nr), top_th, height / 2)):
        m = max(1, int(area_cap / (0.866 * spacing**2)) - nr)
        k = np.arange(m) + 0.5
        rr = radius * np.sqrt(k / (m + 0.5 * nr)) * (1 - 0.5 / nr)
        th = np.pi * (1 + 5**0.5) * np.arange(m)
        inner = np.stack([rr * np.cos(th), rr * np.sin(th)], 1) + 0.2 * spacing * (rng.random((m, 2)) - 0.5)
        inner = inner[np.linalg.norm(inner, axis=1) < radius - 0.5 * spacing]
        rim = np.stack([radius * np.cos(rim_th), radius * np.sin(rim_th)], 1)
        xy = np.concatenate([rim, inner])
        Tc = Delaunay(xy).simplices
        local = np.concatenate([rim_idx, off + np.arange(len(inner))])
        Vs.append(np.column_stack([inner, np.full(len(inner), z)]))
        Fs.append(local[Tc])
        off += len(inner)
    V = np.concatenate(Vs)
    F = np.concatenate(Fs).astype(np.int64)
    c = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    cen = V[F].mean(1)
    outward = np.where(np.abs(cen[:, 2:3]) > height / 2 - 1e-9, [[0, 0, 1.0]] * np.sign(cen[:, 2:3]),
                       np.column_stack([cen[:, :2], 0 * cen[:, 2]]))
    flip = np.einsum("ij,ij->i", c, outward) < 0
    F[flip] = F[flip][:, ::-1]
    return V, F


def capped_cylinder_distance(P: np.ndarray, radius: float = 1.0, height: float = 2.0) -> np.ndarray:
    """Unsigned distance from points P (q, 3) to the surface of the capped cylinder."""
    r = np.linalg.norm(P[:, :2], axis=1)
    dr = r - radius
    dz = np.abs(P[:, 2]) - height / 2
    outside = np.sqrt(np.maximum(dr, 0) ** 2 + np.maximum(dz, 0) ** 2)
    inside = np.minimum(np.maximum(dr, dz), 0)
    return np.abs(outside + inside)


def rounded_box(n: int, p: float = 6.0, size=(1.0, 1.0, 1.0), *, seed: int = 0):
    """Superellipsoid |x/a|^p + |y/b|^p + |z/c|^p = 1 (a rounded box with gently curved faces
    and rounded edges for p ~ 4-8), about n vertices; the sphere lattice is mapped radially onto
    the surface and triangulated by its convex hull."""
    S = fibonacci_sphere(n, seed=seed)
    a = np.asarray(size, float)
    r = (np.sum(np.abs(S / a) ** p, axis=1)) ** (-1.0 / p)
    V = S * r[:, None]
    return V, _hull_faces(V)


def filleted_box(k: int = 24, half: float = 1.0, radius: float = 0.25):
    """A box with rounded edges and corners: the points at distance ``radius`` outside the box
    [-b, b]^3, b = half - radius (flat faces, quarter-cylinder fillets, sphere-octant corners),
    as a regular grid of k x k quads a face on the cube [-half, half]^3 pushed onto that surface
    (q = clamp(p, -b, b), x = q + radius (p - q) / |p - q|), each quad split along a diagonal.
    Returns (V, F); ``filleted_box_distance`` is the exact distance to that surface."""
    b = half - radius
    s = np.linspace(-half, half, k + 1)
    u, v = np.meshgrid(s, s, indexing="ij")
    u, v = u.ravel(), v.ravel()
    one = np.full_like(u, half)
    faces_pts = []
    for axis in range(3):  # the six faces, each with outward winding
        for sign in (1.0, -1.0):
            P = np.empty((len(u), 3))
            a1, a2 = (axis + 1) % 3, (axis + 2) % 3
            P[:, axis], P[:, a1], P[:, a2] = sign * one, u, v * sign
            faces_pts.append(P)
    P = np.concatenate(faces_pts)
    key = np.round(P / (2 * half / k)).astype(np.int64)  # merge the grid points shared by faces
    _, first, inv = np.unique(key, axis=0, return_index=True, return_inverse=True)
    inv = inv.ravel()
    g = (np.arange(k)[:, None] * (k + 1) + np.arange(k)[None, :]).ravel()
    quads = np.stack([g, g + k + 1, g + k + 2, g + 1], 1)
    F = np.concatenate([inv[quads + f * len(u)] for f in range(6)])
    F = np.concatenate([F[:, [0, 1, 2]], F[:, [0, 2, 3]]])
    Q = P[first]
    q = np.clip(Q, -b, b)
    d = Q - q
    V = q + radius * d / np.linalg.norm(d, axis=1)[:, None]
    return V, F


def filleted_box_distance(P: np.ndarray, half: float = 1.0, radius: float = 0.25) -> np.ndarray:
    """Unsigned distance of points P to the surface of ``filleted_box`` (points outside the box
    core and inside alike)."""
    b = half - radius
    a = np.abs(P) - b
    outside = np.linalg.norm(np.maximum(a, 0.0), axis=1) + np.minimum(a.max(axis=1), 0.0)
    return np.abs(outside - radius)


def rounded_roof(n: int = 21, drop: float = 0.5):
    """A 60-degree roof ridge along x = 0 on an n x n grid over [-1, 1]^2, lowered by ``drop`` x
    slope x h at three of its vertices (drop 0.5: the ridge's edges there are 32 and 44 degrees,
    60 elsewhere; a crease broken below a 35-degree threshold). (V, F)."""
    x = np.linspace(-1.0, 1.0, n)
    X, Y = np.meshgrid(x, x, indexing="ij")
    s = np.tan(np.radians(30.0))
    Z = -s * np.abs(X)
    Z[n // 2, 8:11] -= drop * s * (x[1] - x[0])
    idx = np.arange(n * n).reshape(n, n)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    return np.c_[X.ravel(), Y.ravel(), Z.ravel()], np.r_[np.c_[a, b, c], np.c_[a, c, d]]
