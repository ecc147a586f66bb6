"""Crestline without Blender: the core (``crestline.core``) and the ``crestline`` command.

``pip install .`` from a checkout installs this package; ``pip install '.[cli]'`` adds what the
command needs to read meshes (trimesh) and to run batches on Dask.

* ``crestline.core``     the extension's geometry core (numpy/scipy), the same code Blender runs
* ``crestline.options``  the extraction options, their names and defaults taken from the core
* ``crestline.meshes``   OBJ / OFF / PLY / STL reading, with clear errors for bad files
* ``crestline.lines_file`` the ``<name>.lines.json`` document (and OBJ polylines), content hash
* ``crestline.batch``    many meshes: resumable, one mesh per task, serial or on Dask
* ``crestline.command``  ``crestline extract`` and ``crestline batch``
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version

from . import core
from .core import extract_feature_lines

try:
    __version__ = version("crestline")
except PackageNotFoundError:  # pragma: no cover - only when the sources are used uninstalled
    __version__ = "0+unknown"

__all__ = ["__version__", "core", "extract_feature_lines"]
