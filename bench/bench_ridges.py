"""Feature-line extraction: per-stage time and peak memory at 10k, 100k and 400k vertices.

    .venv/bin/python bench/bench_ridges.py [--sizes 10000,100000,400000] [--repeats 3]

Each size runs in its own process (so peak memory is that size's); times are medians over the
repeats, in seconds, on the triaxial ellipsoid (1, 0.7, 0.5), randomly rotated, default options.
Peak memory is tracemalloc's peak of Python/numpy allocations during one extraction, and the
process's max RSS.
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import time
import tracemalloc
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

STAGES = ("prepare", "neighbours", "fit", "trace")


def run_one(n: int, repeats: int) -> dict:
    import numpy as np

    import core
    from samples import shapes

    V, F = shapes.ellipsoid(n)
    V = V @ shapes.random_rotation(3).T
    rows = []
    for _ in range(repeats):
        t = time.perf_counter()
        res = core.extract_feature_lines(V, F)
        rows.append({**res.timings, "total": time.perf_counter() - t})
    tracemalloc.start()
    core.extract_feature_lines(V, F)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    med = {k: float(np.median([r[k] for r in rows])) for k in rows[0]}
    return {"n": len(V), "faces": len(F), "lines": len(res.lines), **med, "peak_mib": peak / 2**20,
            "maxrss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="10000,100000,400000")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--one", type=int, help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.one:
        print(json.dumps(run_one(a.one, a.repeats)))
        return 0
    import numpy as np
    import scipy

    print(f"ridges  numpy {np.__version__}  scipy {scipy.__version__}  python {sys.version.split()[0]}"
          "  (median s over repeats; one process per size)")
    hdr = f"{'nV':>8} {'nF':>8} {'lines':>5} " + " ".join(f"{s:>10}" for s in STAGES)
    print(hdr + f" {'total':>8} {'peak_MiB':>9} {'rss_MiB':>8}")
    for n in map(int, a.sizes.split(",")):
        out = subprocess.run([sys.executable, __file__, "--one", str(n), "--repeats", str(a.repeats)],
                             capture_output=True, text=True, check=True)
        r = json.loads(out.stdout.strip().splitlines()[-1])
        print(f"{r['n']:>8} {r['faces']:>8} {r['lines']:>5} " + " ".join(f"{r[s]:>10.3f}" for s in STAGES)
              + f" {r['total']:>8.3f} {r['peak_mib']:>9.0f} {r['maxrss_mib']:>8.0f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
