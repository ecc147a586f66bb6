"""What the live preview reuses between edits (core.linalg.cache.SameInputs) is reused only while
its inputs are equal: a changed mesh, binding, rest position or moved set is never served stale."""

import numpy as np
import pytest

from core.deform.job import deform_to_curves
from core.linalg.cache import FactorCache, SameInputs
from core.lines.binding import stack_lines
from samples import shapes


def test_same_inputs_recomputes_on_any_change_and_keeps_no_reference_to_them():
    memo, calls = SameInputs(), []

    def get(*inputs):
        return memo.get(inputs, lambda: calls.append(inputs) or len(calls))

    a = np.arange(6.0)
    assert get(a, "x") == 1 and get(a.copy(), "x") == 1  # equal values: reused
    a[2] = 7.0  # the caller changes its array in place after the call: a copy was kept
    assert get(a, "x") == 2
    assert get(a.astype(np.float32), "x") == 3  # another dtype is another input
    assert get(a, "y") == 4 and get(a, None) == 5 and get(a.reshape(2, 3), None) == 6
    with pytest.raises(ZeroDivisionError):
        memo.get((a,), lambda: 1 / 0)
    assert get(a, None) == 7  # a failed computation left nothing behind


def _bumps():
    from core import extract_feature_lines

    V, F = shapes.gaussian_bump(6000, 0.3, 0.18, 1.6, centres=((-0.7, 0), (0.7, 0)))
    pos, edges, t, cur = stack_lines(extract_feature_lines(V, F).lines)
    return V, F, pos, edges, t, cur


def test_repeated_deformations_equal_fresh_ones_when_the_mesh_bindings_or_moved_set_change():
    """Each call in a sequence that changes one input at a time equals the same call made with
    every memo cleared (fresh factor cache too): bit for bit."""
    from core.deform import constraints, job, junctions

    V, F, pos, edges, t, cur = _bumps()
    right = pos[:, 0] > 0.3
    moved = pos.copy()
    moved[right] += [0.0, 0.0, 0.05]
    V2 = V.copy()
    V2[:, 2] *= 1.1  # the mesh edited between two edits (same topology)
    rest2 = pos.copy()
    rest2[right] += [0.0, 0.0, 0.02]  # other rest positions: the rows change
    moved3 = pos.copy()
    moved3[~right & (pos[:, 0] < -0.3)] += [0.0, 0.0, 0.05]  # another moved set: other junctions
    calls = [dict(V=V, position=moved, rest=pos), dict(V=V, position=moved * 1.001, rest=pos),
             dict(V=V2, position=moved, rest=pos), dict(V=V, position=moved, rest=rest2),
             dict(V=V, position=moved3, rest=pos), dict(V=V, position=moved, rest=pos)]
    cache = FactorCache()
    for c in calls:
        for method in ("laplacian_cotan", "arap"):
            kw = dict(position=c["position"], rest=c["rest"], edges=edges, t=t, curve_of_point=cur, method=method)
            got = deform_to_curves(c["V"], F, cache=cache, **kw)
            for memo in (constraints._ROWS, junctions._NEAR, junctions._ROW_VERTICES, job._MESH_KEY,
                         job._SYSTEM_KEY, job._POINT_TREE):
                memo.clear()
            job._REST_CACHE.clear()
            fresh = deform_to_curves(c["V"], F, cache=FactorCache(), **kw)
            assert np.array_equal(got.X, fresh.X), method
            assert got.warnings == fresh.warnings and got.n_handles == fresh.n_handles


def test_junction_plans_reused_across_edits_equal_fresh_ones():
    """The falloff plan and shared-vertex entries are kept while the rest, rows and moved set
    repeat (the live preview); the offsets of each edit must still be those of a fresh solve,
    including where rows share mesh vertices (conflicts) and where none do (one pass)."""
    from core.deform import junctions as J

    rng = np.random.default_rng(3)
    p = 240
    curves = np.repeat(np.arange(6), p // 6)
    rest = np.cumsum(rng.normal(scale=0.3, size=(p, 3)), axis=0)
    moved = curves == 2
    for idx in (rng.integers(0, 150, (p, 3)), np.arange(3 * p).reshape(p, 3)):  # shared vertices, none
        w = rng.random((p, 3))
        reused = []
        for _ in range(3):
            position = rest + moved[:, None] * rng.normal(size=(p, 3))
            got = J.junction_displacements(rest, position, idx, w, moved, curves, None, 0.5)
            for c in (J._PLANS + [J._ROW_VERTICES, J._NEAR]):
                c.clear()
            fresh = J.junction_displacements(rest, position, idx, w, moved, curves, None, 0.5)
            assert np.array_equal(got.offset, fresh.offset)
            assert (got.n_points, got.n_lines, got.n_shared) == (fresh.n_points, fresh.n_lines, fresh.n_shared)
            reused.append(got.offset)
        assert got.n_points > 0 and not np.array_equal(reused[0], reused[1])  # the edits differ and bend lines
