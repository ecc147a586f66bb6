"""Long operators from the UI: the work on a thread, progress, Esc (operators/background.py).

Headless Blender runs no modal handlers, so these tests take the operator's planned work (what
its ``invoke`` hands to the modal runner) and drive the same :class:`Runner` with the events
Blender would send: timers until the thread ends, navigation, other input, Esc.
"""

import bpy

import time
from importlib import import_module

import numpy as np
import pytest
from helpers import curve_attr, mesh_object

from samples import shapes


@pytest.fixture
def bg(addon):
    return import_module(addon + ".operators.background")


@pytest.fixture
def planned(bg, monkeypatch):
    """``planned(op, **props)``: the operator's Work, planned as invoke would, not yet run."""
    def plan(op, **props):
        got = []
        with monkeypatch.context() as m:
            m.setattr(bg, "run_now", lambda _op, _ctx, work: got.append(work) or {"FINISHED"})
            assert op(**props) == {"FINISHED"}
        (work,) = got
        return work
    return plan


class Reports(list):
    def __call__(self, level, text):
        self.append((next(iter(level)), text))


def drive(bg, work, *, until_fraction=None, events=()):
    """Start a Runner on ``work`` and send timers (and ``events`` once running) until it ends,
    or until the job's progress passes ``until_fraction``; returns (runner, reports, result, fractions)."""
    rep = Reports()
    runner = bg.Runner(work, rep, "Test")
    runner.start(bpy.context)
    fractions, result = [], {"PASS_THROUGH"}
    sent = list(events)
    t0 = time.perf_counter()
    while result in ({"PASS_THROUGH"}, {"RUNNING_MODAL"}):
        assert time.perf_counter() - t0 < 120
        if until_fraction is not None and runner.job.fraction > until_fraction:
            return runner, rep, None, fractions
        if sent and not runner.job.done:
            result = runner.step(bpy.context, *sent.pop(0))
            assert result in ({"PASS_THROUGH"}, {"RUNNING_MODAL"})
            continue
        time.sleep(0.02)
        fractions.append(runner.job.fraction)
        result = runner.step(bpy.context, "TIMER")
    return runner, rep, result, fractions


def lines_of(ob):
    cv = bpy.data.objects[f"{ob.name} Features"].data
    return curve_attr(cv, "position", 3), curve_attr(cv, "crest_edge", 2, np.int32)


@pytest.fixture
def egg():
    V, F = shapes.ellipsoid(40000)
    return mesh_object("Egg", V, F)


def test_extract_on_the_thread_gives_the_exec_result_with_progress(egg, bg, planned):
    assert bpy.ops.mesh.crestline_extract() == {"FINISHED"}
    P, E = lines_of(egg)
    work = planned(bpy.ops.mesh.crestline_extract)
    assert work.size == 40000 >= bg.MODAL_MIN_VERTICES  # invoke would run it modal
    bpy.data.objects.remove(bpy.data.objects["Egg Features"])
    runner, rep, result, fractions = drive(bg, work, events=[("MIDDLEMOUSE", "PRESS"), ("A", "PRESS")])
    assert result == {"FINISHED"}
    P2, E2 = lines_of(egg)
    assert np.array_equal(P, P2) and np.array_equal(E, E2)
    assert [lv for lv, _ in rep][-1] == "INFO" and "Egg Features: 1 ridge" in rep[-1][1]
    inner = [f for f in fractions if 0 < f < 1]
    assert inner and inner == sorted(inner)  # the cursor moved forward while the thread worked


def test_navigation_passes_and_other_input_waits(egg, bg, planned):
    work = planned(bpy.ops.mesh.crestline_extract)
    runner = bg.Runner(work, Reports(), "Test")
    runner.start(bpy.context)
    try:
        assert runner.step(bpy.context, "MIDDLEMOUSE", "PRESS") == {"PASS_THROUGH"}
        assert runner.step(bpy.context, "WHEELUPMOUSE", "PRESS") == {"PASS_THROUGH"}
        for key in ("A", "G", "X", "DEL", "Z", "LEFTMOUSE"):
            assert runner.step(bpy.context, key, "PRESS") == {"RUNNING_MODAL"}, key
    finally:
        runner.cancel(bpy.context)
    assert "Egg Features" not in bpy.data.objects


