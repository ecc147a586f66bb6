"""The layout: every name the README documents imports, and no module imports in a circle."""

import ast
import importlib
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PACKAGES = ("core", "operators", "panels")


def _readme_python() -> str:
    text = (ROOT / "README.md").read_text()
    return "\n".join(re.findall(r"```python\n(.*?)```", text, flags=re.S))


def test_every_name_the_readme_documents_imports():
    code = _readme_python()
    froms = re.findall(r"^from (core[\w.]*) import ([\w, ]+)", code, flags=re.M)
    attrs = set(re.findall(r"\bcore\.([A-Za-z_]\w*)", code))
    assert froms and attrs, "the README's scripting section lost its examples"
    for mod, names in froms:
        m = importlib.import_module(mod)
        for name in (n.strip() for n in names.split(",")):
            assert hasattr(m, name), f"README: from {mod} import {name}"
    core = importlib.import_module("core")
    for name in attrs:
        assert hasattr(core, name) or importlib.util.find_spec(f"core.{name}"), f"README: core.{name}"
    for name in core.__all__:
        assert hasattr(core, name), name


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _imports(path: Path, roots=PACKAGES) -> set[str]:
    """Modules under ``roots`` that ``path`` imports (anywhere in the file, relative or not)."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            cands = [mod] + [f"{mod}.{a.name}" for a in node.names]
        elif isinstance(node, ast.Import):
            cands = [a.name for a in node.names]
        else:
            continue
        out.update(c for c in cands if c.split(".")[0] in roots)
    return out


def test_no_import_circle():
    files = [p for pkg in PACKAGES for p in (ROOT / pkg).rglob("*.py")]
    modules = {_module_name(p): p for p in files}
    graph = {m: {i for i in _imports(p) if i in modules and i != m} for m, p in modules.items()}
    # a package's __init__ re-exporting its own modules is not a circle
    for m in graph:
        graph[m] = {i for i in graph[m] if not m.startswith(i + ".")} if m.count(".") else graph[m]
    state: dict[str, int] = {}

    def visit(m, stack):
        state[m] = 1
        for i in sorted(graph[m]):
            if state.get(i) == 1:
                raise AssertionError("import circle: " + " -> ".join(stack[stack.index(i):] + [i]))
            if i not in state:
                visit(i, stack + [i])
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m, [m])


def test_core_never_imports_the_blender_layer_or_the_samples():
    for p in (ROOT / "core").rglob("*.py"):
        bad = _imports(p, roots=("operators", "panels", "samples", "tests", "bpy", "cli", "crestline"))
        assert not bad, (p, bad)


def test_the_command_uses_only_the_core():
    """cli/ (installed as ``crestline``) reaches the core relatively and never Blender or samples."""
    for p in (ROOT / "cli").rglob("*.py"):
        bad = _imports(p, roots=("operators", "panels", "samples", "tests", "bpy", "core"))
        assert not bad, (p, bad)


def test_samples_are_not_shipped():
    manifest = (ROOT / "blender_manifest.toml").read_text()
    assert '"/samples/"' in manifest and '"/tests/"' in manifest and '"/cli/"' in manifest
    build = (ROOT / "scripts" / "build.py").read_text()
    shipped = re.search(r"PACKAGE_FILES = \[(.*?)\]", build).group(1)
    assert "samples" not in shipped and "tests" not in shipped and "cli" not in shipped
