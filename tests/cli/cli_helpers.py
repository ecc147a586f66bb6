"""Helpers for the command-line tests: generated meshes in the four formats, the command."""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh

from samples import shapes

#: (name, generator): five kinds of surface, each in several sizes and shapes
KINDS = {
    "ellipsoid": lambda n, s: shapes.ellipsoid(n, 1.0, 0.6 + 0.05 * s, 0.4 + 0.03 * s, seed=s),
    "torus": lambda n, s: shapes.torus(n, 1.0, 0.3 + 0.04 * s, seed=s),
    "bump": lambda n, s: shapes.gaussian_bump(n, 0.25 + 0.05 * s, seed=s),
    "cylinder": lambda n, s: shapes.capped_cylinder(n, seed=s),
    "box": lambda n, s: shapes.rounded_box(n, 5.0 + s, seed=s),
}
FORMATS = (".off", ".obj", ".ply", ".stl")


def crestline_command() -> list[str]:
    """The installed ``crestline`` command of this interpreter's environment."""
    exe = Path(sys.executable).with_name("crestline")
    if not exe.exists():
        found = shutil.which("crestline")
        if found is None:
            pytest.fail("the crestline command is not installed: pip install -e '.[cli]'")
        exe = Path(found)
    return [str(exe)]


def write_meshes(folder: Path, count: int, n: int = 2500) -> list[Path]:
    """``count`` generated meshes, kinds and formats in turn, sizes n .. 2n."""
    folder.mkdir(parents=True, exist_ok=True)
    names = list(KINDS)
    paths = []
    for i in range(count):
        kind = names[i % len(names)]
        V, F = KINDS[kind](n + (i * n) // count, i // len(names))
        p = folder / f"{kind}_{i:02d}{FORMATS[i % len(FORMATS)]}"
        trimesh.Trimesh(np.asarray(V), np.asarray(F), process=False).export(p)
        paths.append(p)
    return paths
