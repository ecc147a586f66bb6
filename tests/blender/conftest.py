"""Headless Blender fixtures: the add-on is loaded as Blender loads an extension
(scripts/devext.py: a temporary local repository with a ``crestline`` symlink to the checkout)."""

import bpy  # after tests/conftest.py set BLENDER_USER_RESOURCES

import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(Path(__file__).parent))  # helpers.py
sys.path.insert(0, str(ROOT / "scripts"))  # devext.py

from devext import enable_checkout_extension  # noqa: E402


@pytest.fixture(scope="session")
def addon():
    """The enabled add-on's module name (enabled once per session)."""
    assert bpy.utils.resource_path("USER").startswith(os.environ["BLENDER_USER_RESOURCES"])
    yield enable_checkout_extension()


@pytest.fixture(autouse=True)
def clean_file(addon):
    bpy.ops.wm.read_homefile(use_empty=True)
    yield
