import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))  # analytic.py

import pytest  # noqa: E402

SHARED_MESHES = Path(__file__).resolve().parents[3] / "shared" / "meshes"


@pytest.fixture
def shared_meshes() -> Path:
    """../shared/meshes; the test is skipped only when that folder is absent."""
    if not SHARED_MESHES.is_dir():
        pytest.skip("../shared/meshes is not present")
    return SHARED_MESHES
