"""Feature lines of many meshes: one mesh per task, resumable, serial or on Dask.

A run is planned on the client: inputs (files, folders, glob patterns) become jobs with an
output name and a content hash (mesh bytes + options + version, ``lines_file.content_hash``);
a job whose ``<name>.lines.json`` already carries that hash is skipped. Each remaining job is
one task: the worker reads the mesh from its path, extracts, and returns the document (or the
error); the client writes the files, so the output folder need only exist where the command
runs. A bad mesh is a row of ``summary.csv``, never the end of the run; a worker that dies
takes its task back to the scheduler, which runs it elsewhere (Dask's own retry).
"""

from __future__ import annotations

import csv
import glob
import os
import sys
import time
import traceback
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

from . import lines_file
from .core import CrestlineError, extract_feature_lines
from .meshes import SUFFIXES, MeshFileError, load_mesh
from .options import to_core

__all__ = ["Job", "extract_file", "expand_inputs", "plan", "run", "SUMMARY_FIELDS"]

SUMMARY_FIELDS = ("input", "status", "message", "vertices", "faces", "lines", "ridges", "valleys", "creases",
                  "seconds", "output")


#: the environment of the local cluster's worker processes. Dask's nanny sets
#: MALLOC_TRIM_THRESHOLD_=65536, which also stops glibc from raising its mmap threshold, so every
#: array above 128 KiB is a fresh mmap and page-faults in: extraction ran 0.72 s per mesh instead
#: of 0.45 s (6-12k vertices, bench/bench_batch.py). A 128 MiB trim threshold (memory still goes
#: back to the OS) with a 32 MiB mmap threshold measured 0.36 s. Variables set in the shell win.
WORKER_ENV = {"MALLOC_TRIM_THRESHOLD_": str(128 << 20), "MALLOC_MMAP_THRESHOLD_": str(32 << 20),
              "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
#: Dask settings of the local cluster: no statistical profiler (it samples the task's stack
#: every 10 ms, which the task pays for) and a slower system monitor.
WORKER_CONFIG = {"distributed.worker.profile.enabled": False, "distributed.admin.system-monitor.interval": "2s"}


@dataclass
class Job:
    """One input mesh and where its lines go."""

    path: Path
    name: str
    sha256: str | None = None  # None: the file could not be read on the client
    hash: str | None = None
    row: dict = field(default_factory=dict)  # its summary row, once decided


def version() -> str:
    from . import __version__
    return __version__


def expand_inputs(inputs: Iterable[str]) -> tuple[list[Path], list[str]]:
    """Files, folders (their meshes, recursively) and glob patterns -> unique paths, in order;
    plus the inputs that matched nothing."""
    paths, missing, seen = [], [], set()

    def add(p: Path) -> None:
        key = p.resolve()
        if key not in seen:
            seen.add(key)
            paths.append(p)

    for item in inputs:
        p = Path(item)
        if p.is_dir():
            for q in sorted(x for x in p.rglob("*") if x.is_file() and x.suffix.lower() in SUFFIXES):
                add(q)
        elif p.is_file():
            add(p)
        else:
            hits = sorted(glob.glob(item, recursive=True))
            files = [Path(h) for h in hits if Path(h).is_file()]
            for q in files:
                add(q)
            if not files:
                missing.append(item)
    return paths, missing


def _names(paths: list[Path]) -> list[str]:
    """Output names: the file's stem, made unique in input order (``part``, ``part-2``...)."""
    used: dict[str, int] = {}
    out = []
    for p in paths:
        stem = p.stem
        n = used.get(stem, 0) + 1
        used[stem] = n
        out.append(stem if n == 1 else f"{stem}-{n}")
    return out


def output_path(out: Path, name: str) -> Path:
    return out / f"{name}.lines.json"


def plan(inputs: Iterable[str], out: Path, options: dict, *, resume: bool = True) -> list[Job]:
    """The jobs of a run, in input order; those already decided (current, unreadable, missing)
    carry their summary row."""
    paths, missing = expand_inputs(inputs)
    jobs = []
    ver = version()
    for p, name in zip(paths, _names(paths), strict=True):
        job = Job(p, name)
        jobs.append(job)
        try:
            job.sha256 = lines_file.file_hash(p)
        except OSError as ex:
            job.row = _row(job, "failed", f"cannot read the file: {ex.strerror or ex}")
            continue
        job.hash = lines_file.content_hash(job.sha256, options, ver)
        target = output_path(out, name)
        if resume and lines_file.read_hash(target) == job.hash:
            job.row = _row(job, "skipped", "lines file is current (same mesh, options and version)", output=target)
    for item in missing:
        job = Job(Path(item), Path(item).stem)
        job.row = _row(job, "failed", "no such file, folder or matching pattern")
        jobs.append(job)
    return jobs


def _row(job: Job, status: str, message: str = "", *, doc: dict | None = None, seconds: float | None = None,
         output: Path | None = None) -> dict:
    row = dict.fromkeys(SUMMARY_FIELDS, "")
    row.update(input=str(job.path), status=status, message=message)
    if doc is not None:
        kinds = [ln["kind"] for ln in doc["lines"]]
        row.update(vertices=doc["mesh"]["vertices"], faces=doc["mesh"]["faces"], lines=len(kinds),
                   ridges=kinds.count("ridge"), valleys=kinds.count("valley"),
                   creases=sum(ln["crease"] for ln in doc["lines"]))
    if seconds is not None:
        row["seconds"] = f"{seconds:.3f}"
    if output is not None:
        row["output"] = str(output)
    return row


def extract_file(path: str, options: dict, mesh_sha256: str, name: str, ver: str) -> dict:
    """The task: ``{"doc": lines document}`` or ``{"error": message}``; never raises for a bad mesh."""
    t0 = time.perf_counter()
    try:
        V, F = load_mesh(path)
        res = extract_feature_lines(V, F, **to_core(options))
        doc = lines_file.lines_document(res, name=Path(path).name, n_vertices=len(V), n_faces=len(F),
                                        mesh_sha256=mesh_sha256, options=options, version=ver,
                                        seconds=time.perf_counter() - t0)
        return {"doc": doc, "seconds": time.perf_counter() - t0}
    except (CrestlineError, MeshFileError) as ex:
        msg = str(ex)
    except MemoryError:
        msg = "out of memory"
    except Exception as ex:  # a bug, not a bad mesh: keep the place it happened
        where = traceback.extract_tb(ex.__traceback__)[-1]
        msg = f"internal error {type(ex).__name__}: {ex} ({Path(where.filename).name}:{where.lineno})"
    return {"error": msg, "seconds": time.perf_counter() - t0}


def _finish(job: Job, result: dict, out: Path, fmt: str) -> dict:
    """Write a task's files; its summary row."""
    if "error" in result:
        return _row(job, "failed", result["error"], seconds=result["seconds"])
    doc = result["doc"]
    target = output_path(out, job.name)
    lines_file.write_json(doc, target)
    if fmt == "obj":
        lines_file.write_obj(doc, out / f"{job.name}.lines.obj")
    msg = "; ".join(doc["warnings"])
    return _row(job, "ok", msg, doc=doc, seconds=result["seconds"], output=target)


def _serial(jobs: list[Job], options: dict) -> Iterator[tuple[Job, dict]]:
    ver = version()
    for job in jobs:
        yield job, extract_file(str(job.path), options, job.sha256, job.path.name, ver)


def _on_dask(jobs: list[Job], options: dict, scheduler: str | None, workers: int | None) -> Iterator[tuple[Job, dict]]:
    """Tasks on an existing cluster (``scheduler`` address) or on a local one, one process a core."""
    import logging

    import dask
    from dask.distributed import Client, LocalCluster, as_completed

    cluster = None
    if scheduler:
        client = Client(scheduler, timeout="30s")
    else:
        # one single-threaded process per core (the BLAS in each must not fight the others), with
        # the worker allocator of WORKER_MALLOC instead of Dask's default (see there)
        env = {**dask.config.get("distributed.nanny.pre-spawn-environ"), **WORKER_ENV}
        with dask.config.set({"distributed.nanny.pre-spawn-environ": env, **WORKER_CONFIG}):
            cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1, processes=True,
                                   dashboard_address=None, silence_logs=logging.ERROR)
        client = Client(cluster)
    try:
        ver = version()
        futures = {}
        for i, job in enumerate(jobs):
            # biggest files first: the last tasks of a run are then short and no worker idles long
            size = job.path.stat().st_size if job.path.exists() else 0
            fut = client.submit(extract_file, str(job.path), options, job.sha256, job.path.name, ver,
                                key=f"crestline-extract-{i}-{job.hash[:16]}", pure=False, retries=1,
                                priority=size)
            futures[fut.key] = (fut, job)
        for fut in as_completed([f for f, _ in futures.values()]):
            job = futures[fut.key][1]
            try:
                result = fut.result()
            except Exception as ex:  # e.g. KilledWorker: the mesh brought down worker after worker
                result = {"error": f"the task failed on the cluster: {type(ex).__name__}: {ex}", "seconds": 0.0}
            fut.release()
            yield job, result
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _progress(stream) -> Callable[[dict, int, float], None]:
    def report(counts: dict, total: int, t0: float) -> None:
        done = counts["ok"] + counts["failed"]
        ran = max(time.perf_counter() - t0, 1e-9)
        print(f"crestline batch: {done + counts['skipped']}/{total} (ok {counts['ok']}, failed {counts['failed']}, "
              f"skipped {counts['skipped']}), {total - done - counts['skipped']} remaining, "
              f"{done / ran:.2f} meshes/s", file=stream, flush=True)
    return report


