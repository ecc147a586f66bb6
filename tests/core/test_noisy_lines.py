"""Noisy meshes with the default options: lines traced on a smoothed copy, bound to the input,
close to what the clean mesh gives (length-based precision and recall within 2 h)."""

import numpy as np
import pytest

from core import extract_feature_lines
from core.lines.noisy import SPUR_LENGTH
from core.mesh import prepare_mesh
from samples import shapes
from samples.meshfile import read_mesh
from samples.metrics import line_precision_recall, noisy


def precision_recall(reference, found, h):
    return line_precision_recall(reference.lines, found.lines, h)


@pytest.mark.parametrize("name, before, organic, counted", [
    ("libigl_fandisk.off", 0.60, False, True),  # precision as the mesh is: 144 lines against the clean 42 (0.65
    # with the 45 that included 3 lines along the facets of its cylindrical face); 59 lines before the spurs went
    ("libigl_bunny.off", 0.87, True, False),  # 0.86 with the copy's 21 crease lines; 45 lines against 61
    ("libigl_fertility.off", 0.84, True, True),
    ("c3d_rocker-arm.obj", 0.77, True, False),
    ("libigl_decimated-max.obj", 0.76, True, False),  # 0.84 / 0.89 before the copy's lines had to beat its roughness
])  # the bumpy cube (0.77 / 0.89: noise lines on its round bumps, as strong as real ones) falls short of 0.85
def test_noisy_shared_meshes_give_the_clean_lines(shared_meshes, name, before, organic, counted):
    V, faces = read_mesh(shared_meshes / name)
    m = prepare_mesh(V, faces)
    clean = extract_feature_lines(m.V, m.F)
    assert not clean.settings["denoised"]  # a clean mesh is traced as it is
    Vn, h = noisy(m.V, m.F, 0.3)
    res = extract_feature_lines(Vn, m.F)
    assert res.settings["denoised"] and any("noisy" in w for w in res.warnings)
    assert res.settings["noise_typical_dihedral_deg"] > 3 * res.settings["noise_smoothed_dihedral_deg"]
    p, r = precision_recall(clean, res, h)
    assert p >= 0.85 and r >= 0.85, (p, r)
    assert res.settings["noise_organic"] == organic
    creases = [ln for ln in res.lines if ln.crease]
    if organic:  # the smoothing judged the shape organic: no creases, and the report says why
        assert not creases and any("organic shape" in w for w in res.warnings)
    assert all(ln.closed or ln.length >= SPUR_LENGTH * h for ln in creases)  # no spur of the copy's noise
    if counted:  # the number of lines within 25 % of the clean mesh's
        assert abs(len(res.lines) / len(clean.lines) - 1.0) <= 0.25, (len(res.lines), len(clean.lines))
    as_is = extract_feature_lines(Vn, m.F, denoise=False)
    assert not as_is.settings["denoised"]
    assert precision_recall(clean, as_is, h)[0] == pytest.approx(before, abs=0.02)  # what it was
    for ln in res.lines:  # bound to the noisy mesh as it is
        Q = (1 - ln.t)[:, None] * Vn[ln.edges[:, 0]] + ln.t[:, None] * Vn[ln.edges[:, 1]]
        assert np.array_equal(Q, ln.points)


def test_noisy_ellipsoid_keeps_its_salient_ridge_with_a_fifth_of_the_noise_lines():
    """A smooth analytic surface (one salient ridge) with sigma 0.3 h noise: the ridge is found,
    and the smoothed copy leaves a sixth of the lines the mesh as it is gives (measured 93 against
    542). The rest are residual-noise crossings: on a surface with almost no features, precision
    stays low (0.10 either way): a known limit."""
    V, F = shapes.ellipsoid(20000)
    m = prepare_mesh(V, F)
    clean = extract_feature_lines(V, F)
    Vn, h = noisy(m.V, m.F, 0.3)
    res = extract_feature_lines(Vn, F)
    as_is = extract_feature_lines(Vn, F, denoise=False)
    assert res.settings["denoised"]
    assert precision_recall(clean, res, h)[1] >= 0.85
    assert len(res.lines) <= 0.2 * len(as_is.lines), (len(res.lines), len(as_is.lines))


def test_denoise_option_is_checked_and_forcing_it_keeps_a_clean_part_close(shared_meshes):
    V, F = shapes.ellipsoid(2000)
    with pytest.raises(Exception, match="denoise"):
        extract_feature_lines(V, F, denoise="yes")
    V, faces = read_mesh(shared_meshes / "libigl_fandisk.off")
    m = prepare_mesh(V, faces)
    res = extract_feature_lines(m.V, m.F, denoise=True)
    clean = extract_feature_lines(m.V, m.F)
    assert res.settings["denoised"] and not clean.settings["denoised"]
    assert min(precision_recall(clean, res, m.h)) >= 0.9  # measured 0.98 / 0.95


def test_a_line_of_the_smoothed_copy_must_beat_its_roughness():
    """Strength min_strength + ROUGHNESS_STRENGTH theta length / h is the bar; creases pass."""
    from core.lines.feature_line import FeatureLine
    from core.lines.noisy import ROUGHNESS_STRENGTH, above_roughness

    def line(strength, length, crease=False):
        return FeatureLine(kind="ridge", points=np.zeros((2, 3)), edges=np.zeros((2, 2), np.int64), t=np.zeros(2),
                           closed=False, strength=strength, sharpness=0.0, length=length, crease=crease)
    bar = 1.0 + ROUGHNESS_STRENGTH * np.radians(8.0) * 20.0  # a 20 h line, 8 degrees of roughness
    lines = [line(bar * 1.01, 20.0), line(bar * 0.99, 20.0), line(bar * 0.99, 10.0), line(0.1, 20.0, crease=True)]
    assert [id(ln) for ln in above_roughness(lines, 1.0, 1.0, 8.0)] == [id(lines[i]) for i in (0, 2, 3)]
    assert len(above_roughness(lines, 1.0, 1.0, 0.0)) == 4  # no roughness: min_strength alone
