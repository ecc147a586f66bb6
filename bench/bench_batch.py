"""Batch runs: meshes per second, serial against a local Dask cluster, on this machine.

    .venv/bin/python bench/bench_batch.py [--meshes 96] [--vertices 6000] [--rounds 2]

Generates ``--meshes`` meshes (five kinds, OFF/OBJ/PLY/STL), then, interleaved ``--rounds``
times, runs ``crestline.batch.run`` serially (one process, no Dask) and on a local cluster
(one single-threaded worker process per core), both from nothing (``resume=False``). Throughput
counts the whole run, cluster start-up included. The per-mesh time of a task is set against the
single-process API (``load_mesh`` + ``extract_feature_lines``) on the same meshes.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "tests" / "cli")]

from cli_helpers import write_meshes  # noqa: E402

from core import extract_feature_lines  # noqa: E402
from crestline import batch, options  # noqa: E402
from crestline.meshes import load_mesh  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--meshes", type=int, default=96)
    ap.add_argument("--vertices", type=int, default=6000)
    ap.add_argument("--rounds", type=int, default=2)
    a = ap.parse_args(argv)
    tmp = Path(tempfile.mkdtemp(prefix="crestline-bench-batch-"))
    paths = write_meshes(tmp / "in", a.meshes, a.vertices)
    opts = options.defaults()
    cores = os.cpu_count() or 1

    direct = []
    for p in paths:
        t0 = time.perf_counter()
        V, F = load_mesh(p)
        extract_feature_lines(V, F, **options.to_core(opts))
        direct.append(time.perf_counter() - t0)

    runs = {"serial": [], f"local cluster ({cores} workers)": []}
    task = {k: [] for k in runs}
    for _ in range(a.rounds):
        for name in runs:
            t0 = time.perf_counter()
            rows = batch.run([str(tmp / "in")], tmp / "out", opts, serial=name == "serial", resume=False,
                             progress=None)
            runs[name].append(time.perf_counter() - t0)
            assert all(r["status"] == "ok" for r in rows), rows
            task[name].append(statistics.median(float(r["seconds"]) for r in rows))

    base = statistics.median(runs["serial"])
    print(f"{a.meshes} meshes, {a.vertices}-{2 * a.vertices} vertices, {a.rounds} rounds, {cores} cores\n")
    print("| run | wall s (median) | meshes/s | vs serial | per-mesh task s (median) |")
    print("|---|---|---|---|---|")
    for name, ts in runs.items():
        m = statistics.median(ts)
        print(f"| {name} | {m:.2f} | {a.meshes / m:.2f} | {base / m:.2f}x | {statistics.median(task[name]):.3f} |")
    print(f"| single-process API (load + extract) | {sum(direct):.2f} | {a.meshes / sum(direct):.2f} | "
          f"{base / sum(direct):.2f}x | {statistics.median(direct):.3f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
