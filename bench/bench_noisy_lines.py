"""Feature lines on noisy meshes: the defaults on a noisy mesh against the defaults on the clean one.

    .venv/bin/python bench/bench_noisy_lines.py [--sigma 0.3]

Shared meshes (../shared/meshes) and analytic ones with Gaussian normal noise sigma h (seeded).
Per mesh: the clean mesh's line count; then the noisy mesh traced as it is (``denoise=False``)
and with the default (Auto: on a smoothed copy when the mesh is noisy): line count and its
ratio to the clean count, length-based precision and recall within 2 h of the clean lines,
seconds. One process; compare the rows of one run.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from core import extract_feature_lines  # noqa: E402
from core.mesh import prepare_mesh  # noqa: E402
from samples import shapes  # noqa: E402
from samples.meshfile import read_mesh  # noqa: E402
from samples.metrics import line_precision_recall, noisy  # noqa: E402

MESHES = ROOT.parent / "shared" / "meshes"
SHARED = ["libigl_fandisk.off", "c3d_rocker-arm.obj", "libigl_bunny.off", "libigl_bumpy-cube.obj",
          "libigl_decimated-max.obj", "libigl_fertility.off"]
ANALYTIC = {"ellipsoid 20k": lambda: shapes.ellipsoid(20000),
            "capped cylinder 12k": lambda: shapes.capped_cylinder(12000),
            "two bumps 20k": lambda: shapes.gaussian_bump(20000, 0.3, 0.18, 1.6, centres=((-0.7, 0), (0.7, 0))),
            "filleted box 40": lambda: shapes.filleted_box(40, radius=0.15)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sigma", type=float, default=0.3)
    a = ap.parse_args(argv)
    cases = [(n, lambda n=n: read_mesh(MESHES / n)) for n in SHARED if (MESHES / n).exists()]
    if len(cases) < len(SHARED):
        print("shared meshes skipped: ../shared/meshes is not present")
    cases += list(ANALYTIC.items())
    print(f"noisy lines  sigma = {a.sigma} h normal noise, seed 0; precision / recall within 2 h of the clean lines")
    print(f"{'mesh':22} {'clean':>5}  {'as is':>5} {'x':>5} {'P':>5} {'R':>5} {'s':>5}   "
          f"{'Auto':>5} {'x':>5} {'P':>5} {'R':>5} {'s':>5}  copy")
    for name, load in cases:
        V, F = load()
        m = prepare_mesh(V, F)
        clean = extract_feature_lines(m.V, m.F)
        Vn, h = noisy(m.V, m.F, a.sigma)
        row = f"{name[:22]:22} {len(clean.lines):>5}"
        for denoise in (False, "auto"):
            t = time.perf_counter()
            res = extract_feature_lines(Vn, m.F, denoise=denoise)
            dt = time.perf_counter() - t
            p, r = line_precision_recall(clean.lines, res.lines, h)
            ratio = len(res.lines) / max(len(clean.lines), 1)
            row += f"  {len(res.lines):>5} {ratio:>5.2f} {p:>5.2f} {r:>5.2f} {dt:>5.2f} "
        st = res.settings
        row += (f" {st['noise_typical_dihedral_deg']:.0f} -> {st['noise_smoothed_dihedral_deg']:.0f} deg "
                f"({st['noise_smoothing_method']})" if st.get("denoised") else " no")
        print(row, flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
