"""core must import and run without Blender."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_core_imports_without_bpy_in_a_fresh_process():
    code = (
        "import sys; sys.modules['bpy'] = None; sys.path.insert(0, sys.argv[1]);"
        "import core, pkgutil, importlib, samples.shapes as s;"
        "[importlib.import_module(m.name) for m in pkgutil.walk_packages(core.__path__, 'core.')];"
        "V, F = s.ellipsoid(2000); r = core.extract_feature_lines(V, F);"
        "assert 'bpy' not in [m for m in sys.modules if sys.modules[m] is not None];"
        "print(len(r.lines))"
    )
    out = subprocess.run([sys.executable, "-c", code, str(ROOT)], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert int(out.stdout.strip()) >= 0


def test_no_module_in_core_mentions_bpy_imports():
    for p in (ROOT / "core").rglob("*.py"):
        for line in p.read_text().splitlines():
            s = line.strip()
            assert not (s.startswith("import bpy") or s.startswith("from bpy")), f"{p}: {line}"
