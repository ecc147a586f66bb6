"""The README's pictures: every link resolves to a committed picture of at most 400 KB, and the
gallery script renders (one small picture, here)."""

import bpy  # noqa: F401  (the gallery renders with Blender)

import re
import sys
from pathlib import Path

import numpy as np

from samples import shapes

ROOT = Path(__file__).resolve().parents[2]


def test_every_picture_the_readme_shows_exists_and_is_small():
    text = (ROOT / "README.md").read_text()
    links = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", text)
    assert len(links) >= 10
    for link in links:
        p = ROOT / link
        assert p.is_file(), link
        assert p.stat().st_size <= 400 * 1024, (link, p.stat().st_size)
    # every gallery block holds its picture and a caption with a measured figure
    for name, body in re.findall(r"<!-- gallery:(\w+) -->(.*?)<!-- /gallery -->", text, flags=re.S):
        assert f"docs/images/{name}.png" in body and re.search(r"\*[^*]*\d[^*]*\*", body), name


def test_the_gallery_script_renders_a_mesh(tmp_path):
    sys.path.insert(0, str(ROOT / "scripts"))
    import gallery

    V, F = shapes.gaussian_bump(800)
    mesh = tmp_path / "bump.off"
    mesh.write_text(f"OFF\n{len(V)} {len(F)} 0\n" + "".join(f"{x} {y} {z}\n" for x, y, z in V) +
                    "".join(f"3 {a} {b} {c}\n" for a, b, c in F))
    out = tmp_path / "bump.png"
    assert gallery.main(["--mesh", str(mesh), "--size", "160x120", "--out", str(out)]) == 0
    img = bpy.data.images.load(str(out))
    assert tuple(img.size) == (160, 120)
    px = np.asarray(img.pixels[:]).reshape(120, 160, 4)[:, :, :3]
    assert px.std() > 0.02  # not a blank frame: the shaded mesh and its lines are in it
