"""Load the checkout into a running bpy exactly as Blender loads an extension.

A temporary local repository holds a ``crestline`` symlink to the checkout; the add-on is then
enabled as ``bl_ext.<repo>.crestline``. Used by the tests and the demo. Set
BLENDER_USER_RESOURCES before importing bpy to keep the user's configuration untouched.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def enable_checkout_extension() -> str:
    """Register the checkout as an extension and enable it; returns its module name."""
    import bpy

    import addon_utils

    repo_dir = Path(tempfile.mkdtemp(prefix="crestline-repo-"))
    (repo_dir / "crestline").symlink_to(ROOT, target_is_directory=True)
    bpy.ops.preferences.extension_repo_add(
        name="crestline_dev", type="LOCAL", use_custom_directory=True, custom_directory=str(repo_dir),
    )
    repo = next(r for r in bpy.context.preferences.extensions.repos if Path(r.custom_directory) == repo_dir)
    name = f"bl_ext.{repo.module}.crestline"
    if addon_utils.enable(name, default_set=True, handle_error=None) is None:
        raise RuntimeError(f"could not enable {name}")
    return name
