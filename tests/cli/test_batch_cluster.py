"""``crestline batch`` on a real Dask cluster: a scheduler and two workers started with Dask's
own commands on 127.0.0.1, as a user would; one worker killed mid-run."""

from __future__ import annotations

import csv
import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
from cli_helpers import crestline_command

from core import extract_feature_lines
from crestline import lines_file
from crestline.meshes import load_mesh

DASK = str(Path(sys.executable).with_name("dask"))


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def start(args: list[str], log: Path) -> subprocess.Popen:
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", PYTHONUNBUFFERED="1")
    return subprocess.Popen(args, stdout=open(log, "w"), stderr=subprocess.STDOUT, env=env, start_new_session=True)


def wait_for_workers(address: str, n: int, timeout: float = 60.0) -> None:
    from dask.distributed import Client
    with Client(address, timeout="30s") as c:
        c.wait_for_workers(n, timeout=timeout)


@pytest.fixture
def cluster(tmp_path):
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    procs = [start([DASK, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                   tmp_path / "scheduler.log")]
    time.sleep(1.0)
    for i in range(2):
        procs.append(start([DASK, "worker", address, "--nworkers", "1", "--nthreads", "1", "--no-dashboard",
                            "--name", f"w{i}"], tmp_path / f"worker{i}.log"))
    try:
        wait_for_workers(address, 2)
        yield address, procs
    finally:
        for p in procs:
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGKILL)
            p.wait(timeout=30)


def summary(out: Path) -> dict[str, dict]:
    return {Path(r["input"]).name: r for r in csv.DictReader(open(out / "summary.csv"))}


def test_batch_on_a_cluster_survives_a_dead_worker_and_resumes(cluster, mesh_folder, tmp_path):
    address, procs = cluster
    out = tmp_path / "out"
    cmd = crestline_command() + ["batch", str(mesh_folder), "--out", str(out), "--scheduler", address]
    run = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    # kill the first worker (nanny and worker process) as soon as the run is under way
    progress = []
    for line in run.stderr:
        progress.append(line)
        if line.startswith("crestline batch:") and " (ok 1," in line:
            os.killpg(procs[1].pid, signal.SIGKILL)
            break
    remaining_at_kill = int(progress[-1].split(" remaining")[0].rsplit(" ", 1)[1])
    _, tail = run.communicate(timeout=600)
    progress.append(tail)
    err = "".join(progress)
    assert remaining_at_kill >= 5, err  # the worker died with work left to do
    assert "Remove worker" in (tmp_path / "scheduler.log").read_text()  # and the scheduler saw it go
    assert run.returncode == 1, err  # two inputs are bad
    rows = summary(out)
    good = sorted(p for p in mesh_folder.iterdir() if p.name not in ("corrupt.off", "empty.obj"))
    assert len(good) >= 20 and len(rows) == len(good) + 2
    assert rows["corrupt.off"]["status"] == "failed"
    assert rows["corrupt.off"]["message"].startswith("corrupt.off: not a readable OFF file")
    assert rows["empty.obj"]["status"] == "failed" and rows["empty.obj"]["message"] == "empty.obj: the file is empty"
    for p in good:
        row = rows[p.name]
        assert row["status"] == "ok", row
        doc = json.loads((out / f"{p.stem}.lines.json").read_text())
        V, F = load_mesh(p)
        expect = [lines_file.line_record(ln) for ln in extract_feature_lines(V, F).lines]
        assert doc["lines"] == expect, p.name
        assert int(row["lines"]) == len(expect)
    assert sum(int(rows[p.name]["lines"]) > 0 for p in good) >= 15
    # the second run finds every good mesh current and runs nothing for it
    t0 = time.perf_counter()
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    rows = summary(out)
    assert [rows[p.name]["status"] for p in good] == ["skipped"] * len(good), r.stderr
    assert all(rows[p.name]["seconds"] == "" for p in good)
    assert {rows[n]["status"] for n in ("corrupt.off", "empty.obj")} == {"failed"}
    assert f"{len(good) + 2} inputs: 0 extracted, {len(good)} current, 2 failed" in r.stdout
    assert time.perf_counter() - t0 < 60
