"""``crestline extract`` and ``crestline batch --serial``: same lines as the core, clear errors."""

from __future__ import annotations

import csv
import inspect
import json
import subprocess

import numpy as np
import pytest
from cli_helpers import crestline_command, write_meshes

from core import extract_feature_lines
from crestline import lines_file, options
from crestline.meshes import MeshFileError, load_mesh


def run(*args, cwd=None) -> subprocess.CompletedProcess:
    return subprocess.run(crestline_command() + [str(a) for a in args], capture_output=True, text=True, cwd=cwd,
                          timeout=300)


def records(V, F, **kw) -> list[dict]:
    return [lines_file.line_record(ln) for ln in extract_feature_lines(V, F, **kw).lines]


def test_defaults_are_the_cores():
    sig = inspect.signature(extract_feature_lines).parameters
    d = options.defaults()
    assert set(d) == set(options.OPTION_NAMES)
    for name, value in d.items():
        want = sig[name].default
        assert (options.CREASE_CHOICES[value] if name in ("creases", "denoise") else value) == want


def test_extract_writes_the_cores_lines(tmp_path):
    meshes = write_meshes(tmp_path / "in", 5)  # one of each kind, OFF / OBJ / PLY / STL
    out = tmp_path / "out"
    r = run("extract", *meshes, "--out", out, "--format", "obj")
    assert r.returncode == 0, r.stderr
    for p in meshes:
        doc = json.loads((out / f"{p.stem}.lines.json").read_text())
        V, F = load_mesh(p)
        assert doc["format"] == lines_file.FORMAT
        assert doc["mesh"]["vertices"] == len(V) and doc["mesh"]["faces"] == len(F)
        assert doc["options"] == options.defaults()
        assert doc["lines"] == records(V, F), p.name  # bit for bit: floats are written with repr
        assert f"{p.name}: {len(doc['lines'])} lines" in r.stdout
        # the OBJ polylines: one vertex per point, one 'l' per line (closed lines repeat the first)
        obj = (out / f"{p.stem}.lines.obj").read_text().splitlines()
        assert sum(ln.startswith("v ") for ln in obj) == sum(len(x["points"]) for x in doc["lines"])
        ls = [ln.split()[1:] for ln in obj if ln.startswith("l ")]
        assert [len(x) for x in ls] == [len(x["points"]) + x["closed"] for x in doc["lines"]]
    assert any(doc["lines"] for doc in map(json.loads, map(lambda q: q.read_text(), out.glob("*.json"))))


def test_options_reach_the_core_and_the_file(tmp_path):
    (p,) = write_meshes(tmp_path, 1)
    V, F = load_mesh(p)
    r = run("extract", p, "--out", tmp_path / "o", "--mode", "all", "--min-length", "2", "--creases", "off",
            "--neighbours", "60", "--denoise", "on")
    assert r.returncode == 0, r.stderr
    doc = json.loads((tmp_path / "o" / f"{p.stem}.lines.json").read_text())
    assert doc["options"]["mode"] == "all" and doc["options"]["neighbours"] == 60
    assert doc["options"]["denoise"] == "on" and doc["settings"]["denoised"] is True
    assert doc["settings"]["creases"] is False
    assert doc["lines"] == records(V, F, mode="all", min_length=2.0, creases=False, neighbours=60, denoise=True)
    assert doc["lines"] != records(V, F)


@pytest.mark.parametrize("args, message", [
    (("--neighbours", "10"), "between 24 and 400"),
    (("--crease-angle", "190"), "between 1 and 179"),
    (("--mode", "spiky"), "invalid choice"),
    (("--denoise", "maybe"), "invalid choice"),
    (("--min-length", "-1"), "must be >= 0"),
])
def test_bad_options_are_refused(tmp_path, args, message):
    (p,) = write_meshes(tmp_path, 1)
    r = run("extract", p, "--out", tmp_path / "o", *args)
    assert r.returncode == 2 and message in r.stderr
    assert not (tmp_path / "o").exists()


