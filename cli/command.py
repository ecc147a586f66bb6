"""``crestline``: feature lines of mesh files from the command line.

    crestline extract MESH... --out DIR [--format obj] [extraction options]
    crestline batch INPUT... --out DIR [--scheduler tcp://host:port | --workers N | --serial]

Exit status: 0 when every mesh has its lines (or was current), 1 when some failed (see the
messages, or ``summary.csv`` for ``batch``), 2 for a bad command line.
"""

from __future__ import annotations

import argparse
import sys

from . import __version__, batch, options

__all__ = ["main", "parser"]


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="crestline", description="Feature lines (ridges, valleys, sharp creases) of "
                                "triangle meshes: OBJ, OFF, PLY, STL in, <name>.lines.json out.")
    p.add_argument("--version", action="version", version=f"crestline {__version__}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    ex = sub.add_parser("extract", help="extract the lines of some meshes, here, one after another",
                        description="Extract the feature lines of each MESH into DIR/<name>.lines.json.")
    ex.add_argument("meshes", nargs="+", metavar="MESH", help="mesh files (.obj .off .ply .stl)")
    _common(ex)

    ba = sub.add_parser("batch", help="extract the lines of many meshes on a Dask cluster, resumable",
                        description="Extract the feature lines of every mesh of the INPUTs (files, folders, "
                        "glob patterns) on Dask: a local cluster by default, or the cluster at --scheduler. "
                        "Meshes whose lines file is current are skipped; DIR/summary.csv lists every input.")
    ba.add_argument("inputs", nargs="+", metavar="INPUT", help="mesh files, folders (searched recursively) or "
                    "glob patterns (quote them: 'meshes/**/*.obj')")
    _common(ba)
    where = ba.add_mutually_exclusive_group()
    where.add_argument("--scheduler", metavar="ADDRESS", help="a running Dask scheduler, e.g. tcp://10.0.0.5:8786")
    where.add_argument("--workers", type=_positive, metavar="N",
                       help="worker processes of the local cluster (default: one per core)")
    where.add_argument("--serial", action="store_true", help="no Dask: one mesh after another in this process")
    ba.add_argument("--no-resume", dest="resume", action="store_false",
                    help="extract every mesh again, even where its lines file is current")
    return p


def _positive(text: str) -> int:
    n = int(text)
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, not {n}")
    return n


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", required=True, metavar="DIR", help="folder for the lines files (created if needed)")
    p.add_argument("--format", choices=("json", "obj"), default="json",
                   help="obj: also write DIR/<name>.lines.obj, the lines as OBJ polylines (default: json only)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress lines")
    options.add_arguments(p)


def _extract(ns) -> int:
    opts = options.from_namespace(ns)
    rows = batch.run(ns.meshes, ns.out, opts, serial=True, fmt=ns.format, resume=False, summary=False,
                     progress=None)
    for r in rows:
        if r["status"] == "ok":
            if not ns.quiet:
                print(f"{r['input']}: {r['lines']} lines ({r['ridges']} ridges, {r['valleys']} valleys; "
                      f"{r['creases']} of them exact creases) in {r['seconds']} s -> {r['output']}")
            if r["message"] and not ns.quiet:
                print(f"{r['input']}: warning: {r['message']}", file=sys.stderr)
        else:
            print(f"crestline: {r['input']}: {r['message']}", file=sys.stderr)
    return 0 if all(r["status"] == "ok" for r in rows) else 1


def _batch(ns) -> int:
    opts = options.from_namespace(ns)
    rows = batch.run(ns.inputs, ns.out, opts, scheduler=ns.scheduler, workers=ns.workers, serial=ns.serial,
                     fmt=ns.format, resume=ns.resume, progress=None if ns.quiet else sys.stderr)
    failed = [r for r in rows if r["status"] == "failed"]
    n = {s: sum(r["status"] == s for r in rows) for s in ("ok", "skipped", "failed")}
    print(f"crestline batch: {len(rows)} inputs: {n['ok']} extracted, {n['skipped']} current, {n['failed']} failed "
          f"(summary: {ns.out}/summary.csv)")
    for r in failed:
        print(f"crestline: {r['input']}: {r['message']}", file=sys.stderr)
    return 1 if failed else 0


def main(argv: list[str] | None = None) -> int:
    ns = parser().parse_args(argv)
    return _extract(ns) if ns.command == "extract" else _batch(ns)
