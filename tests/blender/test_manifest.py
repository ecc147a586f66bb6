"""Blender's own validator accepts the manifest and rejects a bad tagline."""

import bpy  # noqa: F401  (bl_pkg needs Blender's scripts on sys.path)

import shutil
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _validate(path: Path) -> int:
    from bl_pkg import bl_extension_cli

    return bl_extension_cli.cli_extension_handler(["validate", str(path)])


def _enable_bl_pkg():
    import addon_utils

    addon_utils.enable("bl_pkg", default_set=False)


def test_manifest_fields():
    m = tomllib.loads((ROOT / "blender_manifest.toml").read_text())
    assert m["schema_version"] == "1.0.0" and m["id"] == "crestline" and m["type"] == "add-on"
    assert m["license"] == ["SPDX:GPL-3.0-or-later"] and m["blender_version_min"] == "4.2.0"
    assert len(m["tagline"]) <= 64 and m["tagline"][-1].isalnum()
    assert set(m["platforms"]) == {"windows-x64", "macos-arm64", "macos-x64", "linux-x64"}
    assert not any("numpy" in w for w in m.get("wheels", []))


def test_blender_validator_accepts_manifest():
    _enable_bl_pkg()
    assert _validate(ROOT) == 0


def test_blender_validator_rejects_tagline_ending_in_punctuation(tmp_path):
    _enable_bl_pkg()
    pkg = tmp_path / "crestline"
    pkg.mkdir()
    shutil.copy(ROOT / "__init__.py", pkg)
    text = (ROOT / "blender_manifest.toml").read_text()
    bad = []
    for line in text.splitlines():
        if line.startswith("tagline"):
            line = 'tagline = "Feature lines."'
        bad.append(line)
    (pkg / "blender_manifest.toml").write_text("\n".join(bad))
    assert _validate(pkg) != 0
    (pkg / "blender_manifest.toml").write_text(text)
    assert _validate(pkg) == 0
