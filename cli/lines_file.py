"""``<name>.lines.json``: the feature lines of one mesh, the data contract of the feature object.

Per line the Curves object's attributes: ``kind``, ``closed``, ``crease``, ``strength``,
``sharpness``, ``length``, and per point ``points``, ``edges`` (the mesh edge's vertex pair)
and ``t`` (``point = (1 - t) V[a] + t V[b]``). Around them: the mesh's vertex and face counts,
the options, the choices the automatic options made (``settings``), the warnings, and
``hash``, a content hash of the mesh file and the options that says whether the file is
current (batch runs skip meshes whose file has the same hash).
Floats are written with ``repr``, so they read back bit for bit.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

import numpy as np

__all__ = ["FORMAT", "content_hash", "file_hash", "lines_document", "read_hash", "write_json", "write_obj"]

FORMAT = "crestline.lines/1"


def file_hash(path: str | Path) -> str:
    """SHA-256 of a file's bytes, read in 1 MiB blocks."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def content_hash(mesh_sha256: str, options: dict, version: str) -> str:
    """The hash a lines file is current for: mesh bytes, options and the Crestline version."""
    key = json.dumps({"format": FORMAT, "mesh": mesh_sha256, "options": options, "crestline": version},
                     sort_keys=True)
    return hashlib.sha256(key.encode()).hexdigest()


def _plain(x):
    """numpy scalars and arrays -> JSON types (settings may hold numpy values)."""
    if isinstance(x, dict):
        return {str(k): _plain(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_plain(v) for v in x]
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, np.generic):
        return x.item()
    return x


def line_record(ln) -> dict:
    """One core.FeatureLine as the document stores it."""
    return {
        "kind": ln.kind,
        "closed": bool(ln.closed),
        "crease": bool(ln.crease),
        "salient": bool(ln.salient),
        "strength": float(ln.strength),
        "sharpness": float(ln.sharpness),
        "length": float(ln.length),
        "points": np.asarray(ln.points, dtype=np.float64).tolist(),
        "edges": np.asarray(ln.edges, dtype=np.int64).tolist(),
        "t": np.asarray(ln.t, dtype=np.float64).tolist(),
    }


def lines_document(res, *, name: str, n_vertices: int, n_faces: int, mesh_sha256: str, options: dict,
                   version: str, seconds: float) -> dict:
    """The JSON document of one extraction (``res``: core.FeatureLines)."""
    return {
        "format": FORMAT,
        "crestline": version,
        "mesh": {"name": name, "vertices": int(n_vertices), "faces": int(n_faces), "sha256": mesh_sha256},
        "options": options,
        "hash": content_hash(mesh_sha256, options, version),
        "settings": _plain(res.settings),
        "h": float(res.h),
        "warnings": list(res.warnings),
        "seconds": round(seconds, 4),
        "lines": [line_record(ln) for ln in res.lines],
    }


def _atomic_write(path: Path, text: str) -> None:
    """Write through a temporary file in the same folder: a reader never sees half a file."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def write_json(doc: dict, path: str | Path) -> None:
    _atomic_write(Path(path), json.dumps(doc, separators=(",", ":")))


def read_hash(path: str | Path) -> str | None:
    """The ``hash`` of an existing lines file, None if absent or unreadable."""
    try:
        return json.loads(Path(path).read_text()).get("hash")
    except (OSError, ValueError, AttributeError):
        return None


def write_obj(doc: dict, path: str | Path) -> None:
    """The lines as OBJ polylines (``v`` and ``l``), one object per line named by kind and index."""
    out = [f"# Crestline feature lines of {doc['mesh']['name']} ({len(doc['lines'])} lines)"]
    base = 1
    for i, ln in enumerate(doc["lines"]):
        pts = ln["points"]
        out.append(f"o {ln['kind']}{'_crease' if ln['crease'] else ''}_{i}")
        out.extend(f"v {x!r} {y!r} {z!r}" for x, y, z in pts)
        idx = list(range(base, base + len(pts))) + ([base] if ln["closed"] else [])
        out.append("l " + " ".join(map(str, idx)))
        base += len(pts)
    _atomic_write(Path(path), "\n".join(out) + "\n")