def test_esc_stops_the_thread_and_writes_nothing(egg, bg, planned):
    before = {o.name for o in bpy.data.objects}
    work = planned(bpy.ops.mesh.crestline_extract)
    runner, rep, result, _ = drive(bg, work, until_fraction=0.4)
    assert result is None and not runner.job.done
    t0 = time.perf_counter()
    assert runner.step(bpy.context, "ESC", "PRESS") == {"CANCELLED"}
    assert runner.job.done and time.perf_counter() - t0 < 5.0  # stopped at a checkpoint, not at the end
    assert runner.job.fraction < 0.95
    assert {o.name for o in bpy.data.objects} == before
    assert rep == [("INFO", "Test: cancelled, nothing was changed")]


@pytest.fixture
def bumps():
    V, F = shapes.gaussian_bump(30000, 0.3, 0.18, 1.6, centres=((-0.7, 0), (0.7, 0)))
    ob = mesh_object("Bumps", V, F)
    assert bpy.ops.mesh.crestline_extract() == {"FINISHED"}
    fo = bpy.data.objects["Bumps Features"]
    cv = fo.data
    P = curve_attr(cv, "position", 3)
    kinds = curve_attr(cv, "crest_kind", dtype=np.int8)
    offs = np.empty(len(cv.curves) + 1, np.int32)
    cv.curve_offset_data.foreach_get("value", offs)
    c = int(np.nonzero(kinds == 1)[0][0])
    P[offs[c]:offs[c + 1], 2] += 0.1
    cv.attributes["position"].data.foreach_set("vector", P.ravel())
    bpy.context.view_layer.objects.active = ob
    return ob, fo


def key(ob, name):
    kb = ob.data.shape_keys.key_blocks[name]
    co = np.empty(len(kb.data) * 3, np.float32)
    kb.data.foreach_get("co", co)
    return co


@pytest.mark.parametrize("op, props, key_name", [
    ("deform", dict(method="arap"), "Crestline"),
    ("smooth", {}, "Crestline Smooth"),
    ("sharpen", dict(curve_index=0, iterations=40), "Crestline"),
])
def test_modal_runs_equal_exec_and_esc_leaves_the_keys(bumps, bg, planned, op, props, key_name):
    ob, _ = bumps
    call = getattr(bpy.ops.mesh, f"crestline_{op}")
    assert call(**props) == {"FINISHED"}
    want = key(ob, key_name)
    keys_before = [k.name for k in ob.data.shape_keys.key_blocks]
    runner, rep, result, _ = drive(bg, planned(call, **props))
    assert result == {"FINISHED"}, rep
    assert np.array_equal(key(ob, key_name), want)  # the same result, bit for bit
    # Esc as soon as the thread runs: the keys stay as they were
    ob.data.shape_keys.key_blocks[key_name].data.foreach_set("co", np.zeros_like(want))
    runner = bg.Runner(planned(call, **props), Reports(), "Test")
    runner.start(bpy.context)
    assert runner.step(bpy.context, "ESC", "PRESS") == {"CANCELLED"} and runner.job.done
    assert [k.name for k in ob.data.shape_keys.key_blocks] == keys_before
    assert not key(ob, key_name).any()


def test_a_target_removed_while_running_is_not_written(bumps, bg, planned):
    ob, fo = bumps
    work = planned(bpy.ops.mesh.crestline_deform)
    rep = Reports()
    runner = bg.Runner(work, rep, "Deform")
    runner.start(bpy.context)
    bpy.data.objects.remove(fo)
    bpy.data.objects.remove(ob)
    while (r := runner.step(bpy.context, "TIMER")) == {"PASS_THROUGH"}:
        time.sleep(0.02)
    assert r == {"CANCELLED"}
    assert rep[-1] == ("ERROR", "the object was removed while Crestline was computing: nothing was written")


def test_an_error_on_the_thread_is_reported(bg):
    from importlib import import_module as im
    errors = im(bg.__name__.rsplit(".", 2)[0] + ".core.errors")

    def compute():
        raise errors.NoLinesError("no feature lines to edit")

    rep = Reports()
    runner = bg.Runner(bg.Work(compute, lambda r: [("INFO", "never")], size=10**6, what="testing"), rep, "Test")
    runner.start(bpy.context)
    while (r := runner.step(bpy.context, "TIMER")) == {"PASS_THROUGH"}:
        time.sleep(0.01)
    assert r == {"CANCELLED"} and rep == [("ERROR", "no feature lines to edit")]
