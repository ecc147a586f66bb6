"""Ridge-constrained smoothing: factorisation and one back-substitution, 50k and 200k vertices.

    .venv/bin/python bench/bench_smoothing.py [--sizes 50000,200000] [--repeats 5]

Capped cylinder with sharp rims, lines from the default extraction, default smoothing options
(omega 1, lambda 0, eps 1). Medians in milliseconds, for every available backend.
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

from core import extract_feature_lines, shapes  # noqa: E402
from core.cache import FactorCache  # noqa: E402
from core.smoothing import smooth_keeping_lines  # noqa: E402
from core.solvers import available_backends  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="50000,200000")
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args()
    print(f"smoothing  numpy {np.__version__}  scipy {scipy.__version__}  (median ms)")
    print(f"{'nV':>8} {'line pts':>9} {'backend':>9} {'factorise':>10} {'solve':>8} {'10 solves':>10}")
    for n in map(int, a.sizes.split(",")):
        V, F = shapes.capped_cylinder(n)
        res = extract_feature_lines(V, F)
        idx = np.concatenate([ln.edges for ln in res.lines])
        t = np.concatenate([ln.t for ln in res.lines])
        w = np.stack([1 - t, t], 1)
        for be in available_backends():
            fac, one, ten = [], [], []
            for _ in range(a.repeats):
                cache = FactorCache()
                r = smooth_keeping_lines(V, F, idx=idx, w=w, iterations=1, cache=cache, backend=be)
                fac.append(r.factor_seconds)
                t0 = time.perf_counter()
                r = smooth_keeping_lines(V, F, idx=idx, w=w, iterations=1, cache=cache, backend=be)
                one.append(r.solve_seconds)
                r = smooth_keeping_lines(V, F, idx=idx, w=w, iterations=10, cache=cache, backend=be)
                ten.append(r.solve_seconds)
                del t0
            print(f"{len(V):>8} {len(idx):>9} {be:>9} {np.median(fac) * 1e3:>10.0f} {np.median(one) * 1e3:>8.1f} "
                  f"{np.median(ten) * 1e3:>10.0f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
