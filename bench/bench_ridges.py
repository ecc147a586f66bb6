"""Feature-line extraction: per-stage time and peak memory at 10k, 100k, 400k and 1M vertices,
and the speed against CGAL's Ridges_3 on the same meshes.

    .venv/bin/python bench/bench_ridges.py [--sizes 10000,100000,400000,1000000] [--repeats 3]
        [--threads 1] [--cgal 100000]

Each size runs in its own process (so peak memory is that size's); times are medians over the
repeats, in seconds, on the triaxial ellipsoid (1, 0.7, 0.5), randomly rotated, default options.
Peak memory is tracemalloc's peak of Python/numpy allocations during one extraction, and the
process's max RSS. Then the same positions rounded to float32, as Blender stores them: the
ridge lines found (pieces, closed) and their mean distance to the true salient ridge (the
z = 0 ellipse) in h, against float64's. The table runs on ``--threads`` cores (default 1).

Against CGAL (``--cgal`` sizes of the ellipsoid, plus the largest shared mesh): the driver
``bench/cgal/ridges.cpp`` (jet degree 4 on 3 rings, Monge degree 4, max and min ridges of
Ridge_order_3) is compiled once into ``bench/cgal/build/`` from Debian's ``libcgal-dev`` and
``libeigen3-dev`` (skipped with a message when g++ or the headers are missing). CGAL's time is
its fits plus ridges; Crestline's is one default extraction (median of the repeats) on one core
and on all cores (``CRESTLINE_THREADS``), each in its own process, interleaved in this run.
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


CGAL_DIR = ROOT / "bench" / "cgal"
MESHES = ROOT.parent / "shared" / "meshes"


def cgal_binary() -> Path | None:
    """The compiled CGAL driver (built on first use), or None with a message on stdout."""
    import shutil

    exe = CGAL_DIR / "build" / "ridges"
    src = CGAL_DIR / "ridges.cpp"
    if exe.exists() and exe.stat().st_mtime >= src.stat().st_mtime:
        return exe
    if shutil.which("g++") is None or not Path("/usr/include/CGAL/Ridges.h").exists() \
            or not Path("/usr/include/eigen3").exists():
        print("CGAL comparison skipped: needs g++ and Debian's libcgal-dev and libeigen3-dev "
              "(apt-get install g++ libcgal-dev libeigen3-dev)")
        return None
    exe.parent.mkdir(exist_ok=True)
    cmd = ["g++", "-O2", "-DNDEBUG", "-DCGAL_EIGEN3_ENABLED", "-I/usr/include/eigen3", "-o", str(exe), str(src),
           "-lgmp", "-lmpfr"]
    out = subprocess.run(cmd, capture_output=True, text=True)
    if out.returncode != 0:
        print("CGAL comparison skipped: the driver did not compile:\n" + out.stderr[-2000:])
        return None
    return exe


def _write_off(path: Path, V, F) -> None:
    import numpy as np

    with open(path, "w") as f:
        f.write(f"OFF\n{len(V)} {len(F)} 0\n")
        np.savetxt(f, V, fmt="%.17g")
        np.savetxt(f, np.c_[np.full(len(F), 3), F], fmt="%d")


def crestline_time(path: Path, repeats: int, threads: int) -> float:
    """Median time of one default extraction of the OFF file, in a process of its own."""
    import os

    env = dict(os.environ, CRESTLINE_THREADS=str(threads))
    out = subprocess.run([sys.executable, __file__, "--time-file", str(path), "--repeats", str(repeats)],
                         capture_output=True, text=True, check=True, env=env)
    return float(out.stdout.strip().splitlines()[-1])


def _time_file(path: str, repeats: int) -> float:
    import numpy as np

    import core
    from samples.meshfile import read_mesh

    V, F = read_mesh(path)
    ts = []
    for _ in range(repeats):
        t = time.perf_counter()
        core.extract_feature_lines(V, F)
        ts.append(time.perf_counter() - t)
    return float(np.median(ts))


def compare_cgal(sizes: list[int], repeats: int) -> None:
    import os
    import tempfile

    from samples import shapes
    from samples.meshfile import read_mesh

    exe = cgal_binary()
    if exe is None:
        return
    cases = [(f"ellipsoid {n // 1000}k", shapes.ellipsoid(n)) for n in sizes]
    real = sorted(MESHES.glob("*.obj")) + sorted(MESHES.glob("*.off")) if MESHES.is_dir() else []
    if real:
        biggest = max(real, key=lambda p: p.stat().st_size)
        cases.append((biggest.stem[:20], read_mesh(biggest)))
    cores = os.cpu_count() or 1
    print(f"\nagainst CGAL Ridges_3 (jet degree 4, 3 rings; fits + ridges), seconds; Crestline defaults, "
          f"median of {repeats}")
    print(f"{'mesh':<22}{'nV':>8} {'CGAL':>8} {'1 core':>8} {'ratio':>6} {f'{cores} cores':>8} {'ratio':>6} "
          f"{'speed-up':>8}")
    with tempfile.TemporaryDirectory() as tmp:
        for name, (V, F) in cases:
            off = Path(tmp) / "mesh.off"
            _write_off(off, V, F)
            c = json.loads(subprocess.run([str(exe), str(off)], capture_output=True, text=True,
                                          check=True).stdout.strip())
            one = crestline_time(off, repeats, 1)
            allc = crestline_time(off, repeats, cores)
            print(f"{name:<22}{len(V):>8} {c['total_s']:>8.2f} {one:>8.2f} {c['total_s'] / one:>6.1f} {allc:>8.2f} "
                  f"{c['total_s'] / allc:>6.1f} {one / allc:>8.2f}", flush=True)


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
    ap.add_argument("--threads", type=int, default=1, help="cores for the table (default 1)")
    ap.add_argument("--cgal", default="100000", help="ellipsoid sizes compared with CGAL ('' for none)")
    ap.add_argument("--one", type=int, help=argparse.SUPPRESS)
    ap.add_argument("--time-file", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.one:
        print(json.dumps(run_one(a.one, a.repeats)))
        return 0
    if a.time_file:
        print(_time_file(a.time_file, a.repeats))
        return 0
    import os

    import numpy as np
    import scipy

    print(f"ridges  numpy {np.__version__}  scipy {scipy.__version__}  python {sys.version.split()[0]}"
          f"  (median s over repeats; one process per size; {a.threads} core{'s' if a.threads > 1 else ''})")
    hdr = f"{'nV':>8} {'nF':>8} {'lines':>5} " + " ".join(f"{s:>10}" for s in STAGES)
    print(hdr + f" {'total':>8} {'peak_MiB':>9} {'rss_MiB':>8}  {'ridge, float64':>22}  {'ridge, float32':>22}")
    for n in map(int, a.sizes.split(",")):
        out = subprocess.run([sys.executable, __file__, "--one", str(n), "--repeats", str(a.repeats)],
                             capture_output=True, text=True, check=True,
                             env=dict(os.environ, CRESTLINE_THREADS=str(a.threads)))
        r = json.loads(out.stdout.strip().splitlines()[-1])
        print(f"{r['n']:>8} {r['faces']:>8} {r['lines']:>5} " + " ".join(f"{r[s]:>10.3f}" for s in STAGES)
              + f" {r['total']:>8.3f} {r['peak_mib']:>9.0f} {r['maxrss_mib']:>8.0f}  {r['f64']:>22}  {r['f32']:>22}",
              flush=True)
    if a.cgal:
        compare_cgal([int(x) for x in a.cgal.split(",")], a.repeats)
    return 0


if __name__ == "__main__":
    sys.exit(main())
