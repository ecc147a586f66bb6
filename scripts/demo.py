"""The README's demo: generate a sample mesh and run Crestline on it headless.

Stages: generate -> extract feature lines -> move one ridge (a scale about its centre, as
the S key would) -> deform (ARAP, shape key "Crestline") -> save out/demo.blend and render the
before/after picture out/demo.png (Workbench, headless).
Run through ``scripts/dev.sh demo`` (which sets up .venv first).
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
from importlib import import_module
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
os.environ.setdefault("BLENDER_USER_RESOURCES", tempfile.mkdtemp(prefix="crestline-demo-"))
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "scripts"))

import bpy  # noqa: E402

import numpy as np  # noqa: E402
from devext import enable_checkout_extension  # noqa: E402

from samples import shapes  # noqa: E402


def sample_object(name: str = "Sample") -> bpy.types.Object:
    """Triaxial ellipsoid (1, 0.7, 0.5), 20k irregular vertices, randomly rotated."""
    V, F = shapes.ellipsoid(20000)
    return mesh_object(name, V @ shapes.random_rotation(7).T, F)


def mesh_object(name: str, V: np.ndarray, F: np.ndarray) -> bpy.types.Object:
    """A new mesh object (V, F) in the scene, made the active object."""
    me = bpy.data.meshes.new(name)
    me.from_pydata(V.tolist(), [], F.tolist())
    ob = bpy.data.objects.new(name, me)
    bpy.context.scene.collection.objects.link(ob)
    bpy.context.view_layer.objects.active = ob
    return ob


def move_one_ridge(fo: bpy.types.Object, factor: float = 1.15) -> int:
    """Scale the first ridge by ``factor`` about its centre, in the feature object's Edit Mode."""
    cv = fo.data
    kinds = np.empty(len(cv.curves), np.int8)
    cv.attributes["crest_kind"].data.foreach_get("value", kinds)
    offs = np.empty(len(cv.curves) + 1, np.int32)
    cv.curve_offset_data.foreach_get("value", offs)
    r = int(np.nonzero(kinds == 0)[0][0])
    P = np.empty(len(cv.points) * 3, np.float32)
    cv.attributes["position"].data.foreach_get("vector", P)
    P = P.reshape(-1, 3)
    sl = slice(offs[r], offs[r + 1])
    c = P[sl].mean(0)
    P[sl] = c + (P[sl] - c) * factor
    bpy.context.view_layer.objects.active = fo
    bpy.ops.object.mode_set(mode="EDIT")
    cv.attributes["position"].data.foreach_set("vector", P.ravel())
    cv.update_tag()
    bpy.ops.object.mode_set(mode="OBJECT")
    return sl.stop - sl.start


def main() -> int:
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "out" / "demo.blend"
    addon = enable_checkout_extension()
    bpy.ops.wm.read_homefile(use_empty=True)
    ob = sample_object()
    t = time.perf_counter()
    bpy.ops.mesh.crestline_extract()
    dt = time.perf_counter() - t
    fo = bpy.data.objects[f"{ob.name} Features"]
    kinds = np.empty(len(fo.data.curves), dtype=np.int8)
    if len(kinds):
        fo.data.attributes["crest_kind"].data.foreach_get("value", kinds)
    moved = move_one_ridge(fo)
    # the operator's own body (mesh.crestline_deform runs exactly this), called directly so the
    # demo can print the result's numbers
    deform_op = import_module(addon + ".operators.deform")
    bpy.context.view_layer.objects.active = ob
    t = time.perf_counter()
    res = deform_op.run(bpy.context, ob, fo, {"method": "arap", "handle_weight": 100.0, "hard": False,
                                             "iterations": 20, "free_unmoved": False, "roi": 0.0,
                                             "anchor_group": "crest_anchors"})
    dt_deform = time.perf_counter() - t
    out.parent.mkdir(parents=True, exist_ok=True)
    bpy.ops.wm.save_as_mainfile(filepath=str(out))
    print("Crestline demo")
    print(f"  mesh        {ob.name}: {len(ob.data.vertices)} vertices, {len(ob.data.polygons)} faces")
    print(f"  extract     {int(np.sum(kinds == 0))} ridges, {int(np.sum(kinds == 1))} valleys, "
          f"{len(fo.data.points)} points in {dt:.2f} s")
    print(f"  edit        ridge 0 scaled x1.15 about its centre ({moved} points)")
    print(f"  deform      ARAP, {res.iterations} iterations, max handle error {res.handle_error:.2e} "
          f"({res.handle_error / res.h:.4f} h) in {dt_deform:.2f} s, backend {res.backend}")
    print("  result      shape key 'Crestline' on the mesh (Basis untouched)")
    print(f"  saved       {out}")
    picture = before_after(ob, fo, res.X, out.with_suffix(".png"))  # last: rendering resets the scene
    print(f"  picture     {picture} (before | after; the moved ridge in pink)")
    return 0


def before_after(ob, fo, X: np.ndarray, path: Path) -> Path:
    """out/demo.png: the sample with its lines before the edit, and the deformed mesh after."""
    from gallery import render, stitch

    n = len(ob.data.vertices)
    V = np.empty(n * 3, np.float32)
    ob.data.vertices.foreach_get("co", V)
    lv = np.empty(len(ob.data.loops), np.int32)
    ob.data.loops.foreach_get("vertex_index", lv)
    F = lv.reshape(-1, 3)
    cv = fo.data
    offs = np.empty(len(cv.curves) + 1, np.int32)
    cv.curve_offset_data.foreach_get("value", offs)
    P = np.empty(len(cv.points) * 3, np.float32)
    cv.attributes["position"].data.foreach_get("vector", P)
    R = np.empty(len(cv.points) * 3, np.float32)
    cv.attributes["crest_rest"].data.foreach_get("vector", R)
    P, R = P.reshape(-1, 3), R.reshape(-1, 3)
    moved = [(P[offs[i]:offs[i + 1]], True) for i in range(len(cv.curves))
             if np.abs(P[offs[i]:offs[i + 1]] - R[offs[i]:offs[i + 1]]).max() > 0]
    rest = [(R[offs[i]:offs[i + 1]], True) for i in range(len(cv.curves))]
    pink, warm = (1.0, 0.1, 0.6, 1), (0.95, 0.35, 0.08, 1)
    a = render(path.with_name("_before.png"), V.reshape(-1, 3), F, extra=[(rest, warm)], size=(480, 400))
    b = render(path.with_name("_after.png"), X, F, extra=[(moved, pink)], size=(480, 400))
    return stitch([a, b], path)


if __name__ == "__main__":
    sys.exit(main())
