"""The layout's rules, read from the source with ``ast`` (docs/architecture.md).

* No import cycles in ``src/delcheck``: module-level and function-level
  imports alike (a function-level import only defers a cycle, it does not
  remove it).
* Exit codes are defined once, in ``errors.py``: no literal exit status in
  ``sys.exit(...)``, ``ctx.exit(...)``, ``os._exit(...)``, ``exit_code=...``
  or ``exit_code = ...`` anywhere else.
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "src" / "delcheck"

# repair.py is being split into a private package by another change (issue 13);
# until that lands, cycles through it are left to it. Drop this at the merge.
REPAIR_IN_PROGRESS = ("delcheck.repair", "delcheck._repair")


def _modules() -> dict[str, tuple[Path, bool]]:
    found = {}
    for path in sorted(PACKAGE.rglob("*.c")):  # the C extension: a leaf, it imports nothing of delcheck
        found[".".join(path.relative_to(PACKAGE.parent).with_suffix("").parts)] = (path, False)
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
        is_package = parts[-1] == "__init__"
        found[".".join(parts[:-1] if is_package else parts)] = (path, is_package)
    return found


def import_graph() -> dict[str, set[str]]:
    """Module -> the delcheck modules it imports anywhere in its source (TYPE_CHECKING blocks included)."""
    modules = _modules()
    graph: dict[str, set[str]] = {}
    for name, (path, is_package) in modules.items():
        package = name if is_package else name.rpartition(".")[0]
        targets: set[str] = set()
        if path.suffix != ".py":
            graph[name] = set()
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                targets.update(a.name for a in node.names)
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split(".")[: len(package.split(".")) - node.level + 1]
                    source = ".".join(base + ([node.module] if node.module else []))
                else:
                    source = node.module or ""
                for alias in node.names:
                    # `from . import x` imports the module x when there is one, else a name of the package.
                    submodule = f"{source}.{alias.name}"
                    targets.add(submodule if submodule in modules else source)
        graph[name] = {t for t in targets if t in modules and t != name}
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_the_cycle_finder_finds_a_cycle_and_no_false_one():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": {"c"}, "c": set(), "d": {"a", "c"}}) == []


def test_the_graph_sees_function_level_and_relative_imports():
    graph = import_graph()
    assert "delcheck.formats" in graph["delcheck.io"]  # module level, absolute
    assert "delcheck._star" in graph["delcheck.check"]  # module level, relative
    assert "delcheck.check" in graph["delcheck"]  # inside __getattr__
    assert "delcheck.meshdata" in graph["delcheck.formats.obj"]
    assert "delcheck._core" in graph["delcheck.engine"]  # `from . import _core`: the extension, not the package


def test_no_import_cycles():
    graph = import_graph()
    outside_repair = {
        name: {t for t in targets if not t.startswith(REPAIR_IN_PROGRESS)}
        for name, targets in graph.items()
        if not name.startswith(REPAIR_IN_PROGRESS)
    }
    assert cycles(outside_repair) == []


def _literal_int(node: ast.AST | None) -> bool:
    return isinstance(node, ast.Constant) and type(node.value) is int


def literal_exit_codes() -> list[str]:
    """``file:line`` of every literal exit status outside errors.py."""
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        if path.name == "errors.py":
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            where = f"{path.relative_to(PACKAGE)}:{getattr(node, 'lineno', 0)}"
            if isinstance(node, ast.Call):
                called = getattr(node.func, "attr", getattr(node.func, "id", None))
                if called in ("exit", "_exit") and node.args and _literal_int(node.args[0]):
                    found.append(where)
                if any(k.arg == "exit_code" and _literal_int(k.value) for k in node.keywords):
                    found.append(where)
            elif isinstance(node, (ast.Assign, ast.AnnAssign)):
                names = node.targets if isinstance(node, ast.Assign) else [node.target]
                named = any(getattr(t, "id", getattr(t, "attr", None)) == "exit_code" for t in names)
                if named and _literal_int(node.value):
                    found.append(where)
            elif isinstance(node, ast.Compare) and getattr(node.left, "attr", None) == "exit_code":
                if any(_literal_int(c) for c in node.comparators):
                    found.append(where)
    return found


def test_exit_codes_are_defined_once():
    assert literal_exit_codes() == []


@pytest.mark.parametrize(
    "line",
    ["sys.exit(2)", "os._exit(130)", "ctx.exit(0)", "f(exit_code=4)", "exit_code = 3", "x = r.exit_code == 1"],
)
def test_the_exit_code_check_sees_a_literal(tmp_path, monkeypatch, line):
    (tmp_path / "delcheck").mkdir()
    (tmp_path / "delcheck" / "bad.py").write_text(line + "\n")
    monkeypatch.setattr(sys.modules[__name__], "PACKAGE", tmp_path / "delcheck")
    assert literal_exit_codes() == ["bad.py:1"]
