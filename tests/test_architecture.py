"""The layout docs/ARCHITECTURE.md states, checked: data flows one way, host libraries stay at
the edges, no import circles, one idea per file.

Every ``import`` in ``showc/`` is read from the source (module level and inside functions),
so a lazy import that climbs back up the pipeline counts like any other.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[1] / "showc"

# The stages in pipeline order: a module may import only its own stage and earlier ones.
# Old module paths kept as re-export shims sit in the stage of what they re-export.
STAGES: list[tuple[str, ...]] = [
    ("showc.model", "showc.show"),
    ("showc.audio",),
    ("showc.parse",),
    ("showc.shapes",),
    ("showc.assign",),
    ("showc.choreography",),
    ("showc.fly", "showc.simulate", "showc.references", "showc.control", "showc.lights"),
    ("showc.verify",),
    ("showc.io", "showc.export", "showc.untrusted"),
    ("showc.render",),
    ("showc.preview",),
    ("showc.pipeline", "showc.checking", "showc.robustness"),
    ("showc.cli", "showc.commands", "showc.__main__", "showc"),
]

# Named exceptions, each with its reason.
ALLOWED_UPWARD = {
    # Report keeps the public convenience methods summary() / to_json() / to_junit() /
    # plot(): each imports its renderer lazily; the renderers import only the records.
    ("showc.verify.records", "showc.render"),
}

# Host libraries at the edges: (import prefix, modules allowed to import it).
HOSTS = {
    "mcap": ("showc.io.mcap_write", "showc.io.mcap_read"),
    "mcap_protobuf": ("showc.io.mcap_write", "showc.io.mcap_read"),
    "foxglove": ("showc.io.mcap_write", "showc.io.mcap_read"),
    "viser": ("showc.preview",),
    "matplotlib": ("showc.render.plot", "showc.shapes.text", "showc.robustness.plot"),
    "dask": ("showc.robustness.runner",),
    "distributed": ("showc.robustness.runner",),
}

MAX_LINES = 420  # "under about 400 lines"


def _modules() -> dict[str, Path]:
    out = {}
    for path in sorted(PKG.rglob("*.py")):
        rel = path.relative_to(PKG.parent).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


MODULES = _modules()


def _imports(name: str, path: Path) -> set[str]:
    """Absolute names of every module ``name`` imports (relative imports resolved)."""
    tree = ast.parse(path.read_text(), filename=str(path))
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package.split(".")
                up = up[: len(up) - (node.level - 1)]
                base = ".".join([*up, base] if base else up)
            found.add(base)
            for a in node.names:  # `from showc import pipeline` imports a module
                if f"{base}.{a.name}" in MODULES:
                    found.add(f"{base}.{a.name}")
    return found


IMPORTS = {name: _imports(name, path) for name, path in MODULES.items()}


def _stage(module: str) -> int:
    best, best_len = None, -1
    for i, prefixes in enumerate(STAGES):
        for p in prefixes:
            inside = module.startswith(p + ".") and p != "showc"  # the root holds only itself
            if (module == p or inside) and len(p) > best_len:
                best, best_len = i, len(p)
    if best is None:
        raise AssertionError(f"{module} is in no stage of STAGES: add it (and to the docs)")
    return best


def _allowed(src: str, dst: str) -> bool:
    return any(
        (src == a or src.startswith(a + ".")) and (dst == b or dst.startswith(b + "."))
        for a, b in ALLOWED_UPWARD
    )


def test_every_module_has_a_stage():
    for name in MODULES:
        _stage(name)


def test_no_module_imports_a_later_stage():
    bad = []
    for src, deps in IMPORTS.items():
        for dst in deps:
            if dst.split(".")[0] != "showc" or dst == "showc" or src == "showc":
                continue  # the package root re-exports the public API lazily
            if _stage(dst) > _stage(src) and not _allowed(src, dst):
                bad.append(f"{src} (stage {_stage(src)}) imports {dst} (stage {_stage(dst)})")
    assert not bad, "\n".join(bad)


def test_no_import_circles():
    graph = {
        src: {d for d in deps if d in MODULES and d != src and not _allowed(src, d)}
        for src, deps in IMPORTS.items()
    }
    # A package's __init__ re-exporting its own submodules is not a circle of ideas.
    for src in graph:
        graph[src] = {d for d in graph[src] if not d.startswith(src + ".")}
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(n: str) -> None:
        state[n] = 1
        stack.append(n)
        for m in sorted(graph[n]):
            if state.get(m) == 1:
                cycle = stack[stack.index(m) :] + [m]
                raise AssertionError("import circle: " + " -> ".join(cycle))
            if m not in state:
                visit(m)
        stack.pop()
        state[n] = 2

    for n in sorted(graph):
        if n not in state:
            visit(n)


@pytest.mark.parametrize("host", sorted(HOSTS))
def test_host_libraries_stay_at_the_edges(host):
    allowed = HOSTS[host]
    users = sorted(
        src
        for src, deps in IMPORTS.items()
        if any(d == host or d.startswith(host + ".") for d in deps)
    )
    strays = [u for u in users if not any(u == a or u.startswith(a + ".") for a in allowed)]
    assert not strays, f"{host} imported outside {allowed}: {strays}"


def test_one_idea_per_file():
    long = {
        str(p.relative_to(PKG.parent)): n
        for p in MODULES.values()
        if (n := len(p.read_text().splitlines())) > MAX_LINES
    }
    assert not long, f"files over {MAX_LINES} lines: {long}"


def test_the_checker_sees_a_planted_violation(tmp_path, monkeypatch):
    """The rules can fail: a model module importing the pipeline is caught."""
    src = "import showc.pipeline\n"
    path = tmp_path / "bad.py"
    path.write_text(src)
    deps = _imports("showc.model.bad", path)
    assert "showc.pipeline" in deps
    assert _stage("showc.pipeline") > _stage("showc.model.bad")
