"""Fixtures for the command-line tests: a folder of generated meshes in the four formats."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))  # cli_helpers.py
from cli_helpers import write_meshes  # noqa: E402  (needs the extra: pip install -e '.[cli]')


@pytest.fixture(scope="session")
def mesh_folder(tmp_path_factory) -> Path:
    """22 generated meshes (five kinds, four formats) plus a corrupt OFF and an empty OBJ."""
    folder = tmp_path_factory.mktemp("meshes")
    write_meshes(folder, 22)
    (folder / "corrupt.off").write_text("OFF\n4 2 0\n0 0 0\n1 0 zero\n")
    (folder / "empty.obj").write_bytes(b"")
    return folder
