"""Ridge-constrained smoothing: factorisation and one back-substitution, 50k and 200k vertices.

    .venv/bin/python bench/bench_smoothing.py [--sizes 50000,200000] [--repeats 5]

Capped cylinder with sharp rims, lines from the default extraction, default smoothing options
(omega 1, lambda 0, eps 1). Medians in milliseconds: the direct solver (factorisation, then
back-substitutions) for every available backend, and CG (no factorisation; "factorise" is the
set-up, each solve warm-started from the current shape).
"""

from __future__ import annotations

import argparse
import sys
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
                r = smooth_keeping_lines(V, F, iterations=1, **kw)
                fac.append(r.factor_seconds)
                one.append(smooth_keeping_lines(V, F, iterations=1, **kw).solve_seconds)
                ten.append(smooth_keeping_lines(V, F, iterations=10, **kw).solve_seconds)
            name = f"{solver}/{be}" if be != "-" else solver
            print(f"{len(V):>8} {len(idx):>9} {name:>15} {np.median(fac) * 1e3:>10.0f} {np.median(one) * 1e3:>8.1f} "
                  f"{np.median(ten) * 1e3:>10.0f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
