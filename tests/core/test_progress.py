"""Progress reported by long core calls only moves forward, also where a call changes its plan
(Auto smoothing falling back to the Laplacian, extraction of a noisy mesh on a smoothed copy)."""

import numpy as np

from core import extract_feature_lines, smooth_keeping_lines
from core.progress import reporting
from samples import shapes
from samples.metrics import noisy


def _progress(call) -> list[float]:
    seen: list[float] = []
    with reporting(lambda f: seen.append(f) or False):
        call()
    return seen


def test_auto_smoothing_that_falls_back_to_the_laplacian_reports_forward():
    V, F = shapes.rounded_box(6000)  # coarse rounded edges: Auto takes the Laplacian
    Vn, _ = noisy(V, F, 0.3)
    E0 = np.zeros((0, 2), int)
    res = []
    seen = _progress(lambda: res.append(smooth_keeping_lines(Vn, F, idx=E0, w=np.zeros((0, 2)))))
    assert res[0].method == "laplacian"
    assert len(seen) > 10 and np.all(np.diff(seen) >= 0), seen
    assert max(seen) > 0.8  # the Laplacian's solves come after the filter's 0-0.8


def test_extraction_of_a_noisy_mesh_reports_forward():
    V, F = shapes.ellipsoid(6000)
    Vn, _ = noisy(V, F, 0.3)
    res = []
    seen = _progress(lambda: res.append(extract_feature_lines(Vn, F)))
    assert res[0].settings["denoised"]
    assert len(seen) > 5 and np.all(np.diff(seen) >= 0), seen
