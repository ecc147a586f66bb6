"""``crestline extract`` (no Blender) and the Extract operator give the same lines on a shared mesh."""

import bpy

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from helpers import curve_attr, mesh_object

from crestline import options
from samples.meshfile import read_mesh

SHARED = Path(__file__).resolve().parents[3] / "shared" / "meshes"
CRESTLINE = [str(Path(sys.executable).with_name("crestline"))]


def test_operator_and_command_share_their_options():
    props = bpy.ops.mesh.crestline_extract.get_rna_type().properties
    for name, default in options.defaults().items():
        got = props[name].default
        assert (got == pytest.approx(default)) if isinstance(default, float) else got == default, name
    assert set(options.OPTION_NAMES) <= set(props.keys())


def operator_lines(fo) -> list[dict]:
    cv = fo.data
    offs = np.empty(len(cv.curves) + 1, np.int32)
    cv.curve_offset_data.foreach_get("value", offs)
    P, ab, t = curve_attr(cv, "position", 3), curve_attr(cv, "crest_edge", 2, np.int32), curve_attr(cv, "crest_t")
    kind = curve_attr(cv, "crest_kind", dtype=np.int8)
    closed, crease = curve_attr(cv, "cyclic", dtype=bool), curve_attr(cv, "crest_crease", dtype=bool)
    kinds = ("ridge", "valley", "max_hyperbolic", "min_hyperbolic")
    return [dict(kind=kinds[kind[c]], closed=bool(closed[c]), crease=bool(crease[c]), points=P[a:b], edges=ab[a:b],
                 t=t[a:b]) for c, (a, b) in enumerate(zip(offs[:-1], offs[1:], strict=True))]


@pytest.mark.parametrize("name, args", [
    ("libigl_fandisk.off", {}),  # a CAD part: Auto picks exact creases
    ("libigl_fertility.off", {"mode": "both", "min_length": 6.0}),  # organic, other options
])
def test_command_gives_the_operators_lines(tmp_path, name, args):
    path = SHARED / name
    if not path.is_file():
        pytest.skip("../shared/meshes is not present")
    V, faces = read_mesh(path)
    ob = mesh_object("Part", V, np.asarray(faces))
    bpy.ops.mesh.crestline_extract(**args)
    ours = operator_lines(bpy.data.objects["Part Features"])
    flags = [f"--{k.replace('_', '-')}={v}" for k, v in args.items()]
    r = subprocess.run(CRESTLINE + ["extract", str(path), "--out", str(tmp_path), *flags], capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    doc = json.loads((tmp_path / f"{path.stem}.lines.json").read_text())
    assert len(ob.data.vertices) == doc["mesh"]["vertices"]
    theirs = doc["lines"]
    assert len(ours) == len(theirs) > 10
    h = doc["h"]
    for a, b in zip(ours, theirs, strict=True):
        assert (a["kind"], a["closed"], a["crease"]) == (b["kind"], b["closed"], b["crease"])
        assert np.array_equal(a["edges"], b["edges"])
        # Blender stores positions in float32, the command reads the file's float64: the same
        # edges, the zero crossings on them moved by that rounding (which third derivatives amplify)
        assert np.abs(a["t"] - np.asarray(b["t"])).max() < 1e-3
        assert np.abs(a["points"] - np.asarray(b["points"])).max() < 1e-3 * h
