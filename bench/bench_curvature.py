"""Curvature optimisation: factorisation, iterations, time to 99.9 % of the energy decrease and
to convergence, per operation and active-region size (one process, one core).

    .venv/bin/python bench/bench_curvature.py [--quick] [--repeat N]

* grow: a sphere whose estimator curvatures are halved (all vertices active, one pinned).
* flatten / invert: the region inside a Gaussian bump's valley line (the rest pinned).

t_conv is the whole call (targets, set-up, factorisation, iterations), median of --repeat runs,
every run cold (no cached factorisation).
d_ref is the largest distance (in h) between the converged shape and a reference solve run to
a 1000x tighter tolerance: what stopping at "converged" leaves undone.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

from core import extract_feature_lines  # noqa: E402
from core.editing.engine import optimize_curvature, target_curvatures  # noqa: E402
from core.editing.regions import edit_region  # noqa: E402
from core.lines.segmentation import segment_by_lines  # noqa: E402
from samples import shapes  # noqa: E402


def sphere_case(n):
    V, F = shapes.ellipsoid(n, 1.0, 1.0, 1.0)
    k1, k2 = target_curvatures(V, F)
    return V, F, (lambda **kw: optimize_curvature(V, F, 0.5 * k1, 0.5 * k2, pinned=[0], max_iterations=1000,
                                                  cache=None, **kw))


def region_case(n, op):
    V, F = shapes.gaussian_bump(n)
    res = extract_feature_lines(V, F)
    tri, _ = segment_by_lines(V, F, res.lines)
    inner = tri[np.argmin(np.linalg.norm(V[F].mean(1)[:, :2], axis=1))]
    return V, F, (lambda **kw: edit_region(V, F, tri, inner, op, max_iterations=1000, cache=None, **kw))


def measure(run, V, F, repeat, reference):
    ts = []
    for _ in range(repeat):
        t = time.perf_counter()
        r = run()
        ts.append(time.perf_counter() - t)
    e = np.array(r.energies)
    drop = e[0] - e
    k = int(np.argmax(drop >= 0.999 * drop[-1])) if drop[-1] > 0 else 0
    d_ref = float("nan")
    if reference:
        ref = run(tol=1e-7)
        h = float(np.mean(np.linalg.norm(V[F[:, 0]] - V[F[:, 1]], axis=1)))
        d_ref = float(np.linalg.norm(r.X - ref.X, axis=1).max() / h)
    return r, r.times[k], float(np.median(ts)), d_ref


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="5k only")
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    print("curvature optimisation  (one core; seconds unless noted)")
    print(f"{'op':<8}{'active':>8} {'factor_ms':>9} {'iters':>6} {'t_99.9%':>8} {'t_conv':>7} {'d_ref/h':>8}  state")
    sizes = (5000,) if a.quick else (5000, 20000, 50000)
    # the region inside the bump's valley line holds ~23.5 % of the vertices
    cases = [("grow", lambda s: sphere_case(s))] + [(op, lambda s, op=op: region_case(int(s / 0.235), op))
                                                   for op in ("flatten", "invert")]
    for name, make in cases:
        for size in sizes:
            V, F, run = make(size)
            r, t999, tconv, d_ref = measure(run, V, F, a.repeat if size <= 20000 else 1, size <= 20000)
            active = r.diagnostics["active_vertices"]
            print(f"{name:<8}{active:>8} {r.factor_seconds * 1e3:>9.0f} {r.iterations:>6} {t999:>8.2f} {tconv:>7.2f} "
                  f"{d_ref:>8.3f}  {r.message}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
