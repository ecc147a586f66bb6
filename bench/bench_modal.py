"""Long operators from the UI: how responsive the main thread stays while the work runs.

    .venv/bin/python bench/bench_modal.py [--vertices 100000]

For Extract, Deform (ARAP) and Smooth on a two-bump mesh, the operator's work runs on the
background thread (operators/background.py, as invoke runs it) while this (the UI) thread
wakes every 10 ms, as Blender's event loop would; the table gives the work's time, the same
work run at once (EXEC, same process), the largest and the 95th-percentile gap between wake-ups
(what the UI would stall: numpy and scipy release the GIL, Python-level work does not), and how
long Esc takes to stop the thread half-way.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from importlib import import_module
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
os.environ.setdefault("BLENDER_USER_RESOURCES", tempfile.mkdtemp(prefix="crestline-bench-"))
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "scripts"))

import bpy  # noqa: E402

import numpy as np  # noqa: E402
from devext import enable_checkout_extension  # noqa: E402
from scene import two_bumps_object  # noqa: E402


def planned(bg, op, **props):
    got = []
    real = bg.run_now
    bg.run_now = lambda _op, _ctx, work: got.append(work) or {"FINISHED"}
    try:
        op(**props)
    finally:
        bg.run_now = real
    return got[0]


def watch(job) -> list[float]:
    gaps, last = [], time.perf_counter()
    while not job.done:
        time.sleep(0.01)
        now = time.perf_counter()
        gaps.append(now - last - 0.01)
        last = now
    return gaps


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--vertices", type=int, default=100_000)
    a = ap.parse_args(argv)
    bg = import_module(enable_checkout_extension() + ".operators.background")
    ob = two_bumps_object(a.vertices)

    def move_lines():
        cv = bpy.data.objects["Bumps Features"].data
        P = np.empty(len(cv.points) * 3, np.float32)
        cv.attributes["position"].data.foreach_get("vector", P)
        P = P.reshape(-1, 3)
        P[: len(P) // 4, 2] += 0.05
        cv.attributes["position"].data.foreach_set("vector", P.ravel())

    print(f"{len(ob.data.vertices)} vertices\n")
    print("| operator | EXEC s | on the thread s | UI gap max ms | UI gap p95 ms | Esc at half-way stops in ms |")
    print("|---|---|---|---|---|---|")
    for name, op in (("Extract", bpy.ops.mesh.crestline_extract), ("Deform (ARAP)", bpy.ops.mesh.crestline_deform),
                     ("Smooth", bpy.ops.mesh.crestline_smooth)):
        if name != "Extract":
            move_lines()
        t0 = time.perf_counter()
        op()
        t_exec = time.perf_counter() - t0
        work = planned(bg, op)
        t0 = time.perf_counter()
        job = bg.Job(work.compute).start()
        gaps = watch(job)
        t_job = time.perf_counter() - t0
        job.result()
        job = bg.Job(work.compute).start()
        time.sleep(t_job / 2)
        t0 = time.perf_counter()
        job.cancel()
        t_cancel = time.perf_counter() - t0
        print(f"| {name} | {t_exec:.2f} | {t_job:.2f} | {1e3 * max(gaps):.0f} | "
              f"{1e3 * statistics.quantiles(gaps, n=20)[-1]:.0f} | {1e3 * t_cancel:.0f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
