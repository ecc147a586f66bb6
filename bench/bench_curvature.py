"""Curvature optimisation: factorisation, iterations, time to 99.9 % of the energy decrease and
to convergence, per operation and active-region size.

    .venv/bin/python bench/bench_curvature.py [--quick]

* grow: a sphere whose estimator curvatures are halved (all vertices active, one pinned).
* invert: the region inside a Gaussian bump's valley line turned concave (the rest pinned).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

from core import extract_feature_lines, shapes  # noqa: E402
from core.curvature_opt import optimize_curvature, target_curvatures  # noqa: E402
from core.region_ops import edit_region  # noqa: E402
from core.segmentation import segment_by_lines  # noqa: E402


def row(name, active, r, total):
    e = np.array(r.energies)
    drop = e[0] - e
    k = int(np.argmax(drop >= 0.999 * drop[-1])) if drop[-1] > 0 else 0
    print(f"{name:<8}{active:>8} {r.factor_seconds * 1e3:>9.0f} {r.iterations:>6} {r.times[k]:>9.2f} "
          f"{total:>9.2f}  {r.message}")


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    a = ap.parse_args()
    print("curvature optimisation  (one core; seconds unless noted)")
    print(f"{'op':<8}{'active':>8} {'factor_ms':>9} {'iters':>6} {'t_99.9%':>9} {'t_conv':>9}  state")
    for n in ((5000,) if a.quick else (5000, 20000, 50000)):
        V, F = shapes.ellipsoid(n, 1.0, 1.0, 1.0)
        k1, k2 = target_curvatures(V, F)
        t = time.perf_counter()
        r = optimize_curvature(V, F, 0.5 * k1, 0.5 * k2, pinned=[0], max_iterations=500)
        row("grow", n - 1, r, time.perf_counter() - t)
    for n in ((20000,) if a.quick else (20000, 80000)):
        V, F = shapes.gaussian_bump(n)
        res = extract_feature_lines(V, F)
        tri, _ = segment_by_lines(V, F, res.lines)
        inner = tri[np.argmin(np.linalg.norm(V[F].mean(1)[:, :2], axis=1))]
        active = len(np.unique(F[tri == inner]))
        t = time.perf_counter()
        r = edit_region(V, F, tri, inner, "invert", max_iterations=500)
        row("invert", active, r, time.perf_counter() - t)
    return 0


if __name__ == "__main__":
    sys.exit(main())
