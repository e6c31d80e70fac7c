"""The house's layout: the estimator core's rooms import only the rooms below them, and no module imports itself back.

A source scan (AST, every import statement, those inside functions and ``TYPE_CHECKING`` blocks included): an
independent check of the rules of ``multiscope_estimator/core/__init__.py`` and of STYLE.md, not of behaviour.
"""

from __future__ import annotations

import ast
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"
CORE = SRC / "multiscope_estimator/multiscope_estimator/core"
# each room of the core and the rooms it may import (its own always)
ROOMS = ["common", "geometry", "sensing", "polish", "filter", "policy"]
TOP = {"__init__.py", "pipeline.py", "spec.py"}
MAX_LINES = 400


def _module_name(path: Path) -> str:
    """The dotted module name of a file under ``src/<package dir>/``."""
    rel = path.relative_to(SRC).with_suffix("")
    parts = list(rel.parts[1:])
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _imports(path: Path) -> set[str]:
    """Every module ``path`` imports (absolute names), wherever in the file the import stands."""
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.add(node.module)
            found.update(f"{node.module}.{a.name}" for a in node.names)
    return found


def _package_files() -> dict[str, Path]:
    files = {}
    for path in SRC.rglob("*.py"):
        rel = path.relative_to(SRC)
        if len(rel.parts) < 3 or rel.parts[1] in {"test", "launch"} or rel.name == "setup.py":
            continue
        files[_module_name(path)] = path
    return files


def test_core_holds_only_its_rooms_and_the_top() -> None:
    top = {p.name for p in CORE.iterdir() if p.suffix == ".py"}
    rooms = {p.name for p in CORE.iterdir() if p.is_dir() and p.name != "__pycache__"}
    assert top == TOP, top
    assert rooms == set(ROOMS), rooms
    for room in ROOMS:
        doc = ast.get_docstring(ast.parse((CORE / room / "__init__.py").read_text()))
        assert doc and "May import" in doc, f"core/{room}/__init__.py must say what it owns and may import"


def test_each_room_imports_only_the_rooms_below_it() -> None:
    bad = []
    for i, room in enumerate(ROOMS):
        allowed = set(ROOMS[: i + 1])
        for path in (CORE / room).rglob("*.py"):
            for name in _imports(path):
                parts = name.split(".")
                if parts[:2] != ["multiscope_estimator", "core"] or len(parts) < 3:
                    if parts[0] == "multiscope_estimator" and parts[1:2] != ["core"]:
                        bad.append(f"{path.relative_to(CORE)} imports {name} (outside the core)")
                    continue
                target = parts[2]
                if target in {"pipeline", "spec"} or (target in ROOMS and target not in allowed):
                    bad.append(f"{path.relative_to(CORE)} imports {name}")
    assert not bad, bad


def test_no_import_circles_in_the_packages() -> None:
    files = _package_files()
    graph: dict[str, set[str]] = {}
    for name, path in files.items():
        targets = {t for t in _imports(path) if t in files and t != name}
        # a package's __init__ is imported with any of its modules: an edge to it is not a circle of its own
        graph[name] = {t for t in targets if not name.startswith(t + ".")}
    circles = []
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 1:
                circles.append(" -> ".join([*stack[stack.index(nxt) :], nxt]))
            elif nxt not in state:
                visit(nxt)
        stack.pop()
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            visit(node)
    assert not circles, circles


def test_no_python_file_in_src_is_over_the_limit() -> None:
    long = {
        str(p.relative_to(SRC)): n
        for p in SRC.rglob("*.py")
        if (n := len(p.read_text(encoding="utf-8").splitlines())) > MAX_LINES
    }
    assert not long, long
