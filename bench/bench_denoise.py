"""Denoising quality and speed: Crestline's smoothing against the plain Laplacian and MeshLab.

    .venv/bin/python bench/bench_denoise.py [--sigma 0.3[,0.1,...]] [--size 200000]

Shared meshes (../shared/meshes) with Gaussian normal noise sigma h (seeded; each sigma of the
comma-separated list in turn, 0 = the clean mesh), each method on the same noisy mesh in this
process: mean face-normal error against the clean mesh's same faces in the crease band (faces
on an edge sharper than 30 deg) and elsewhere, RMS distance to the clean surface in h, volume
change. Crestline's lines come from the default extraction on the
noisy mesh, as a user would get them. MeshLab's filters run through pymeshlab (a benchmark-only
dependency: `pip install pymeshlab`; skipped with a message when absent). Then the time of one
default smoothing at --size vertices against one plain Laplacian smoothing (median of 3).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

from core import extract_feature_lines, smooth_keeping_lines  # noqa: E402
from core.lines.binding import stack_lines  # noqa: E402
from core.mesh import prepare_mesh  # noqa: E402
from samples import shapes  # noqa: E402
from samples.meshfile import read_mesh  # noqa: E402
from samples.metrics import crease_band, denoise_errors, noisy  # noqa: E402

MESHES = ROOT.parent / "shared" / "meshes"
CASES = ["libigl_fandisk.off", "c3d_rocker-arm.obj", "libigl_bunny.off", "libigl_fertility.off"]


def crestline(Vn, F, method):
    res = extract_feature_lines(Vn, F)
    _, E, t, cur = stack_lines(res.lines)
    return smooth_keeping_lines(Vn, F, idx=E, w=np.stack([1 - t, t], 1), point_line=cur, method=method).X


def meshlab(Vn, F, which):
    import pymeshlab

    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(vertex_matrix=Vn, face_matrix=F))
    if which == "taubin":
        ms.apply_coord_taubin_smoothing(stepsmoothnum=30)
    else:
        ms.apply_coord_two_steps_smoothing(stepsmoothnum=3, normalthr=60.0, stepnormalnum=20, stepfitnum=20)
    return ms.current_mesh().vertex_matrix()


def table(sigma: float, have_ml: bool) -> None:
    print(f"denoising  sigma = {sigma} h normal noise, seed 0; errors against the clean mesh")
    print(f"{'mesh':14} {'method':28} {'crease_deg':>10} {'flat_deg':>9} {'rms_h':>7} {'volume_%':>9} {'s':>6}")
    for name in CASES:
        path = MESHES / name
        if not path.exists():
            print(f"{name}: skipped (../shared/meshes is not present)")
            continue
        V, faces = read_mesh(path)
        m = prepare_mesh(V, faces)
        V, F = m.V, m.F
        Vn, h = noisy(V, F, sigma)
        band = crease_band(V, F)
        rows = [("noisy input", None, None), ("Crestline (default: Auto)", crestline, "auto"),
                ("Crestline Feature-Preserving", crestline, "bilateral"),
                ("Crestline Hu et al.", crestline, "ridge"), ("Crestline plain Laplacian", crestline, "laplacian")]
        if have_ml:
            rows += [("MeshLab Taubin (30)", meshlab, "taubin"), ("MeshLab two-step", meshlab, "two-step")]
        for label, fn, arg in rows:
            t = time.perf_counter()
            X = Vn if fn is None else fn(Vn, F, arg)
            dt = time.perf_counter() - t
            e = denoise_errors(np.asarray(X, float), V, F, band, h)
            print(f"{name.split('.')[0][:14]:14} {label:28} {e['crease_deg']:10.1f} {e['flat_deg']:9.1f} "
                  f"{e['rms_h']:7.4f} {e['volume_pct']:9.2f} {dt:6.2f}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sigma", default="0.3", help="comma-separated noise levels (in h)")
    ap.add_argument("--size", type=int, default=200000)
    a = ap.parse_args(argv)
    try:
        import bpy  # noqa: F401  (before pymeshlab: both bring an Embree)
    except ImportError:
        pass
    try:
        import pymeshlab  # noqa: F401

        have_ml = True
    except ImportError:
        have_ml = False
        print("MeshLab rows skipped: pymeshlab is not installed (pip install pymeshlab)")
    for sigma in map(float, a.sigma.split(",")):
        table(sigma, have_ml)
    V, F = shapes.ellipsoid(a.size)
    Vn, h = noisy(V, F, 0.3)
    times = {"default": [], "plain Laplacian": []}  # the ellipsoid: Auto runs the filter
    E0 = np.zeros((0, 2), int)
    for _ in range(3):
        for label, method in (("default", "auto"), ("plain Laplacian", "laplacian")):
            t = time.perf_counter()
            smooth_keeping_lines(Vn, F, idx=E0, w=np.zeros((0, 2)), method=method)
            times[label].append(time.perf_counter() - t)
    med = {k: float(np.median(v)) for k, v in times.items()}
    print(f"one smoothing at {len(V)} vertices (median of 3, s): default {med['default']:.2f}, "
          f"plain Laplacian {med['plain Laplacian']:.2f}, ratio {med['default'] / med['plain Laplacian']:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
