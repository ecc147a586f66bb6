"""Measures of a denoised mesh against the clean one (same vertices and faces), for the tests
and the benchmarks: face-normal angular error in the crease band and elsewhere, RMS distance
to the clean surface, volume change; and how close two sets of feature lines are."""

from __future__ import annotations

import numpy as np

from core.lines.binding import bind_to_surface
from core.lines.creases import crease_edges
from core.mesh import face_normals_areas, prepare_mesh

__all__ = ["noisy", "crease_band", "denoise_errors", "line_precision_recall"]


def noisy(V: np.ndarray, F: np.ndarray, sigma_h: float, seed: int = 0) -> tuple[np.ndarray, float]:
    """V moved along its vertex normals by Gaussian noise of sigma_h mean edge lengths; (V', h)."""
    m = prepare_mesh(V, F)
    rng = np.random.default_rng(seed)
    return m.V + m.vertex_normals() * rng.normal(scale=sigma_h * m.h, size=len(m.V))[:, None], m.h


def crease_band(V: np.ndarray, F: np.ndarray, angle: float = 30.0) -> np.ndarray:
    """(m,) bool: the faces on an edge sharper than ``angle`` degrees."""
    m = prepare_mesh(V, F)
    cr, _, _ = crease_edges(m, angle)
    band = np.zeros(len(m.F), bool)
    ef = m.edge_faces[cr]
    band[ef[ef >= 0]] = True
    return band


def _volume(X, F):
    return float(np.einsum("ij,ij->i", X[F[:, 0]], np.cross(X[F[:, 1]], X[F[:, 2]])).sum() / 6.0)


def denoise_errors(X: np.ndarray, V: np.ndarray, F: np.ndarray, band: np.ndarray, h: float) -> dict:
    """crease/flat mean normal errors (degrees), RMS distance to the clean surface (in h),
    volume change (%)."""
    N0, N1 = face_normals_areas(V, F)[0], face_normals_areas(X, F)[0]
    ang = np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", N0, N1), -1.0, 1.0)))
    _, _, _, dist = bind_to_surface(V, F, X)
    return {"crease_deg": float(ang[band].mean()) if band.any() else float("nan"),
            "flat_deg": float(ang[~band].mean()), "rms_h": float(np.sqrt(np.mean(dist**2)) / h),
            "volume_pct": 100.0 * (_volume(X, F) / _volume(V, F) - 1.0)}


def _segments(lines):
    """Midpoints and lengths of every segment of the lines (records with points, closed)."""
    P, W = [np.zeros((0, 3))], [np.zeros(0)]
    for ln in lines:
        pts = np.vstack([ln.points, ln.points[:1]]) if ln.closed else ln.points
        P.append(0.5 * (pts[1:] + pts[:-1]))
        W.append(np.linalg.norm(np.diff(pts, axis=0), axis=1))
    return np.concatenate(P), np.concatenate(W)


def line_precision_recall(reference, found, h: float, within: float = 2.0) -> tuple[float, float]:
    """(the length of ``found`` within ``within`` h of a ``reference`` line over its length, and
    the converse): line-length based precision and recall (NaN when either side has no line)."""
    from scipy.spatial import cKDTree

    Pr, Wr = _segments(reference)
    Pf, Wf = _segments(found)
    if not len(Pr) or not len(Pf):
        return float("nan"), float("nan")
    precision = Wf[cKDTree(Pr).query(Pf)[0] <= within * h].sum() / Wf.sum()
    recall = Wr[cKDTree(Pf).query(Pr)[0] <= within * h].sum() / Wr.sum()
    return float(precision), float(recall)
