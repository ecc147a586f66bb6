"""Render the README's pictures headless (Workbench) and write their captions into the README.

    .venv/bin/python scripts/gallery.py                 # every picture into docs/images/, README updated
    .venv/bin/python scripts/gallery.py --mesh FILE     # one mesh's lines, for inspection (docs/images/inspect.png)
    .venv/bin/python scripts/gallery.py --only lines_fandisk --size 320x240   # one picture, small

Meshes come from ../shared/meshes (the shared test meshes) and samples/; pictures are shaded
meshes with ridges as warm tubes and valleys as cool ones (exact creases brighter). Every
caption states a figure measured in the same run; the README's ``<!-- gallery:NAME -->`` blocks
are rewritten with the picture and its caption, so pictures and numbers never drift apart.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
os.environ.setdefault("BLENDER_USER_RESOURCES", tempfile.mkdtemp(prefix="crestline-gallery-"))
sys.path.insert(0, str(ROOT))

import bpy  # noqa: E402

import numpy as np  # noqa: E402
from mathutils import Vector  # noqa: E402

import core  # noqa: E402
from core.lines.binding import stack_lines  # noqa: E402
from core.mesh import corner_angles, face_normals_areas, prepare_mesh  # noqa: E402
from samples import shapes  # noqa: E402
from samples.meshfile import read_mesh  # noqa: E402
from samples.metrics import noisy  # noqa: E402

MESHES = ROOT.parent / "shared" / "meshes"
OUT = ROOT / "docs" / "images"
COLOURS = {("ridge", False): (0.95, 0.35, 0.08, 1), ("valley", False): (0.10, 0.45, 0.95, 1),
           ("ridge", True): (1.0, 0.75, 0.0, 1), ("valley", True): (0.0, 0.85, 0.85, 1)}
#: per model: file, camera direction, zoom
MODELS = {
    "fandisk": ("libigl_fandisk.off", (1.0, -1.3, 1.0), 1.3),
    "rocker_arm": ("c3d_rocker-arm.obj", (1.0, -0.4, 0.3), 1.2),
    "bumpy_cube": ("libigl_bumpy-cube.obj", (1.0, -0.8, 0.7), 1.2),
    "max_planck": ("libigl_decimated-max.obj", (0.0, -1.0, 0.15), 1.2),
    "bunny": ("libigl_bunny.off", (0.05, 0.0, 1.0), 1.3),
    "fertility": ("libigl_fertility.off", (0.0, -1.0, 0.2), 1.2),
}
SIZE = (800, 600)


# ---------------------------------------------------------------- scene building
def _tubes(lines, r: float, sides: int = 6):
    """One mesh of thin tubes around polylines [(points, closed)]: (V, quads) or None."""
    Vs, Fs, off = [], [], 0
    for P, closed in lines:
        P = np.asarray(P, float)
        if closed:
            P = np.vstack([P, P[:1]])
        if len(P) < 2:
            continue
        T = np.gradient(P, axis=0)
        T /= np.maximum(np.linalg.norm(T, axis=1, keepdims=True), 1e-12)
        a = np.where(np.abs(T[:, :1]) < 0.9, [[1.0, 0, 0]], [[0, 1.0, 0]])
        N1 = np.cross(T, a)
        N1 /= np.maximum(np.linalg.norm(N1, axis=1, keepdims=True), 1e-12)
        N2 = np.cross(T, N1)
        ang = np.linspace(0, 2 * np.pi, sides, endpoint=False)
        ring = P[:, None] + r * (np.cos(ang)[None, :, None] * N1[:, None] + np.sin(ang)[None, :, None] * N2[:, None])
        Vs.append(ring.reshape(-1, 3))
        i, j = np.arange(len(P) - 1)[:, None], np.arange(sides)[None]
        a0, a1 = off + i * sides + j, off + i * sides + (j + 1) % sides
        Fs.append(np.stack([a0, a1, a1 + sides, a0 + sides], -1).reshape(-1, 4))
        off += len(P) * sides
    return (np.vstack(Vs), np.vstack(Fs)) if Vs else None


def _object(name, V, F, colour=None, face_colours=None):
    me = bpy.data.meshes.new(name)
    me.from_pydata(np.asarray(V, float).tolist(), [], np.asarray(F).tolist())
    me.update()
    ob = bpy.data.objects.new(name, me)
    bpy.context.scene.collection.objects.link(ob)
    if face_colours is not None:  # per-face colours through one material per colour bin
        bins = np.clip((face_colours * 15).astype(int), 0, 15)
        for b in range(16):
            mat = bpy.data.materials.new(f"{name}{b}")
            x = b / 15  # light grey (no change) to red
            mat.diffuse_color = (0.85 + 0.1 * x, 0.85 - 0.7 * x, 0.85 - 0.75 * x, 1)
            me.materials.append(mat)
        me.polygons.foreach_set("material_index", bins.astype(np.int32))
    else:
        mat = bpy.data.materials.new(name)
        mat.diffuse_color = colour or (0.8, 0.8, 0.8, 1)
        me.materials.append(mat)
    return ob


def _lines_objects(lines, r):
    for (kind, crease), colour in COLOURS.items():
        sel = [(ln.points, ln.closed) for ln in lines
               if ln.kind == kind and bool(getattr(ln, "crease", False)) == crease]
        t = _tubes(sel, r)
        if t is not None:
            _object(f"{kind}{crease}", *t, colour=colour)


def render(path: Path, V, F, lines=(), *, view=(1, -1, 0.8), zoom=1.0, target=None, r=None, extra=(),
           face_colours=None, size=SIZE) -> Path:
    """One Workbench picture of the mesh (V, F) with feature lines (records with points, closed,
    kind, crease) and extra [(polylines, colour)]."""
    bpy.ops.wm.read_homefile(use_empty=True)
    sc = bpy.context.scene
    V = np.asarray(V, float)
    _object("mesh", V, F, face_colours=face_colours)
    ext = V.max(0) - V.min(0)
    scale = float(np.max(ext))
    r = r or scale * 0.0035
    _lines_objects(lines, r)
    for polylines, colour, *rel in extra:  # (polylines, colour[, tube radius relative to the lines'])
        t = _tubes(polylines, r * (rel[0] if rel else 1.3), sides=4 if rel else 6)
        if t is not None:
            _object("extra", *t, colour=colour)
    c = 0.5 * (V.max(0) + V.min(0)) if target is None else np.asarray(target, float)
    cam_data = bpy.data.cameras.new("cam")
    cam = bpy.data.objects.new("cam", cam_data)
    sc.collection.objects.link(cam)
    d = np.asarray(view, float)
    d /= np.linalg.norm(d)
    cam_data.lens = 50
    cam_data.clip_start, cam_data.clip_end = scale * 1e-3, scale * 100
    # far enough that the bounding sphere fits the narrower field of view
    radius = 0.5 * float(np.linalg.norm(ext)) if target is None else scale * 0.5
    fov = 2 * np.arctan(36 / 2 / 50) * min(1.0, size[1] / size[0])
    cam.location = Vector(c + d * radius / np.sin(fov / 2) * 1.05 / zoom)
    cam.rotation_euler = (Vector(c) - cam.location).to_track_quat("-Z", "Y").to_euler()
    sc.camera = cam
    sc.world = bpy.data.worlds.new("white")
    sc.world.color = (1.0, 1.0, 1.0)
    sc.render.engine = "BLENDER_WORKBENCH"
    sc.display.shading.light = "STUDIO"
    sc.display.shading.color_type = "MATERIAL"
    sc.render.resolution_x, sc.render.resolution_y = size
    sc.render.resolution_percentage = 100
    sc.render.image_settings.file_format = "PNG"
    sc.render.image_settings.compression = 100
    sc.render.filepath = str(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    bpy.ops.render.render(write_still=True)
    return path


def stitch(paths: list[Path], out: Path) -> Path:
    """Put pictures side by side into one PNG (through Blender's image API)."""
    imgs = [bpy.data.images.load(str(p)) for p in paths]
    w, h = imgs[0].size
    px = [np.asarray(im.pixels[:], np.float32).reshape(h, w, 4) for im in imgs]
    row = np.concatenate(px, axis=1)
    big = bpy.data.images.new("strip", row.shape[1], h, alpha=False)
    big.pixels.foreach_set(row.ravel())
    big.filepath_raw = str(out)
    big.file_format = "PNG"
    big.save()
    for p in paths:
        p.unlink()
    return out


# ---------------------------------------------------------------- the pictures
def _mesh(name):
    V, faces = read_mesh(MESHES / name)
    m = prepare_mesh(V, faces)
    return m.V, m.F, faces, m.h


def lines_picture(key: str, size=SIZE) -> str:
    file, view, zoom = MODELS[key]
    V, F, faces, h = _mesh(file)
    t = time.perf_counter()
    res = core.extract_feature_lines(V, faces)
    dt = time.perf_counter() - t
    render(OUT / f"lines_{key}.png", V, F, res.lines, view=view, zoom=zoom, size=size)
    nc = sum(ln.crease for ln in res.lines)
    return (f"{file}: {len(V)} vertices, {res.count('ridge')} ridges and {res.count('valley')} valleys"
            f"{f' ({nc} exact creases)' if nc else ''}, default options, {dt:.2f} s")


def _longest_crease(res):
    cands = [i for i, ln in enumerate(res.lines) if ln.crease]
    return max(cands or range(len(res.lines)), key=lambda i: res.lines[i].length)


def main_job_strip(size=(400, 330)) -> str:
    V, F, faces, h = _mesh("libigl_fandisk.off")
    res = core.extract_feature_lines(V, faces)
    P, E, t, cur = stack_lines(res.lines)
    i = _longest_crease(res)
    ln = res.lines[i]
    N, A = face_normals_areas(V, F)
    vn = np.zeros_like(V)
    np.add.at(vn, F.ravel(), np.repeat(N * A[:, None], 3, 0))
    nrm = ((1 - ln.t)[:, None] * vn[ln.edges[:, 0]] + ln.t[:, None] * vn[ln.edges[:, 1]]).mean(0)
    nrm /= np.linalg.norm(nrm)
    pos = P.copy()
    pos[cur == i] += 5 * h * nrm
    closed = np.array([x.closed for x in res.lines])
    r = core.deform_to_curves(V, F, position=pos, rest=P, edges=E, t=t, curve_of_point=cur, method="arap",
                              closed=closed)
    others = [x for k, x in enumerate(res.lines) if k != i]
    view = (1.0, -1.3, 1.0)
    pink = (1.0, 0.1, 0.6, 1)
    a = render(OUT / "_s1.png", V, F, others, extra=[([(ln.points, ln.closed)], pink)], view=view, size=size, zoom=1.3)
    b = render(OUT / "_s2.png", V, F, others, extra=[([(pos[cur == i], ln.closed)], pink)], view=view, size=size,
               zoom=1.3)
    moved = [type(x)(**{**x.__dict__, "points": (1 - x.t)[:, None] * r.X[x.edges[:, 0]] + x.t[:, None] *
                        r.X[x.edges[:, 1]]}) for x in res.lines]
    c = render(OUT / "_s3.png", r.X, F, moved, view=view, size=size, zoom=1.3)
    dist = np.abs(corner_angles(r.X, F) - corner_angles(V, F)).max(axis=1)
    d = render(OUT / "_s4.png", r.X, F, [], view=view, size=size, face_colours=np.clip(dist / 30.0, 0, 1), zoom=1.3)
    stitch([a, b, c, d], OUT / "main_job.png")
    q = r.quality
    return (f"fandisk: the longest crease line (pink) moved 5 h along its normal, ARAP: {q['foldovers']} "
            f"fold-overs, largest move {q['max_move_h']:.1f} h, handle error {r.handle_error / r.h:.4f} h; last "
            f"panel: largest corner-angle change per face (grey 0°, red 30°+), {r.seconds:.2f} s")


def smoothing_strip(size=(400, 330)) -> str:
    from samples.metrics import crease_band, denoise_errors

    V, F, faces, h = _mesh("libigl_fandisk.off")
    Vn, h = noisy(V, F, 0.3)
    res = core.extract_feature_lines(Vn, F)
    _, E, t, cur = stack_lines(res.lines)
    w = np.stack([1 - t, t], 1)
    X = core.smooth_keeping_lines(Vn, F, idx=E, w=w, point_line=cur).X
    L = core.smooth_keeping_lines(Vn, F, idx=E, w=w, point_line=cur, method="laplacian").X
    band = crease_band(V, F)
    e, el = denoise_errors(X, V, F, band, h), denoise_errors(L, V, F, band, h)
    view = (1.0, -1.3, 1.0)
    paths = [render(OUT / f"_m{k}.png", Y, F, view=view, size=size, zoom=1.3) for k, Y in enumerate((Vn, X, L))]
    stitch(paths, OUT / "smoothing.png")
    return (f"noisy fandisk (σ = 0.3 h) / Crestline's default / plain Laplacian: normal error at the creases "
            f"{e['crease_deg']:.1f}° against {el['crease_deg']:.1f}°, elsewhere {e['flat_deg']:.1f}° against "
            f"{el['flat_deg']:.1f}°, RMS {e['rms_h']:.3f} h against {el['rms_h']:.3f} h")


def scan_smoothing_strip(size=(260, 230)) -> str:
    """The shared bunny clean and with 0.3 h noise, each smoothed by the default (Auto: the
    plain Laplacian with cross-validated solves) and by the Plain Laplacian method (10 solves)."""
    from samples.metrics import crease_band, denoise_errors

    V, F, faces, h = _mesh("libigl_bunny.off")
    up = np.array([[1.0, 0, 0], [0, 0, -1], [0, 1, 0]])  # the bunny's +y up as +z
    band = crease_band(V, F)
    E0, w0 = np.zeros((0, 2), np.int64), np.zeros((0, 2))
    paths, figures = [], []
    for sigma in (0.0, 0.3):
        Vn, h = noisy(V, F, sigma) if sigma else (V, h)
        auto = core.smooth_keeping_lines(Vn, F, idx=E0, w=w0)
        plain = core.smooth_keeping_lines(Vn, F, idx=E0, w=w0, method="laplacian")
        e, ep = (denoise_errors(r.X, V, F, band, h)["rms_h"] for r in (auto, plain))
        figures.append((auto.iterations, e, ep))
        for Y in (Vn, auto.X, plain.X):
            paths.append(render(OUT / f"_b{len(paths)}.png", Y @ up.T, F, view=(0.2, -1, 0.3), size=size, zoom=1.4))
    stitch(paths, OUT / "scan_smoothing.png")
    (k0, a0, p0), (k3, a3, p3) = figures
    return (f"shared bunny, clean / Auto / Plain Laplacian, then with σ = 0.3 h noise / Auto / Plain Laplacian: "
            f"Auto's cross-validation takes {k0} solve on the clean mesh (RMS {a0:.3f} h from it, against "
            f"{p0:.3f} h for the fixed 10) and {k3} on the noisy one (RMS {a3:.3f} h against {p3:.3f} h)")


def noisy_lines_strip(size=(400, 330)) -> str:
    """Noisy fandisk and bumpy cube: lines traced as the mesh is, and with the default (Auto:
    on a smoothed copy, bound to the noisy mesh)."""
    from samples.metrics import line_precision_recall

    paths, figures = [], []
    cases = (("libigl_fandisk.off", (1.0, -1.3, 1.0), 1.3), ("libigl_bumpy-cube.obj", (1, -1, 0.8), 1.2))
    for name, view, zoom in cases:
        V, F, faces, h = _mesh(name)
        Vn, h = noisy(V, F, 0.3)
        clean = core.extract_feature_lines(V, F)
        for denoise in (False, "auto"):
            res = core.extract_feature_lines(Vn, F, denoise=denoise)
            p, r = line_precision_recall(clean.lines, res.lines, h)
            figures.append(f"{len(res.lines)} lines, precision {p:.2f}")
            paths.append(render(OUT / f"_n{len(paths)}.png", Vn, F, res.lines, view=view, zoom=zoom, size=size))
    stitch(paths, OUT / "noisy_lines.png")
    return (f"noisy fandisk and bumpy cube (σ = 0.3 h), lines traced as the mesh is / with the default "
            f"(on a smoothed copy): fandisk {figures[0]} / {figures[1]}, bumpy cube {figures[2]} / {figures[3]} "
            "(precision: length within 2 h of the clean mesh's lines)")


def edits_strip(size=(330, 280)) -> str:
    V, F = shapes.gaussian_bump(8000, 0.3, 0.18, 1.6, centres=((-0.7, 0), (0.7, 0)))
    res = core.extract_feature_lines(V, F)
    tri, _ = core.segment_by_lines(V, F, res.lines)
    valleys = [ln for ln in res.lines if ln.kind == "valley"]
    left = min(valleys, key=lambda ln: ln.points[:, 0].mean())
    sharp = core.edit_feature(V, F, left.points, "valley", "sharpen", s=3.0)
    erase = core.edit_feature(V, F, left.points, "valley", "erase")
    top = int(np.argmax(V[:, 2] * (V[:, 0] > 0)))
    region = int(tri[np.flatnonzero((F == top).any(axis=1))[0]])
    inv = core.edit_region(V, F, tri, region, "invert")
    P, E, t, cur = stack_lines(res.lines)  # pull the two bumps' lines apart, then restore the curvature
    pos = P.copy()
    pos[:, 0] += np.sign(P[:, 0]) * 0.15
    pulled = core.deform_to_curves(V, F, position=pos, rest=P, edges=E, t=t, curve_of_point=cur, method="arap",
                                   iterations=50)
    restored = core.restore_curvature(pulled.X, F, V, line_edges=E, line_t=t)
    k1, k2 = core.target_curvatures(V, F)

    def flat_dev(Y):  # curvature change on the flat strip between the bumps
        j1, j2 = core.target_curvatures(Y, F)
        strip = (np.abs(V[:, 0]) < 0.15) & (np.abs(V[:, 1]) < 0.6)
        return float(np.abs(np.r_[j1 - k1, j2 - k2][np.r_[strip, strip]]).mean())

    view = (0.0, -1.0, 0.75)
    paths = [render(OUT / f"_e{k}.png", Y, F, res.lines if k == 0 else [], view=view, size=size, zoom=1.3)
             for k, Y in enumerate((V, sharp.X, erase.X, inv.X, pulled.X, restored.X))]
    stitch(paths, OUT / "edits.png")
    return (f"two bumps with their lines / left valley sharpened ×3 ({sharp.iterations} iterations) / left valley "
            f"erased ({erase.iterations}) / right bump's region inverted ({inv.iterations}) / lines pulled apart "
            f"(ARAP) / curvature restored ({restored.iterations}): mean curvature change between the bumps "
            f"{flat_dev(pulled.X):.3f} -> {flat_dev(restored.X):.3f}; fold-overs {sharp.foldovers}, {erase.foldovers},"
            f" {inv.foldovers}, {pulled.quality['foldovers']}, {restored.foldovers}")


def crease_closeup(size=(700, 525)) -> str:
    V, F, faces, h = _mesh("libigl_fandisk.off")
    res = core.extract_feature_lines(V, faces)
    ln = res.lines[_longest_crease(res)]
    k = len(ln.points) // 2
    c = ln.points[k]
    # look down the crease's bisector, tilted along it, with the mesh edges nearby drawn thin and dark
    N, A = face_normals_areas(V, F)
    near_faces = np.linalg.norm(V[F].mean(axis=1) - c, axis=1) < 7 * h
    along = ln.points[min(k + 1, len(ln.points) - 1)] - ln.points[max(k - 1, 0)]
    bis = (N[near_faces] * A[near_faces, None]).sum(0)
    view = bis / np.linalg.norm(bis) + 0.5 * along / np.linalg.norm(along)
    E = np.unique(np.sort(np.concatenate([F[near_faces][:, [0, 1]], F[near_faces][:, [1, 2]],
                                          F[near_faces][:, [2, 0]]]), axis=1), axis=0)
    wire = [([(V[e], False) for e in E], (0.25, 0.25, 0.25, 1), 0.3)]
    render(OUT / "crease_closeup.png", V, F, res.lines, view=tuple(view), target=c, zoom=6.0, r=h * 0.07,
           extra=wire, size=size)
    on = np.abs(ln.points - V[np.where(ln.t == 0, ln.edges[:, 0], ln.edges[:, 1])]).max()
    return f"close-up of a fandisk crease: its points sit on the mesh vertices (largest distance {on:.1e})"


PICTURES = {**{f"lines_{k}": (lambda k=k, **kw: lines_picture(k, **kw)) for k in MODELS},
            "main_job": main_job_strip, "noisy_lines": noisy_lines_strip, "smoothing": smoothing_strip,
            "scan_smoothing": scan_smoothing_strip,
            "edits": edits_strip,
            "crease_closeup": crease_closeup}


def update_readme(captions: dict[str, str]) -> None:
    """Rewrite the README's gallery blocks with each picture and its caption."""
    readme = ROOT / "README.md"
    text = readme.read_text()
    for name, cap in captions.items():
        block = f"<!-- gallery:{name} -->\n![{name}](docs/images/{name}.png)\n*{cap}*\n<!-- /gallery -->"
        text = re.sub(rf"<!-- gallery:{name} -->.*?<!-- /gallery -->", lambda _m, b=block: b, text, flags=re.S)
    readme.write_text(text)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--mesh", help="render this mesh file's feature lines (to --out, default docs/images/inspect.png)")
    ap.add_argument("--out", help="with --mesh: the picture's path")
    ap.add_argument("--only", help="comma-separated picture names (default: all)")
    ap.add_argument("--size", help="WxH of single pictures, e.g. 320x240")
    ap.add_argument("--no-readme", action="store_true", help="do not rewrite the README's captions")
    a = ap.parse_args(argv)
    kw = {"size": tuple(map(int, a.size.split("x")))} if a.size else {}
    if a.mesh:
        V, faces = read_mesh(a.mesh)
        m = prepare_mesh(V, faces)
        res = core.extract_feature_lines(V, faces)
        out = render(Path(a.out) if a.out else OUT / "inspect.png", m.V, m.F, res.lines, **kw)
        print(f"{out}: {len(res.lines)} lines ({res.count('ridge')} ridges, {res.count('valley')} valleys)")
        return 0
    if not MESHES.is_dir():
        raise SystemExit("the gallery renders the shared meshes: ../shared/meshes is not present")
    names = a.only.split(",") if a.only else list(PICTURES)
    captions = {}
    for name in names:
        t = time.perf_counter()
        captions[name] = PICTURES[name](**kw) if name.startswith("lines_") or name == "crease_closeup" else \
            PICTURES[name]()
        path = OUT / f"{name}.png"
        print(f"{path.relative_to(ROOT)} ({path.stat().st_size // 1024} KB, {time.perf_counter() - t:.1f} s): "
              f"{captions[name]}")
    if not a.no_readme:
        update_readme(captions)
    return 0


if __name__ == "__main__":
    sys.exit(main())