def write_summary(rows: list[dict], path: Path) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=SUMMARY_FIELDS)
        w.writeheader()
        w.writerows(rows)
    os.replace(tmp, path)


def run(inputs: Iterable[str], out: str | Path, options: dict, *, scheduler: str | None = None,
        workers: int | None = None, serial: bool = False, fmt: str = "json", resume: bool = True,
        summary: bool = True, progress=sys.stderr) -> list[dict]:
    """Extract every input's lines into ``out``; the summary rows, in input order."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    jobs = plan(inputs, out, options, resume=resume)
    todo = [j for j in jobs if not j.row]
    counts = {"ok": 0, "failed": 0, "skipped": 0}
    for j in jobs:
        if j.row:
            counts[j.row["status"]] += 1
    report = _progress(progress) if progress is not None else None
    t0 = time.perf_counter()
    if todo:
        results = _serial(todo, options) if serial else _on_dask(todo, options, scheduler, workers)
        for job, result in results:
            job.row = _finish(job, result, out, fmt)
            counts[job.row["status"]] += 1
            if report is not None:
                report(counts, len(jobs), t0)
    elif report is not None:
        report(counts, len(jobs), t0)
    rows = [j.row for j in jobs]
    if summary:
        write_summary(rows, out / "summary.csv")
    return rows
