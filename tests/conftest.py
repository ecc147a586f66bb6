"""Test-wide setup. Runs before any test module imports bpy.

Blender reads its user configuration from BLENDER_USER_RESOURCES; pointing it at a temporary
directory here, before ``import bpy`` happens anywhere, keeps the tests away from the user's
preferences, extensions and startup file.
"""

import os
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared"

if "bpy" in sys.modules:  # pragma: no cover - guard for the order assumption above
    raise RuntimeError("bpy was imported before tests/conftest.py could isolate its user resources")

_USER = tempfile.mkdtemp(prefix="crestline-user-")
os.environ["BLENDER_USER_RESOURCES"] = _USER
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))
