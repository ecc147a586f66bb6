"""Build one extension zip per platform and per Blender Python with Blender's own builder.

    python scripts/build.py                      # all platforms, cp311 + cp313; updates the manifest
    python scripts/build.py --platforms linux-x64 --out /tmp/x   # one platform, manifest untouched
    python scripts/build.py --pythons 3.11       # only the zips for Blender 4.2 - 5.0

Blender 4.2 - 5.0 run Python 3.11, Blender 5.1 and newer Python 3.13. Each zip holds only the
wheels of its Python and declares the Blender versions that run it (``BLENDERS``), so no
Blender is offered a wheel it cannot load (4.2.0's installer ignores wheel Python tags).

Wheels of the runtime dependencies (``RUNTIME`` below, pinned as in requirements.txt) are
downloaded with pip into the git-ignored ``wheels/``; numpy is never bundled (Blender ships it).
The package is staged into ``build/stage/crestline`` with only the extension's own files and
the platform's wheels, then built with ``extension build --split-platforms`` through
``bl_pkg.bl_extension_cli.cli_extension_handler``.
"""

from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGE_FILES = ["__init__.py", "blender_manifest.toml", "core", "operators", "panels"]
RUNTIME = ["scipy", "cholespy"]
PYTHONS = ["3.11", "3.13"]
#: Blender versions per Python: (blender_version_min, blender_version_max (exclusive) or None)
BLENDERS = {"3.11": ("4.2.0", "5.1.0"), "3.13": ("5.1.0", None)}
#: pip --platform tags per Blender platform (the lowest OS each wheel set supports)
PLATFORM_TAGS = {
    "linux-x64": ["manylinux_2_28_x86_64", "manylinux_2_17_x86_64", "manylinux2014_x86_64"],
    "windows-x64": ["win_amd64"],
    "macos-arm64": ["macosx_12_0_arm64"],  # scipy's arm64 wheels need macOS 12
    "macos-x64": ["macosx_11_0_x86_64"],
}


def pinned(name: str) -> str:
    for line in (ROOT / "requirements.txt").read_text().splitlines():
        if re.match(rf"^{re.escape(name)}==", line.strip()):
            return line.strip()
    raise SystemExit(f"{name} is not pinned in requirements.txt")


def download_wheels(platforms: list[str], wheels_dir: Path, pythons: list[str]) -> list[Path]:
    wheels_dir.mkdir(exist_ok=True)
    got: list[Path] = []
    for plat in platforms:
        for py in pythons:
            for req in map(pinned, RUNTIME):
                tmp = wheels_dir / f".dl-{plat}-{py}"
                shutil.rmtree(tmp, ignore_errors=True)
                cmd = [sys.executable, "-m", "pip", "download", "--quiet", "--no-deps", "--only-binary=:all:",
                       "--python-version", py, "--implementation", "cp", "-d", str(tmp), req]
                for tag in PLATFORM_TAGS[plat]:
                    cmd += ["--platform", tag]
                subprocess.run(cmd, check=True)
                for w in tmp.glob("*.whl"):
                    dst = wheels_dir / w.name
                    shutil.move(str(w), dst)
                    got.append(dst)
                shutil.rmtree(tmp, ignore_errors=True)
    return sorted(set(got))


def manifest_with(text: str, wheels: list[str], platforms: list[str] | None = None,
                  blenders: tuple[str, str | None] | None = None) -> str:
    block = "wheels = [\n" + "".join(f'  "{w}",\n' for w in wheels) + "]"
    text = re.sub(r"(?ms)^wheels = \[.*?^\]", block, text)
    if platforms is not None:
        text = re.sub(r"(?m)^platforms = .*$", "platforms = [" + ", ".join(f'"{p}"' for p in platforms) + "]",
                      text)
    if blenders is not None:
        lo, hi = blenders
        text = re.sub(r"(?m)^blender_version_max = .*\n", "", text)
        text = re.sub(r"(?m)^blender_version_min = .*$", f'blender_version_min = "{lo}"' +
                      (f'\nblender_version_max = "{hi}"' if hi else ""), text)
    return text


