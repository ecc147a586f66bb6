"""Invert Region through the operator against one CHOLMOD factorisation of the region's
bi-Laplacian, in one process.

    .venv/bin/python bench/bench_region_op.py [--region 22000] [--repeats 3]

A Gaussian bump whose region inside its valley line holds about ``--region`` vertices (23.5 %
of the mesh): Extract, then ``mesh.crestline_region_invert`` on that region (EXEC: the work at
once, with the preconditioner cache cleared before every run, as a first run), timed end to end
(reading the mesh, segmenting, the curvature solve, writing the shape key); then the region's
free vertices' cotangent bi-Laplacian L^T L (+ 1e-8 of its mean diagonal) factorised by the
project's solver (cholespy's CHOLMOD), interleaved, and the ratio of the medians.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from importlib import import_module
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
os.environ.setdefault("BLENDER_USER_RESOURCES", tempfile.mkdtemp(prefix="crestline-bench-"))
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "scripts"))

import bpy  # noqa: E402

import numpy as np  # noqa: E402
import scipy.sparse as sp  # noqa: E402
from demo import mesh_object  # noqa: E402
from devext import enable_checkout_extension  # noqa: E402

from core.linalg.solvers import SPDSolver  # noqa: E402
from core.mesh import grow_rings  # noqa: E402
from core.mesh.laplacian import cotangent_laplacian  # noqa: E402
from samples import shapes  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--region", type=int, default=22000)
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args(argv)
    addon = enable_checkout_extension()
    engine = import_module(addon + ".core.editing.engine")
    bpy.ops.wm.read_homefile(use_empty=True)
    V, F = shapes.gaussian_bump(int(a.region / 0.235))
    ob = mesh_object("Bump", V, F)
    assert bpy.ops.mesh.crestline_extract() == {"FINISHED"}
    assert bpy.ops.mesh.crestline_segment() == {"FINISHED"}
    r = np.empty(len(F), np.int32)
    ob.data.attributes["crest_region"].data.foreach_get("value", r)
    inner = int(r[np.argmin(np.linalg.norm(V[F].mean(1)[:, :2], axis=1))])
    inside = np.zeros(len(V), bool)
    inside[F[r == inner].ravel()] = True
    free = inside & ~grow_rings(F, ~inside, 1)  # the region's vertices off its boundary
    L = cotangent_laplacian(V, F)
    Lf = L[free][:, free].tocsc()
    A = (Lf.T @ Lf).tocsr()
    A = A + 1e-8 * float(np.mean(A.diagonal())) * sp.identity(A.shape[0], format="csr")
    op_t, fac_t = [], []
    for _ in range(a.repeats):
        engine.PRECOND_CACHE.clear()
        t = time.perf_counter()
        assert bpy.ops.mesh.crestline_region_invert(region=inner) == {"FINISHED"}
        op_t.append(time.perf_counter() - t)
        t = time.perf_counter()
        s = SPDSolver(A)
        fac_t.append(time.perf_counter() - t)
    op_m, fac_m = float(np.median(op_t)), float(np.median(fac_t))
    print(f"region invert  bpy {bpy.app.version_string}  mesh {len(V)} vertices, region {int(inside.sum())} "
          f"({int(free.sum())} off its boundary); median of {a.repeats}, s")
    print(f"{'operator':>10} {'bi-Laplacian factor (' + s.backend + ')':>32} {'ratio':>7}")
    print(f"{op_m:10.2f} {fac_m:32.3f} {op_m / fac_m:7.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
