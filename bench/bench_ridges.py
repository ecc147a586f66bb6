"""Feature-line extraction: per-stage time and peak memory at 10k, 100k, 400k and 1M vertices.

    .venv/bin/python bench/bench_ridges.py [--sizes 10000,100000,400000,1000000] [--repeats 3]

Each size runs in its own process (so peak memory is that size's); times are medians over the
repeats, in seconds, on the triaxial ellipsoid (1, 0.7, 0.5), randomly rotated, default options.
Peak memory is tracemalloc's peak of Python/numpy allocations during one extraction, and the
process's max RSS. Then the same positions rounded to float32, as Blender stores them: the
ridge lines found (pieces, closed) and their mean distance to the true salient ridge (the
z = 0 ellipse) in h, against float64's.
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
    R = shapes.random_rotation(3)
    V = V @ R.T
    rows = []
    for _ in range(repeats):
        t = time.perf_counter()
        res = core.extract_feature_lines(V, F)
        rows.append({**res.timings, "total": time.perf_counter() - t})
    accuracy = {"f64": _ridge_error(res, R)}
    res32 = core.extract_feature_lines(V.astype(np.float32).astype(np.float64), F)
    accuracy["f32"] = _ridge_error(res32, R)
    tracemalloc.start()
    core.extract_feature_lines(V, F)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    med = {k: float(np.median([r[k] for r in rows])) for k in rows[0]}
    return {"n": len(V), "faces": len(F), "lines": len(res.lines), **med, "peak_mib": peak / 2**20,
            "maxrss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, **accuracy}


def _ridge_error(res, R) -> str:
    """'pieces closed mean-distance' of the ridge lines against the rotated z = 0 ellipse."""
    import numpy as np
    from scipy.spatial import cKDTree

    s = np.linspace(0, 2 * np.pi, 400_000, endpoint=False)
    truth = np.stack([np.cos(s), 0.7 * np.sin(s), 0 * s], 1) @ R.T
    ridges = [ln for ln in res.lines if ln.kind == "ridge"]
    if not ridges:
        return "no ridge"
    d = np.concatenate([cKDTree(truth).query(ln.points)[0] for ln in ridges])
    closed = sum(ln.closed for ln in ridges)
    return f"{len(ridges)} ({closed} closed) {d.mean() / res.h:.3f} h"


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="10000,100000,400000,1000000")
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
    print(hdr + f" {'total':>8} {'peak_MiB':>9} {'rss_MiB':>8}  {'ridge, float64':>22}  {'ridge, float32':>22}")
    for n in map(int, a.sizes.split(",")):
        out = subprocess.run([sys.executable, __file__, "--one", str(n), "--repeats", str(a.repeats)],
                             capture_output=True, text=True, check=True)
        r = json.loads(out.stdout.strip().splitlines()[-1])
        print(f"{r['n']:>8} {r['faces']:>8} {r['lines']:>5} " + " ".join(f"{r[s]:>10.3f}" for s in STAGES)
              + f" {r['total']:>8.3f} {r['peak_mib']:>9.0f} {r['maxrss_mib']:>8.0f}  {r['f64']:>22}  {r['f32']:>22}",
              flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
