"""The README's demo: generate a sample mesh and run Crestline on it headless.

Stages that exist so far: generate -> extract feature lines -> save out/demo.blend.
Run through ``scripts/dev.sh demo`` (which sets up .venv first).
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
os.environ.setdefault("BLENDER_USER_RESOURCES", tempfile.mkdtemp(prefix="crestline-demo-"))
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "scripts"))

import bpy  # noqa: E402

import numpy as np  # noqa: E402
from devext import enable_checkout_extension  # noqa: E402

from core import shapes  # noqa: E402


def sample_object(name: str = "Sample") -> bpy.types.Object:
    """Triaxial ellipsoid (1, 0.7, 0.5), 20k irregular vertices, randomly rotated."""
    V, F = shapes.ellipsoid(20000)
    V = V @ shapes.random_rotation(7).T
    me = bpy.data.meshes.new(name)
    me.from_pydata(V.tolist(), [], F.tolist())
    ob = bpy.data.objects.new(name, me)
    bpy.context.scene.collection.objects.link(ob)
    bpy.context.view_layer.objects.active = ob
    return ob


def main() -> int:
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "out" / "demo.blend"
    enable_checkout_extension()
    bpy.ops.wm.read_homefile(use_empty=True)
    ob = sample_object()
    t = time.perf_counter()
    bpy.ops.mesh.crestline_extract()
    dt = time.perf_counter() - t
    fo = bpy.data.objects[f"{ob.name} Features"]
    kinds = np.empty(len(fo.data.curves), dtype=np.int8)
    if len(kinds):
        fo.data.attributes["crest_kind"].data.foreach_get("value", kinds)
    out.parent.mkdir(parents=True, exist_ok=True)
    bpy.ops.wm.save_as_mainfile(filepath=str(out))
    print("Crestline demo")
    print(f"  mesh        {ob.name}: {len(ob.data.vertices)} vertices, {len(ob.data.polygons)} faces")
    print(f"  extract     {int(np.sum(kinds == 0))} ridges, {int(np.sum(kinds == 1))} valleys, "
          f"{len(fo.data.points)} points in {dt:.2f} s")
    print("  (deformation is not implemented yet: that stage is skipped, not faked)")
    print(f"  saved       {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