def test_bad_files_fail_clearly_and_write_nothing(tmp_path, mesh_folder):
    good = sorted(mesh_folder.glob("ellipsoid_00.*"))
    r = run("extract", mesh_folder / "corrupt.off", mesh_folder / "empty.obj", tmp_path / "absent.ply",
            mesh_folder / "SOURCES.md", *good, "--out", tmp_path / "o")
    assert r.returncode == 1
    assert "corrupt.off: not a readable OFF file" in r.stderr
    assert "empty.obj: the file is empty" in r.stderr
    assert "absent.ply: no such file, folder or matching pattern" in r.stderr
    assert sorted(q.name for q in (tmp_path / "o").iterdir()) == ["ellipsoid_00.lines.json"]


def test_load_mesh_keeps_the_file(tmp_path):
    import trimesh

    from samples.shapes import torus
    V, F = torus(800)
    for suffix, tol in ((".off", 1e-7), (".obj", 1e-7), (".ply", 1e-6)):
        p = tmp_path / f"t{suffix}"
        trimesh.Trimesh(V, F, process=False).export(p)
        W, G = load_mesh(p)
        assert np.abs(W - V).max() < tol and np.array_equal(G, F), suffix
    p = tmp_path / "t.stl"  # corners stored per triangle: merged back into shared vertices
    trimesh.Trimesh(V, F, process=False).export(p)
    W, G = load_mesh(p)
    assert W.shape == V.shape and G.shape == F.shape
    assert np.abs(np.sort(W, axis=0) - np.sort(V, axis=0)).max() < 1e-6
    (tmp_path / "quad.obj").write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n")
    assert load_mesh(tmp_path / "quad.obj")[1].shape == (2, 3)
    (tmp_path / "lines.obj").write_text("v 0 0 0\nv 1 0 0\nl 1 2\n")
    with pytest.raises(MeshFileError, match="lines.obj: has no faces|holds no triangle mesh"):
        load_mesh(tmp_path / "lines.obj")
    with pytest.raises(MeshFileError, match="unsupported format '.dae'"):
        load_mesh(tmp_path / "x.dae")


def test_serial_batch_resumes_and_redoes_what_changed(tmp_path):
    src = tmp_path / "in"
    write_meshes(src, 6)
    out = tmp_path / "out"
    r = run("batch", src, "--out", out, "--serial")
    assert r.returncode == 0, r.stderr
    rows = list(csv.DictReader(open(out / "summary.csv")))
    assert [x["status"] for x in rows] == ["ok"] * 6
    assert all(int(x["vertices"]) > 0 and float(x["seconds"]) > 0 for x in rows)
    assert "6/6 (ok 6, failed 0, skipped 0), 0 remaining" in r.stderr
    stamp = {q.name: q.stat().st_mtime_ns for q in out.glob("*.lines.json")}
    r = run("batch", src, "--out", out, "--serial")  # nothing changed: nothing runs
    rows = list(csv.DictReader(open(out / "summary.csv")))
    assert r.returncode == 0 and [x["status"] for x in rows] == ["skipped"] * 6
    assert {q.name: q.stat().st_mtime_ns for q in out.glob("*.lines.json")} == stamp
    # a changed mesh and a changed option make their files stale again
    first = sorted(src.iterdir())[0]
    V, F = load_mesh(first)
    import trimesh
    trimesh.Trimesh(V * 1.5, F, process=False).export(first)
    rows = list(csv.DictReader(open(out / "summary.csv"))) if run("batch", src, "--out", out, "--serial").returncode \
        == 0 else None
    assert [x["status"] for x in rows].count("ok") == 1 and rows[0]["status"] == "ok"
    r = run("batch", src, "--out", out, "--serial", "--min-length", "6")
    rows = list(csv.DictReader(open(out / "summary.csv")))
    assert r.returncode == 0 and [x["status"] for x in rows] == ["ok"] * 6
