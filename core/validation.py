"""The one validation layer every public function of ``core`` passes its arrays through.

Each check returns the array in the dtype and shape the algorithms use, or raises an
:class:`~core.errors.InputError` subclass whose message names the input, how many entries are
wrong and what to do about it. Mesh-level repairs that every stage shares (dropping degenerate
triangles, leaving unreferenced vertices alone) live in :func:`usable_triangles` so that the
same mesh never works in one operator and fails in another.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .errors import EmptyInputError, IndexRangeError, InputError, NonFiniteError

__all__ = [
    "as_vertices",
    "as_triangles",
    "as_points",
    "as_indices",
    "as_vertex_mask",
    "as_per_vertex",
    "check_faces_input",
    "face_array",
    "Polygons",
    "usable_triangles",
    "unreferenced_vertices",
]


def _where(bad: np.ndarray, limit: int = 5) -> str:
    idx = np.flatnonzero(bad)
    more = "" if len(idx) <= limit else f", ... ({len(idx)} in all)"
    return ", ".join(map(str, idx[:limit].tolist())) + more


def as_vertices(V, name: str = "vertices", *, allow_empty: bool = False) -> np.ndarray:
    """(n, 3) float64 with finite coordinates."""
    try:
        A = np.asarray(V, dtype=np.float64)
    except (TypeError, ValueError) as ex:
        raise InputError(f"{name}: expected an (n, 3) array of numbers ({ex})") from None
    if A.ndim != 2 or A.shape[1] != 3:
        raise InputError(f"{name}: expected an (n, 3) array of positions, got shape {A.shape}")
    if len(A) == 0 and not allow_empty:
        raise EmptyInputError(f"{name}: the mesh has no vertices")
    if not np.isfinite(A).all():  # the per-row test only to report
        bad = ~np.isfinite(A).all(axis=1)
        raise NonFiniteError(f"{name}: {int(bad.sum())} of {len(A)} vertices have non-finite (NaN or inf) "
                             f"coordinates (indices {_where(bad)}); fix or delete them before running Crestline")
    return np.ascontiguousarray(A)


def _integral(F, name: str) -> np.ndarray:
    A = np.asarray(F)
    if A.dtype == object:
        raise InputError(f"{name}: expected integer vertex indices, got objects")
    if A.size and not np.issubdtype(A.dtype, np.integer):
        raise InputError(f"{name}: vertex indices must be integers, got {A.dtype} (indices are never fractional; "
                         "convert with .astype(int) only if the values are whole numbers)")
    return A.astype(np.int64, copy=False)


class Polygons(NamedTuple):
    """Polygons as Blender stores them: the corner vertices of every polygon one after another
    (L,) and each polygon's corner count (P,). Accepted wherever faces are: checked and
    triangulated without a Python loop over polygons (a list of 100k polygon arrays costs ~1 s)."""

    corners: np.ndarray
    sizes: np.ndarray


def face_array(faces) -> np.ndarray | None:
    """``faces`` as a 2-D array, or None for a ragged list of polygons (or ``Polygons``)."""
    if isinstance(faces, Polygons):
        return None
    if isinstance(faces, np.ndarray):
        return faces
    try:
        A = np.asarray(faces)
    except ValueError:  # ragged: polygons of different sizes
        return None
    return A if A.dtype != object and A.ndim == 2 else None


def check_faces_input(faces, n: int, name: str = "faces") -> None:
    """Refuse faces that are not integral, have fewer than 3 corners or index outside n vertices.

    ``faces`` is an (m, k >= 3) integer array, a sequence of polygons or ``Polygons``."""
    A = face_array(faces)
    if isinstance(faces, Polygons):
        flat, sizes = _integral(faces.corners, name).ravel(), _integral(faces.sizes, name).ravel()
        short = sizes < 3
        if short.any():
            raise InputError(f"{name}: {int(short.sum())} polygons have fewer than 3 corners "
                             f"(polygons {_where(short)})")
        if int(sizes.sum()) != flat.size:
            raise InputError(f"{name}: the polygon sizes add up to {int(sizes.sum())} corners, but there are "
                             f"{flat.size}")
    elif A is not None:
        A = _integral(A, name)
        if A.ndim != 2 or (A.size and A.shape[1] < 3):
            raise InputError(f"{name}: expected an (m, 3) or (m, 4) index array or a list of polygons, "
                             f"got shape {A.shape}")
        flat = A.ravel()
    else:
        polys = [_integral(p, name).ravel() for p in faces]
        short = np.array([len(p) < 3 for p in polys], bool)
        if short.any():
            raise InputError(f"{name}: {int(short.sum())} polygons have fewer than 3 corners "
                             f"(polygons {_where(short)})")
        flat = np.concatenate(polys) if polys else np.zeros(0, np.int64)
    if flat.size and (flat.min() < 0 or flat.max() >= n):
        bad = (flat < 0) | (flat >= n)
        raise IndexRangeError(f"{name}: {int(bad.sum())} face corners index outside the {n} vertices "
                              f"(largest {int(flat.max())}, smallest {int(flat.min())}); the faces do not "
                              "belong to these vertices")


def as_triangles(F, n: int, name: str = "faces") -> np.ndarray:
    """(m, 3) int64 triangle indices into n vertices (m >= 1)."""
    A = _integral(F, name)
    if A.ndim != 2 or A.shape[1] != 3:
        raise InputError(f"{name}: expected an (m, 3) array of triangles, got shape {A.shape}")
    if len(A) == 0:
        raise EmptyInputError(f"{name}: the mesh has no faces")
    check_faces_input(A, n, name)
    return np.ascontiguousarray(A)


def as_points(P, name: str, rows: int | None = None, *, width: int = 3) -> np.ndarray:
    """(p, width) float64, finite; ``rows`` when the count is prescribed."""
    try:
        A = np.asarray(P, dtype=np.float64)
    except (TypeError, ValueError) as ex:
        raise InputError(f"{name}: expected an array of numbers ({ex})") from None
    if A.size == 0:
        A = A.reshape(0, width) if width > 1 else A.reshape(0)
    if width > 1 and (A.ndim != 2 or A.shape[1] != width):
        raise InputError(f"{name}: expected a (p, {width}) array, got shape {A.shape}")
    if width == 1:
        A = A.reshape(-1)
    if rows is not None and len(A) != rows:
        raise InputError(f"{name}: expected {rows} rows (one per point), got {len(A)}")
    if not np.isfinite(A).all():  # the per-row test only to report
        bad = ~np.isfinite(A).all(axis=1) if A.ndim == 2 else ~np.isfinite(A)
        raise NonFiniteError(f"{name}: {int(bad.sum())} of {len(A)} entries are NaN or inf "
                             f"(rows {_where(bad)})")
    return A


def as_indices(idx, n: int, name: str, *, width: int | None = None) -> np.ndarray:
    """int64 indices in [0, n); (p, width) when ``width`` is given, else flat."""
    A = _integral(idx, name)
    if width is not None:
        if A.size == 0:
            A = A.reshape(0, width)
        if A.ndim != 2 or A.shape[1] != width:
            raise InputError(f"{name}: expected a (p, {width}) index array, got shape {A.shape}")
    else:
        A = A.reshape(-1)
    if A.size and (A.min() < 0 or A.max() >= n):
        raise IndexRangeError(f"{name}: {int(np.sum((A < 0) | (A >= n)))} indices outside 0..{n - 1}")
    return A


def as_vertex_mask(mask, n: int, name: str) -> np.ndarray:
    """(n,) bool from a bool mask or an index list."""
    A = np.asarray(mask)
    if A.dtype == bool:
        if A.shape != (n,):
            raise InputError(f"{name}: a mask needs one entry per vertex ({n}), got shape {A.shape}")
        return A
    out = np.zeros(n, bool)
    out[as_indices(A, n, name)] = True
    return out


def as_per_vertex(a, n: int, name: str) -> np.ndarray:
    """(n,) float64, finite."""
    A = as_points(a, name, width=1)
    if len(A) != n:
        raise InputError(f"{name}: expected one value per vertex ({n}), got {len(A)}")
    return A


def usable_triangles(V: np.ndarray, F: np.ndarray, area_tol: float = 1e-10) -> np.ndarray:
    """(m,) bool: triangles with three distinct corners and area above ``area_tol * h**2``.

    The rule of ``prepare_mesh``; every solver drops the others (their cotangents and vertex
    areas are undefined)."""
    rep = (F[:, 0] == F[:, 1]) | (F[:, 1] == F[:, 2]) | (F[:, 2] == F[:, 0])
    Vt = np.ascontiguousarray(np.asarray(V, float).T)  # structure of arrays: 3-4x faster than (m, 3, 3)
    p = [np.take(Vt, np.ascontiguousarray(F[:, k]), axis=1) for k in range(3)]
    el = [np.sqrt(np.sum((p[k] - p[(k + 1) % 3]) ** 2, axis=0)) for k in range(3)]
    ok = ~rep
    h0 = float((el[0][ok].sum() + el[1][ok].sum() + el[2][ok].sum()) / (3 * ok.sum())) if ok.any() else 0.0
    u, w = p[1] - p[0], p[2] - p[0]
    c2 = (u[1] * w[2] - u[2] * w[1]) ** 2 + (u[2] * w[0] - u[0] * w[2]) ** 2 + (u[0] * w[1] - u[1] * w[0]) ** 2
    A = 0.5 * np.sqrt(c2)
    return ok & (A > area_tol * max(h0, np.finfo(float).tiny) ** 2)


def unreferenced_vertices(F: np.ndarray, n: int) -> np.ndarray:
    """(n,) bool: vertices no triangle uses (loose vertices; they never move)."""
    used = np.zeros(n, bool)
    used[F.ravel()] = True
    return ~used
