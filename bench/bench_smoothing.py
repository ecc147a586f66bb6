"""Smoothing speed at 50k and 200k vertices: Hu et al.'s system per solver, and one default smoothing.

    .venv/bin/python bench/bench_smoothing.py [--sizes 50000,200000] [--repeats 5]

1. Ridge-constrained smoothing (method "ridge"): capped cylinder with sharp rims, lines from the
   default extraction, default options (omega 1, lambda 0, eps 1). Medians in milliseconds: the
   direct solver (factorisation, then back-substitutions) for every available backend, and CG
   (no factorisation; "factorise" is the set-up, each solve warm-started from the current shape).
2. One default smoothing (Auto), whole call, on meshes with 0.3 h normal noise: the capped
   cylinder (Auto runs the normal filter) and a rounded box (organic to Auto: the plain
   Laplacian with cross-validated solves), against the Plain Laplacian method (10 solves) on the
   same mesh; medians of --repeats (at most 3 at 200k), seconds.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402
import scipy  # noqa: E402

from core import extract_feature_lines  # noqa: E402
from core.linalg.cache import FactorCache  # noqa: E402
from core.linalg.solvers import available_backends  # noqa: E402
from core.lines.binding import stack_lines  # noqa: E402
from core.smoothing.ridge_constrained import smooth_keeping_lines  # noqa: E402
from samples import shapes  # noqa: E402
from samples.metrics import noisy  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="50000,200000")
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args()
    print(f"smoothing  numpy {np.__version__}  scipy {scipy.__version__}  (median ms)")
    print(f"{'nV':>8} {'line pts':>9} {'solver':>15} {'factorise':>10} {'solve':>8} {'10 solves':>10}")
    for n in map(int, a.sizes.split(",")):
        V, F = shapes.capped_cylinder(n)
        res = extract_feature_lines(V, F)
        _, idx, t, _ = stack_lines(res.lines)
        w = np.stack([1 - t, t], 1)
        runs = [("direct", be) for be in available_backends()] + [("cg", "-")]
        for solver, be in runs:
            fac, one, ten = [], [], []
            for _ in range(a.repeats):
                cache = FactorCache()
                kw = dict(idx=idx, w=w, cache=cache, solver=solver, backend=be if be != "-" else "auto")
                r = smooth_keeping_lines(V, F, method="ridge", iterations=1, **kw)
                fac.append(r.factor_seconds)
                one.append(smooth_keeping_lines(V, F, method="ridge", iterations=1, **kw).solve_seconds)
                ten.append(smooth_keeping_lines(V, F, method="ridge", iterations=10, **kw).solve_seconds)
            name = f"{solver}/{be}" if be != "-" else solver
            print(f"{len(V):>8} {len(idx):>9} {name:>15} {np.median(fac) * 1e3:>10.0f} {np.median(one) * 1e3:>8.1f} "
                  f"{np.median(ten) * 1e3:>10.0f}")
    print("one default smoothing (Auto), whole call, 0.3 h normal noise (median s)")
    print(f"{'nV':>8} {'mesh':>16} {'Auto ran':>10} {'solves':>7} {'Auto s':>7} {'Plain Laplacian s':>18} {'ratio':>6}")
    E0, w0 = np.zeros((0, 2), np.int64), np.zeros((0, 2))
    for n in map(int, a.sizes.split(",")):
        for label, make in (("capped cylinder", shapes.capped_cylinder), ("rounded box", shapes.rounded_box)):
            V, F = make(n)
            Vn, _ = noisy(V, F, 0.3)
            times = {"auto": [], "laplacian": []}
            for _ in range(min(a.repeats, 3) if n > 100000 else a.repeats):
                for method in times:
                    t = time.perf_counter()
                    r = smooth_keeping_lines(Vn, F, idx=E0, w=w0, method=method, cache=FactorCache())
                    times[method].append(time.perf_counter() - t)
                    if method == "auto":
                        ran, k = r.method, r.iterations
            ta, tp = (float(np.median(v)) for v in times.values())
            print(f"{len(V):>8} {label:>16} {ran:>10} {k:>7} {ta:>7.2f} {tp:>18.2f} {ta / tp:>6.2f}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
