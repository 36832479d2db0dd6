"""The package's shape, checked: the rules of docs/architecture.md that a test can see."""

from __future__ import annotations

import ast
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src" / "sbhm"
MAX_LINES = 700


def _modules() -> dict[str, Path]:
    out = {}
    for path in SRC.rglob("*.py"):
        rel = path.relative_to(SRC.parent).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def _imports(path: Path, module: str) -> list[tuple[str, list[str]]]:
    """(imported module, names) of every import of ``path`` that runs: at module level or
    inside a function (a lazy import still ties two modules), but not under
    ``if TYPE_CHECKING:`` (read by type checkers only)."""
    tree = ast.parse(path.read_text())
    typing_only: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and isinstance(node.test, ast.Name) and node.test.id == "TYPE_CHECKING":
            typing_only |= {id(n) for n in ast.walk(node)}
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found = []
    for node in ast.walk(tree):
        if id(node) in typing_only:
            continue
        if isinstance(node, ast.ImportFrom):
            if node.level:
                parts = package.split(".")
                base = ".".join(parts[: len(parts) - node.level + 1])
                target = f"{base}.{node.module}" if node.module else base
            else:
                target = node.module or ""
            found.append((target, [a.name for a in node.names]))
        elif isinstance(node, ast.Import):
            found.extend((a.name, []) for a in node.names)
    return found


def test_no_module_over_the_line_limit() -> None:
    long = {str(p.relative_to(ROOT)): n for p in SRC.rglob("*.py") if (n := len(p.read_text().splitlines())) > MAX_LINES}
    assert long == {}


def test_no_module_imports_a_private_name_from_another_module() -> None:
    modules = _modules()
    bad = []
    for module, path in modules.items():
        for target, names in _imports(path, module):
            if not target.startswith("sbhm") or target == module:
                continue
            bad += [f"{module}: from {target} import {n}" for n in names if n.startswith("_") and not n.startswith("__")]
    assert bad == []


def test_no_import_cycle_between_modules() -> None:
    # every import that runs counts, lazy ones inside functions included; a package's
    # __init__ importing its own submodules (re-exports, sbhm's lazy loader) does not
    modules = _modules()
    graph: dict[str, set[str]] = {m: set() for m in modules}
    for module, path in modules.items():
        for target, names in _imports(path, module):
            for candidate in [f"{target}.{n}" for n in names] + [target]:
                if candidate in modules and candidate != module:
                    if not (modules[module].name == "__init__.py" and candidate.startswith(module + ".")):
                        graph[module].add(candidate)
                    break
    cycles: list[list[str]] = []
    state: dict[str, int] = {}

    def visit(m: str, stack: list[str]) -> None:
        state[m] = 1
        for t in sorted(graph[m]):
            if state.get(t) == 1:
                cycles.append(stack[stack.index(t):] + [t])
            elif t not in state:
                visit(t, stack + [t])
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m, [m])
    assert cycles == []


def test_no_file_mentions_the_external_design_document() -> None:
    tracked = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True).stdout.split()
    if not tracked:  # not a git checkout (an sdist): scan the tree
        tracked = [str(p.relative_to(ROOT)) for p in ROOT.rglob("*") if p.is_file() and ".git" not in p.parts]
    word = "DESIGN" + ".md"
    hits = []
    for name in tracked:
        path = ROOT / name
        try:
            if word in path.read_text(errors="ignore"):
                hits.append(name)
        except (IsADirectoryError, FileNotFoundError):
            continue
    assert hits == []
