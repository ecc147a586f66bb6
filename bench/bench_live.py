"""Live preview: what a curve edit costs the UI thread, at 80k vertices.

    .venv/bin/python bench/bench_live.py [--vertices 80000] [--edits 15]

The depsgraph handler only hashes the feature curves' positions and queues a solve (a timer
runs it in the interactive UI, so edits that arrive together are solved once); this prints the
handler's time per edit (what blocks the UI) next to the solve it defers (headless Blender runs
no timers, so the handler flushes at once and both are timed in the same process).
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
    s.method = "laplacian_cotan"
    s.live = True
    P = np.empty(len(fo.data.points) * 3, np.float32)
    fo.data.attributes["position"].data.foreach_get("vector", P)
    P = P.reshape(-1, 3)
    right = P[:, 0] > 0
    handler, solve = [], []
    for i in range(a.edits + 1):
        P[right, 2] += 0.002
        fo.data.attributes["position"].data.foreach_set("vector", P.ravel())
        fo.data.update_tag()
        t = time.perf_counter()
        bpy.context.view_layer.update()  # depsgraph -> handler (-> flush, headless)
        total = 1e3 * (time.perf_counter() - t)
        if i:  # the first edit factorises
            handler.append(live.LIVE_STATS["handler_ms"])
            solve.append(total - live.LIVE_STATS["handler_ms"])
    print(f"live preview  bpy {bpy.app.version_string}  {len(ob.data.vertices)} vertices, "
          f"{len(fo.data.points)} curve points, {a.edits} edits (median ms)")
    print(f"{'handler (UI thread)':>22} {'deferred solve':>15} {'ratio':>7}")
    h, sv = float(np.median(handler)), float(np.median(solve))
    print(f"{h:22.2f} {sv:15.1f} {h / sv:7.3f}")
    print("live status:", live.status_text(fo))
    return 0


if __name__ == "__main__":
    sys.exit(main())