def _wheel_python(name: str) -> str:
    """'3.11' or '3.13' from a wheel's Python tag (cp311, cp312-abi3 counts as 3.13's)."""
    tag = name.split("-")[2]
    return "3.11" if tag == "cp311" else "3.13"


def _stage(wheels: list[Path], rel: list[str], manifest: str, platforms: list[str], py: str) -> Path:
    stage = ROOT / "build" / f"stage-py{py.replace('.', '')}" / "crestline"
    shutil.rmtree(stage, ignore_errors=True)
    stage.mkdir(parents=True)
    for name in PACKAGE_FILES:
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, stage / name, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
        else:
            shutil.copy2(src, stage / name)
    (stage / "wheels").mkdir()
    mine = [(w, r) for w, r in zip(wheels, rel, strict=True) if _wheel_python(w.name) == py]
    for w, _ in mine:
        shutil.copy2(w, stage / "wheels" / w.name)
    (stage / "blender_manifest.toml").write_text(
        manifest_with(manifest, [r for _, r in mine], platforms, BLENDERS[py]))
    return stage


def build(platforms: list[str], out: Path, *, update_manifest: bool, pythons: list[str] = PYTHONS) -> list[Path]:
    wheels = download_wheels(platforms, ROOT / "wheels", pythons)
    rel = [f"./wheels/{w.name}" for w in wheels]
    manifest = (ROOT / "blender_manifest.toml").read_text()
    if update_manifest:
        (ROOT / "blender_manifest.toml").write_text(manifest_with(manifest, rel))
    out.mkdir(parents=True, exist_ok=True)
    import bpy  # noqa: F401  (puts Blender's scripts on sys.path)

    import addon_utils

    addon_utils.enable("bl_pkg", default_set=False)
    from bl_pkg import bl_extension_cli

    version = tomllib.loads(manifest)["version"]
    for old in out.glob(f"crestline-{version}-*.zip"):
        old.unlink()
    for py in pythons:  # one set of zips per Blender Python, named after it
        stage = _stage(wheels, rel, manifest, platforms, py)
        tmp = out / f".py{py.replace('.', '')}"
        shutil.rmtree(tmp, ignore_errors=True)
        tmp.mkdir(parents=True)
        rc = bl_extension_cli.cli_extension_handler(
            ["build", "--source-dir", str(stage), "--output-dir", str(tmp), "--split-platforms"])
        if rc != 0:
            raise SystemExit(f"extension build failed ({rc})")
        for z in tmp.glob(f"crestline-{version}-*.zip"):
            z.rename(out / f"{z.stem}-py{py.replace('.', '')}.zip")
        shutil.rmtree(tmp, ignore_errors=True)
    return sorted(out.glob(f"crestline-{version}-*.zip"))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--platforms", default=",".join(PLATFORM_TAGS), help="comma-separated Blender platforms")
    ap.add_argument("--out", default=str(ROOT / "dist"))
    ap.add_argument("--pythons", default=",".join(PYTHONS), help="Blender Pythons to build for (3.11, 3.13)")
    a = ap.parse_args(argv)
    platforms = [p for p in a.platforms.split(",") if p]
    unknown = set(platforms) - set(PLATFORM_TAGS)
    if unknown:
        raise SystemExit(f"unknown platforms {sorted(unknown)}; choose from {list(PLATFORM_TAGS)}")
    pythons = [p for p in a.pythons.split(",") if p]
    if set(pythons) - set(PYTHONS):
        raise SystemExit(f"unknown Pythons {sorted(set(pythons) - set(PYTHONS))}; choose from {PYTHONS}")
    zips = build(platforms, Path(a.out), update_manifest=set(platforms) == set(PLATFORM_TAGS) and
                 set(pythons) == set(PYTHONS), pythons=pythons)
    for z in zips:
        print(f"{z.stat().st_size / 2**20:8.1f} MiB  {z}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
