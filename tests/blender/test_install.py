"""Build the linux-x64 zip, install it as a user would, and use it from a fresh process."""

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

INSTALL = r"""
import json, sys
import bpy
r = bpy.ops.extensions.package_install_files(filepath=sys.argv[1], repo="user_default",
                                             enable_on_install=True)
bpy.ops.mesh.primitive_uv_sphere_add(segments=48, ring_count=24)
bpy.ops.transform.resize(value=(1.0, 0.7, 0.5))
bpy.ops.object.transform_apply(scale=True)
res = bpy.ops.mesh.crestline_extract()
ob = bpy.context.active_object
fo = next(o for o in bpy.data.objects if o.get("crestline_features"))
import numpy as np
P = np.empty(len(fo.data.points) * 3, np.float32)
fo.data.attributes["position"].data.foreach_get("vector", P)
P = P.reshape(-1, 3)
P[: len(P) // 2, 2] += 0.02
fo.data.attributes["position"].data.foreach_set("vector", P.ravel())
bpy.context.view_layer.objects.active = ob
dres = bpy.ops.mesh.crestline_deform()
print("RESULT", json.dumps({"install": sorted(r), "extract": sorted(res), "deform": sorted(dres),
      "addons": [a.module for a in bpy.context.preferences.addons]}))
"""

FRESH = r"""
import json
import bpy
import addon_utils
mod = addon_utils.enable("bl_ext.user_default.crestline", default_set=True, handle_error=None)
bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=4)
res = bpy.ops.mesh.crestline_extract()
import scipy, scipy.sparse.linalg, cholespy
print("RESULT", json.dumps({"enabled": mod is not None, "extract": sorted(res), "scipy": scipy.__file__,
      "version": scipy.__version__, "cholespy": cholespy.__file__}))
"""


def _run(code: str, user: str, *args: str) -> dict:
    env = dict(os.environ, BLENDER_USER_RESOURCES=user)
    out = subprocess.run([sys.executable, "-c", code, *args], env=env, capture_output=True, text=True,
                         timeout=600)
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
    line = next(ln for ln in out.stdout.splitlines() if ln.startswith("RESULT "))
    return dict(json.loads(line[len("RESULT "):]), output=out.stdout + out.stderr)


REFUSE = r"""
import json, sys
import bpy
try:
    r = sorted(bpy.ops.extensions.package_install_files(filepath=sys.argv[1], repo="user_default",
                                                        enable_on_install=True))
    err = ""
except RuntimeError as ex:
    r, err = ["CANCELLED"], str(ex)
import os
repo = os.path.join(bpy.utils.user_resource("EXTENSIONS"), "user_default")
print("RESULT", json.dumps({"install": r, "error": err, "installed": os.path.isdir(os.path.join(repo, "crestline")),
      "addons": [a.module for a in bpy.context.preferences.addons]}))
"""


@pytest.mark.slow
def test_built_zip_installs_and_runs_with_its_bundled_scipy(tmp_path):
    dist = tmp_path / "dist"
    subprocess.run([sys.executable, str(ROOT / "scripts" / "build.py"), "--platforms", "linux-x64",
                    "--out", str(dist)], check=True, timeout=900)
    mine = f"py{sys.version_info[0]}{sys.version_info[1]}"
    zips = {z.stem.rsplit("-", 1)[1]: z for z in dist.glob("crestline-*-linux_x64-py*.zip")}
    assert set(zips) == {"py311", "py313"}, sorted(zips)
    other = next(k for k in zips if k != mine)
    # the other Python's zip declares other Blender versions: refused cleanly, nothing enabled
    refused = _run(REFUSE, tempfile.mkdtemp(prefix="crestline-refuse-"), str(zips[other]))
    assert not refused["installed"] and "bl_ext.user_default.crestline" not in refused["addons"], refused
    assert "This Blender version" in refused["output"] and "Traceback" not in refused["output"], refused["output"]
    user = tempfile.mkdtemp(prefix="crestline-install-")
    r = _run(INSTALL, user, str(zips[mine]))
    assert r["install"] == ["FINISHED"] and r["extract"] == ["FINISHED"] and r["deform"] == ["FINISHED"]
    assert "bl_ext.user_default.crestline" in r["addons"]
    f = _run(FRESH, user)
    assert f["enabled"] and f["extract"] == ["FINISHED"]
    site = Path(user) / "extensions" / ".local" / "lib" / f"python{sys.version_info[0]}.{sys.version_info[1]}"
    assert Path(f["scipy"]).is_relative_to(site), f["scipy"]
    assert Path(f["cholespy"]).is_relative_to(site), f["cholespy"]
    assert f["version"] == "1.15.3"
