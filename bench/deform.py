"""Deformation speed: Blender's Laplacian Deform modifier against Crestline, in one process.

    .venv/bin/python bench/deform.py [--levels 3,4] [--repeats 5]

Subdivided Suzanne (Catmull-Clark level 3 ~ 31k vertices, level 4 ~ 126k), at unit scale and
scaled x4, with the same anchors (back of the head and both eyes: every component anchored)
and the same handle (the left ear, moved by (0, 0, 0.3) x scale):

* Blender: Hook (handle) + Laplacian Deform (anchors + handle) modifiers. Bind time, then the
  per-evaluation time after moving the hook (median). The bind operator is called once per
  modifier (calling it twice aborts bpy 5.0.1, so a fresh modifier is added per case).
* Crestline: a feature object whose points sit on the same vertices (t = 0 bindings), live
  preview on; first update (factorises) and the median per-update time afterwards, through the
  live-preview handler (read curves -> solve -> write shape key), Laplacian (cotangent) and ARAP;
  "floor": one bare back-substitution (3 right-hand sides) of the Laplacian update's own cached
  factor, timed right after each update (median), and the update's ratio to it. Headless
  Blender solves every edit in full (fold-overs counted); "drag" is the Laplacian update as the
  UI's timer runs it while a curve is dragged (the same solve, fold-overs counted when the drag
  stops), with its own interleaved floor.
* ARAP per iteration at ~50k vertices (core, after factorisation, warm), with the backend named,
  against the floor of a Laplacian update of the same mesh and constraints and against ARAP's own
  back-substitution (both with 3 right-hand sides, interleaved with the iterations).

Times are medians in milliseconds; compare ratios measured in this same process.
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

from core.deform.deformers import ARAPDeformer, DeformSystem, LaplacianDeformer  # noqa: E402
from core.linalg.solvers import available_backends  # noqa: E402
from samples import shapes  # noqa: E402


def suzanne(level: int, scale: float, name: str) -> bpy.types.Object:
    bpy.ops.mesh.primitive_monkey_add()
    ob = bpy.context.active_object
    ob.name = name
    m = ob.modifiers.new("S", "SUBSURF")
    m.levels = level
    bpy.ops.object.modifier_apply(modifier="S")
    co = np.empty(len(ob.data.vertices) * 3, np.float32)
    ob.data.vertices.foreach_get("co", co)
    ob.data.vertices.foreach_set("co", co * scale)
    ob.data.update()
    return ob


def groups(ob, scale):
    import scipy.sparse as sp
    from scipy.sparse import csgraph

    n = len(ob.data.vertices)
    co = np.empty(n * 3, np.float32)
    ob.data.vertices.foreach_get("co", co)
    co = co.reshape(-1, 3) / scale
    ev = np.empty(len(ob.data.edges) * 2, np.int32)
    ob.data.edges.foreach_get("vertices", ev)
    E = ev.reshape(-1, 2)
    A = sp.coo_matrix((np.ones(len(E)), (E[:, 0], E[:, 1])), shape=(n, n))
    _, lab = csgraph.connected_components(A + A.T, directed=False)
    big = np.argmax(np.bincount(lab))
    anchors = np.nonzero((co[:, 1] > 0.45) | (lab != big))[0]
    handle = np.nonzero(co[:, 0] > 1.15)[0]
    return anchors, handle, E


def time_modifier(ob, anchors, handle, d, repeats):
    vg = ob.vertex_groups.new(name="anchors")
    vg.add(np.concatenate([anchors, handle]).tolist(), 1.0, "REPLACE")
    empty = bpy.data.objects.new("HookEmpty", None)
    bpy.context.scene.collection.objects.link(empty)
    hm = ob.modifiers.new("Hook", "HOOK")
    hm.object = empty
    hm.vertex_indices_set(handle.tolist())
    ld = ob.modifiers.new("LD", "LAPLACIANDEFORM")
    ld.vertex_group = "anchors"
    bpy.context.view_layer.objects.active = ob
    bpy.context.view_layer.update()
    t = time.perf_counter()
    with bpy.context.temp_override(object=ob, active_object=ob):
        bpy.ops.object.laplaciandeform_bind(modifier="LD")
    bpy.context.view_layer.update()
    bind = time.perf_counter() - t
    ts = []
    ok = True
    for k in range(repeats):
        empty.location = d * (k + 1) / repeats
        t = time.perf_counter()
        bpy.context.view_layer.update()
        ev = ob.evaluated_get(bpy.context.evaluated_depsgraph_get())
        me = ev.to_mesh()
        co = np.empty(len(me.vertices) * 3, np.float32)
        me.vertices.foreach_get("co", co)
        ts.append(time.perf_counter() - t)
        ev.to_mesh_clear()
    rest = np.empty(len(ob.data.vertices) * 3, np.float32)
    ob.data.vertices.foreach_get("co", rest)
    disp = np.linalg.norm(co.reshape(-1, 3) - rest.reshape(-1, 3), axis=1)
    free = np.ones(len(disp), dtype=bool)
    free[anchors] = free[handle] = False
    # a failed solve ("The system did not find a solution") leaves only the hooked vertices moved:
    # the modifier worked when the free vertices followed the handle
    moved = float(disp[free].max())
    ok = bool(np.all(np.isfinite(co)) and ld.is_bind and moved > 1e-2 * np.abs(d).max())
    bpy.data.objects.remove(empty)
    return bind, float(np.median(ts)), ok, moved


def feature_object_on(ob, anchors, handle, E):
    """A Crestline feature object with one point per constrained vertex (t = 0 bindings)."""
    feature_object = import_module(ADDON + ".operators.feature_io")
    n = len(ob.data.vertices)
    nb = np.full(n, -1)
    nb[E[:, 0]] = E[:, 1]
    nb[E[:, 1]] = E[:, 0]
    co = np.empty(n * 3, np.float32)
    ob.data.vertices.foreach_get("co", co)
    co = co.reshape(-1, 3)
    cv = bpy.data.hair_curves.new(ob.name + " Features")
    cv.add_curves([len(anchors), len(handle)])
    vs = np.concatenate([anchors, handle])
    a, b = np.minimum(vs, nb[vs]), np.maximum(vs, nb[vs])
    t = (vs == b).astype(np.float32)
    cv.attributes["position"].data.foreach_set("vector", co[vs].ravel())
    cv.attributes.new("crest_edge", "INT32_2D", "POINT").data.foreach_set("value", np.stack([a, b], 1).ravel())
    cv.attributes.new("crest_t", "FLOAT", "POINT").data.foreach_set("value", t)
    cv.attributes.new("crest_rest", "FLOAT_VECTOR", "POINT").data.foreach_set("vector", co[vs].ravel())
    cv.surface = ob
    fo = bpy.data.objects.new(cv.name, cv)
    fo[feature_object.ROLE] = True
    bpy.context.scene.collection.objects.link(fo)
    fo.parent = ob
    return fo, slice(len(anchors), len(vs))


def time_crestline(ob, anchors, handle, E, d, repeats, method, drag=False):
    """(first update, median update, median floor) in seconds. ``drag``: each edit is solved as
    the UI's timer solves it while a curve is dragged (``live.flush(preview=True)``: the Laplacian
    solve is the same, its fold-overs are counted once the drag stops); headless Blender has no
    timers, so the timer's call is made at once in the handler's place."""
    live = import_module(ADDON + ".operators.live")
    if drag:
        saved = live._interactive, live._schedule
        live._interactive, live._schedule = (lambda: True), (lambda: live.flush(preview=True))
        p0 = live.LIVE_STATS["previews"]
        try:
            out = time_crestline(ob, anchors, handle, E, d, repeats, method)
        finally:
            live._interactive, live._schedule = saved
        assert live.LIVE_STATS["previews"] - p0 == repeats + 1, live.LIVE_STATS
        return out
    cache = import_module(ADDON + ".core.linalg.cache").DEFAULT_CACHE
    cache.clear()
    fo, sl = feature_object_on(ob, anchors, handle, E)
    s = bpy.context.scene.crestline
    s.method, s.iterations, s.handle_weight = method, 3, 100.0
    s.live = True
    P0 = np.empty(len(fo.data.points) * 3, np.float32)
    fo.data.attributes["position"].data.foreach_get("vector", P0)
    P0 = P0.reshape(-1, 3)
    ts, floor = [], []
    n0 = live.LIVE_STATS["updates"]
    rng = np.random.default_rng(0)
    for k in range(repeats + 1):
        P = P0.copy()
        P[sl] += d * (k + 1) / (repeats + 1)
        fo.data.attributes["position"].data.foreach_set("vector", P.ravel())
        fo.data.update_tag()
        t = time.perf_counter()
        bpy.context.view_layer.update()
        ts.append(time.perf_counter() - t)
        # the floor, interleaved: one bare back-substitution of the same factor, 3 right-hand sides
        solver = next(reversed(cache._items.values())).solver
        B = rng.normal(size=(solver.n, 3))
        t = time.perf_counter()
        solver.solve(B)
        floor.append(time.perf_counter() - t)
    s.live = False
    assert live.LIVE_STATS["updates"] - n0 == repeats + 1, live.LIVE_STATS
    assert cache.misses == 1, "only the first update may factorise"
    return ts[0], float(np.median(ts[1:])), float(np.median(floor[1:]))


def reset(ob):
    """Remove the feature object and the shape keys the last timing left on ``ob``."""
    for fo in [o for o in bpy.data.objects if o.parent == ob and o.type == "CURVES"]:
        bpy.data.objects.remove(fo)
    if ob.data.shape_keys:
        ob.shape_key_clear()


def _bare_solve(solver, repeats: int = 7) -> float:
    """Median time of one back-substitution of ``solver`` with 3 random right-hand sides."""
    rng = np.random.default_rng(0)
    ts = []
    for _ in range(repeats):
        B = rng.normal(size=(solver.n, 3))
        t = time.perf_counter()
        solver.solve(B)
        ts.append(time.perf_counter() - t)
    return float(np.median(ts))


def arap_per_iteration(n=50_000, iterations=10, repeats=5):
    """(n, factorise s, s per warm iteration, backend, the Laplacian update's floor and ARAP's own
    back-substitution on the same mesh and constraints), iterations and floors interleaved."""
    V, F = shapes.ellipsoid(n)
    anchors = np.nonzero(V[:, 0] < -0.6)[0]
    handle = np.nonzero(V[:, 0] > 0.8)[0]
    idx = np.concatenate([anchors, handle])[:, None].repeat(2, 1)
    w = np.tile([1.0, 0.0], (len(idx), 1))
    target = V[idx[:, 0]].copy()
    target[len(anchors):] += [0, 0, 0.2]
    t = time.perf_counter()
    D = ARAPDeformer(DeformSystem(V, F, idx, w, np.zeros(0, int), 100.0))
    fac = time.perf_counter() - t
    lap = LaplacianDeformer(DeformSystem(V, F, idx, w, np.zeros(0, int), 100.0), weights="cotan")
    D.solve(target, iterations=1, tol=0)
    per, floor, own = [], [], []
    for _ in range(repeats):
        t = time.perf_counter()
        D.solve(target, iterations=iterations, tol=0, warm=True)
        per.append((time.perf_counter() - t) / iterations)
        floor.append(_bare_solve(lap.solver, 3))
        own.append(_bare_solve(D.solver, 3))
    return len(V), fac, float(np.median(per)), D.backend, float(np.median(floor)), float(np.median(own))


def main() -> int:
    global ADDON
    ap = argparse.ArgumentParser()
    ap.add_argument("--levels", default="3,4")
    ap.add_argument("--scales", default="1,4")
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args()
    ADDON = enable_checkout_extension()
    print(f"deform  bpy {bpy.app.version_string}  numpy {np.__version__}  backends {available_backends()}"
          "  (median ms; one process)")
    print(f"{'case':<14}{'nV':>8}  {'LD bind':>9} {'LD eval':>9} {'LD ok':>6}  "
          f"{'lap 1st':>9} {'lap upd':>9} {'floor':>7} {'upd/fl':>6} {'drag':>6} {'drag/fl':>7} "
          f"{'arap 1st':>9} {'arap upd':>9}  {'eval/upd':>8}")
    for level in map(int, a.levels.split(",")):
        for scale in map(float, a.scales.split(",")):
            bpy.ops.wm.read_homefile(use_empty=True)
            d = np.array([0.0, 0.0, 0.3 * scale])
            ob = suzanne(level, scale, "Blender")
            anchors, handle, E = groups(ob, scale)
            bind, ev, ok, _ = time_modifier(ob, anchors, handle, d, a.repeats)
            ob2 = suzanne(level, scale, "Crestline")
            lap1, lapu, lapf = time_crestline(ob2, anchors, handle, E, d, a.repeats, "laplacian_cotan")
            reset(ob2)
            _, dragu, dragf = time_crestline(ob2, anchors, handle, E, d, a.repeats, "laplacian_cotan", drag=True)
            reset(ob2)
            ar1, aru, _ = time_crestline(ob2, anchors, handle, E, d, a.repeats, "arap")
            print(f"L{level} x{scale:g}{'':<8}{len(ob.data.vertices):>8}  {bind * 1e3:>9.0f} {ev * 1e3:>9.1f} "
                  f"{'yes' if ok else 'NO':>6}  {lap1 * 1e3:>9.0f} {lapu * 1e3:>9.1f} {lapf * 1e3:>7.1f} "
                  f"{lapu / lapf:>6.2f} {dragu * 1e3:>6.1f} {dragu / dragf:>7.2f} {ar1 * 1e3:>9.0f} "
                  f"{aru * 1e3:>9.1f}  {ev / lapu:>8.1f}")
    n, fac, per, be, floor, own = arap_per_iteration()
    print(f"ARAP per iteration at {n} vertices (core, {be}, warm): factorise {fac * 1e3:.0f} ms, "
          f"{per * 1e3:.1f} ms per iteration; the Laplacian update's floor (3 right-hand sides) {floor * 1e3:.1f} ms "
          f"(ratio {per / floor:.2f}), ARAP's own back-substitution {own * 1e3:.1f} ms (ratio {per / own:.2f})")
    return 0


ADDON = ""

if __name__ == "__main__":
    sys.exit(main())
