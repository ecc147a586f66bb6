"""Live preview: what a curve edit costs the UI thread, and its solve, at 80k vertices.

    .venv/bin/python bench/bench_live.py [--vertices 80000] [--edits 15]

The depsgraph handler only hashes the feature curves' positions and queues a solve (a timer
runs it in the interactive UI, so edits that arrive together are solved once); this prints the
handler's time per edit (what blocks the UI) next to the solve it defers (headless Blender runs
no timers, so the handler flushes at once and both are timed in the same process). For ARAP,
both the full solve (what headless Blender and a settled drag run) and the step the interactive
timer takes per edit while a curve is dragged (warm iterations continuing the last solve).
"""

from __future__ import annotations

import argparse
import os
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


def _drag(live, fo, edits: int, *, interactive: bool) -> tuple[list[float], list[float]]:
    """Move the right bump's lines up in ``edits`` steps: (handler ms, solve ms) per edit after the
    first (which factorises). ``interactive``: as in the UI, the handler only queues the edit and
    the timer's step solves it (``live._timer``, driven here by hand: headless Blender runs no
    timers); otherwise the handler solves at once, in full."""
    P = np.empty(len(fo.data.points) * 3, np.float32)
    fo.data.attributes["position"].data.foreach_get("vector", P)
    P = P.reshape(-1, 3)
    right = P[:, 0] > 0
    handler, solve = [], []
    real = live._interactive, live._schedule
    if interactive:
        live._interactive, live._schedule = (lambda: True), (lambda: None)
    try:
        for i in range(edits + 1):
            P[right, 2] += 0.002
            fo.data.attributes["position"].data.foreach_set("vector", P.ravel())
            fo.data.update_tag()
            t = time.perf_counter()
            bpy.context.view_layer.update()  # depsgraph -> handler (-> flush, headless)
            if interactive:
                live._timer()
            total = 1e3 * (time.perf_counter() - t)
            if i:
                handler.append(live.LIVE_STATS["handler_ms"])
                solve.append(total - live.LIVE_STATS["handler_ms"])
    finally:
        live._interactive, live._schedule = real
    return handler, solve


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--vertices", type=int, default=80000)
    ap.add_argument("--edits", type=int, default=15)
    a = ap.parse_args(argv)
    addon = enable_checkout_extension()
    live = import_module(addon + ".operators.live")
    ob = two_bumps_object(a.vertices)
    assert bpy.ops.mesh.crestline_extract() == {"FINISHED"}
    fo = bpy.data.objects["Bumps Features"]
    s = bpy.context.scene.crestline
    s.live = True
    print(f"live preview  bpy {bpy.app.version_string}  {len(ob.data.vertices)} vertices, "
          f"{len(fo.data.points)} curve points, {a.edits} edits (median ms)")
    print(f"{'method':<36} {'handler (UI thread)':>20} {'solve':>8}")
    rows = [("laplacian_cotan", False, "Laplacian (cotangent)"),
            ("arap", False, f"ARAP, full solve (<= {s.iterations} its)"),
            ("arap", True, f"ARAP while dragging ({live.PREVIEW_ITERATIONS} it/edit)")]
    for method, interactive, label in rows:
        s.method = method
        handler, solve = _drag(live, fo, a.edits, interactive=interactive)
        print(f"{label:<36} {float(np.median(handler)):20.2f} {float(np.median(solve)):8.1f}", flush=True)
        print(f"{'':<36} status: {live.status_text(fo)[1]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
