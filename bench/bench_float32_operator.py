"""Float32 positions through Blender: Extract Feature Lines on large ellipsoids made in Blender.

    .venv/bin/python bench/bench_float32_operator.py [--sizes 400000,1000000]

Each size runs in its own process (so peak memory is that size's): the triaxial ellipsoid
(1, 0.7, 0.5) is built as a Blender mesh (``foreach_set``: Blender keeps the positions in
float32), then ``mesh.crestline_extract`` runs with its defaults. Printed: the operator's time,
the lines written to the feature object (the salient ridge: how many pieces, closed ones), the
ridge points' mean offset from the true ridge's plane z = 0 and their mean distance to the true
ridge curve, in h, the fits' neighbour sample (``float32_sample``: 1 = rings) and the process's
peak RSS.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "scripts"))
sys.path.insert(0, str(ROOT / "tests" / "core"))  # analytic.py: the true ridge
sys.path.insert(0, str(ROOT / "tests" / "blender"))  # helpers.py: a mesh object from arrays


def one(n: int) -> dict:
    os.environ.setdefault("BLENDER_USER_RESOURCES", tempfile.mkdtemp(prefix="crestline-bench-"))
    import bpy

    import numpy as np
    from analytic import ABC, ellipsoid_ridge_curves
    from devext import enable_checkout_extension
    from helpers import bulk_mesh_object
    from scipy.spatial import cKDTree

    from samples import shapes

    addon = enable_checkout_extension()
    feature_io = __import__(addon + ".operators.feature_io", fromlist=["x"])
    bpy.ops.wm.read_homefile(use_empty=True)
    V, F = shapes.ellipsoid(n, *ABC)
    ob = bulk_mesh_object("Ellipsoid", V, F)
    me = ob.data
    del V
    t = time.perf_counter()
    assert bpy.ops.mesh.crestline_extract() == {"FINISHED"}
    dt = time.perf_counter() - t
    cv = feature_io.find_feature_object(ob).data
    P = np.empty(len(cv.points) * 3, np.float32)
    cv.attributes["position"].data.foreach_get("vector", P)
    P = P.reshape(-1, 3).astype(float)
    offs = feature_io.curve_offsets(cv)
    kinds = np.empty(len(cv.curves), np.int8)
    cv.attributes["crest_kind"].data.foreach_get("value", kinds)
    cyclic = feature_io.curve_cyclic(cv)
    Vb = np.empty(len(me.vertices) * 3, np.float32)
    me.vertices.foreach_get("co", Vb)
    Vb = Vb.reshape(-1, 3).astype(float)
    E = np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1)
    h = float(np.linalg.norm(Vb[E[:, 0]] - Vb[E[:, 1]], axis=1).mean())  # every inner edge twice: the same mean
    ridge = [i for i in range(len(kinds)) if kinds[i] == 0]
    R = np.concatenate([P[offs[i]:offs[i + 1]] for i in ridge]) if ridge else np.zeros((0, 3))
    truth = ellipsoid_ridge_curves(*ABC)["z0"][1]
    return dict(n=n, seconds=dt, lines=len(kinds), ridges=len(ridge), closed=int(cyclic[ridge].sum()),
                plane_h=float(np.abs(R[:, 2]).mean() / h) if len(R) else float("nan"),
                curve_h=float(cKDTree(truth).query(R)[0].mean() / h) if len(R) else float("nan"),
                rss_mib=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="400000,1000000")
    ap.add_argument("--one", type=int, default=0, help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.one:
        print(json.dumps(one(a.one)))
        return 0
    print("Extract Feature Lines on a float32 ellipsoid made in Blender (defaults; one process per size)")
    print(f"{'nV':>8} {'s':>7} {'lines':>6} {'ridge pieces':>13} {'closed':>7} {'plane h':>8} {'curve h':>8} "
          f"{'rss_MiB':>8}")
    for n in map(int, a.sizes.split(",")):
        out = subprocess.run([sys.executable, __file__, "--one", str(n)], capture_output=True, text=True)
        if out.returncode:
            print(f"{n:>8} failed:\n{out.stderr[-2000:]}")
            continue
        r = json.loads(out.stdout.strip().splitlines()[-1])
        print(f"{r['n']:>8} {r['seconds']:7.2f} {r['lines']:>6} {r['ridges']:>13} {r['closed']:>7} "
              f"{r['plane_h']:8.3f} {r['curve_h']:8.3f} {r['rss_mib']:8.0f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
