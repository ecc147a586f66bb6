"""Minimal OFF / OBJ readers for scripts, tests and benchmarks (polygons, no materials)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from core.errors import MeshError

__all__ = ["read_mesh"]


def _read_off(text: str):
    toks = [ln.split("#")[0].strip() for ln in text.splitlines()]
    toks = [t for t in toks if t]
    head = toks[0].split()
    if not head[0].endswith("OFF"):
        raise MeshError("not an OFF file")
    counts = head[1:] if len(head) > 1 else toks[1].split()
    body = toks[1:] if len(head) > 1 else toks[2:]
    nv, nf = int(counts[0]), int(counts[1])
    V = np.array([ln.split()[:3] for ln in body[:nv]], dtype=np.float64)
    faces = [[int(x) for x in ln.split()[1:1 + int(ln.split()[0])]] for ln in body[nv:nv + nf]]
    return V, faces


def _read_obj(text: str):
    V, faces = [], []
    for ln in text.splitlines():
        if ln.startswith("v "):
            V.append(ln.split()[1:4])
        elif ln.startswith("f "):
            idx = [int(t.split("/")[0]) for t in ln.split()[1:]]
            faces.append([i - 1 if i > 0 else len(V) + i for i in idx])
    return np.array(V, dtype=np.float64), faces


def read_mesh(path: str | Path) -> tuple[np.ndarray, list[list[int]]]:
    """(V (n, 3) float64, faces as polygon index lists) from an .off or .obj file."""
    p = Path(path)
    text = p.read_text()
    if p.suffix.lower() == ".off":
        return _read_off(text)
    if p.suffix.lower() == ".obj":
        return _read_obj(text)
    raise MeshError(f"{p.name}: only .off and .obj are supported")
