"""The layout of showc.verify / showc.render (issue 13): one idea per file, no import circle,
the verifier never loads a rendering, only render/plot imports matplotlib.

Read from the source with ``ast`` (module-level imports only: the lazy imports inside
``Report``'s methods are the one allowed way up), so a regression is caught without
depending on import order."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import showc

ROOT = Path(showc.__file__).parent
PACKAGES = ("verify", "render")


def _modules() -> dict[str, Path]:
    out = {}
    for pkg in PACKAGES:
        for p in sorted((ROOT / pkg).glob("*.py")):
            name = f"showc.{pkg}" if p.stem == "__init__" else f"showc.{pkg}.{p.stem}"
            out[name] = p
    return out


def _top_imports(path: Path) -> set[str]:
    """Modules imported at module level (not inside functions or methods)."""
    tree = ast.parse(path.read_text())
    out: set[str] = set()
    for node in tree.body:
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            # `from showc.verify import polygon` imports the submodule, not the package's
            # re-exports (its __init__ is already running when a family is imported)
            subs = {f"{node.module}.{a.name}" for a in node.names}
            out |= subs if subs <= set(_modules()) else {node.module}
    return out


def _graph() -> dict[str, set[str]]:
    mods = _modules()
    return {m: {i for i in _top_imports(p) if i in mods} - {m} for m, p in mods.items()}


def test_every_file_is_under_400_lines():
    long = {m: n for m, p in _modules().items() if (n := len(p.read_text().splitlines())) > 400}
    assert not long


def test_no_import_circle():
    graph = _graph()
    # the package __init__ re-exports its modules; a module importing its own package
    # would be a circle through it
    state: dict[str, int] = {}

    def visit(m: str, path: list[str]) -> None:
        state[m] = 1
        for n in sorted(graph[m]):
            assert state.get(n) != 1, " -> ".join([*path, m, n])
            if n not in state:
                visit(n, [*path, m])
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m, [])


def test_verify_never_imports_render_and_records_import_no_family():
    graph = _graph()
    for m, deps in graph.items():
        if m.startswith("showc.verify"):
            assert not {d for d in deps if d.startswith("showc.render")}, m
    assert graph["showc.verify.records"] == set()


def test_only_render_plot_imports_matplotlib():
    users = {
        m for m, p in _modules().items() for i in _all_imports(p) if i.split(".")[0] == "matplotlib"
    }
    assert users == {"showc.render.plot"}


def _all_imports(path: Path) -> set[str]:
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            out.add(node.module)
    return out


def test_importing_the_verifier_loads_no_rendering():
    code = (
        "import sys, showc.verify as v; v.Report, v.verify, v.cause_groups, v.closest_approach;"
        "bad = sorted(m for m in sys.modules if m.startswith(('showc.render', 'matplotlib')));"
        "print(bad)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_old_import_paths_still_work():
    from showc.verify import (
        GEOFENCE_TOLERANCE,
        GROUND_TOLERANCE,
        NEAR_LIMIT,
        SCHEMA,
        SCHEMA_VERSION,
        Check,
        Report,
        Series,
        VerifyOptions,
        Window,
        cause_groups,
        check_plan,
        closest_approach,
        polygon,
        verify,
    )

    assert callable(polygon.segment_excess)
    assert SCHEMA == "showc.verify.report" and SCHEMA_VERSION == 1
    assert Report.__module__ == "showc.verify.records"
    assert {"summary", "to_dict", "to_json", "to_junit", "plot"} <= set(vars(Report))
    assert (GROUND_TOLERANCE, GEOFENCE_TOLERANCE, NEAR_LIMIT) == (0.01, 0.01, 0.01)
    assert Check.__module__ == Series.__module__ == Window.__module__ == Report.__module__
    assert VerifyOptions().max_findings == 1000
    for f in (cause_groups, closest_approach, verify):
        assert f.__module__.startswith("showc.verify.")
    assert check_plan.__module__ == "showc.model.frames"  # the one plan validator
