"""The layout's rules, read from the source with ``ast`` (docs/architecture.md).

* No import cycles in ``src/delcheck``: module-level and function-level
  imports alike (a function-level import only defers a cycle, it does not
  remove it).
* Every module has a layer, and imports only from its own layer or below
  (imports under ``if TYPE_CHECKING:`` excepted: annotations only).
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

# The layers of docs/architecture.md, bottom up; a module name, or a package and everything in it.
LAYERS = (
    ("leaves", ("errors", "findings", "mesh", "meshdata")),
    ("kernels and the engine policy", ("_core", "_fastcheck", "engine")),
    ("predicates", ("predicates", "quality")),
    ("input and output", ("io", "formats")),
    ("results", ("report", "reporters", "config")),
    (
        "algorithms",
        ("validity", "adapters", "_star", "check", "paper", "_repair", "_repair_kernels", "files", "distributed"),
    ),
    ("pictures", ("plot", "plot_aggregate", "html_report")),
    ("for other test suites", ("testing", "strategies")),
    ("command line and the package's face", ("cli", "__main__", "")),
)


def _modules() -> dict[str, tuple[Path, bool]]:
    found = {}
    for path in sorted(PACKAGE.rglob("*.c")):  # the C extension: a leaf, it imports nothing of delcheck
        found[".".join(path.relative_to(PACKAGE.parent).with_suffix("").parts)] = (path, False)
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
        is_package = parts[-1] == "__init__"
        found[".".join(parts[:-1] if is_package else parts)] = (path, is_package)
    return found


def _type_checking_only(tree: ast.AST) -> set[int]:
    """ids of the import nodes inside ``if TYPE_CHECKING:`` blocks."""
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and getattr(node.test, "id", getattr(node.test, "attr", None)) == "TYPE_CHECKING":
            found.update(id(n) for stmt in node.body for n in ast.walk(stmt))
    return found


def import_graph(*, runtime_only: bool = False) -> dict[str, set[str]]:
    """Module -> the delcheck modules it imports anywhere in its source.

    ``runtime_only`` leaves out the imports under ``if TYPE_CHECKING:``.
    """
    modules = _modules()
    graph: dict[str, set[str]] = {}
    for name, (path, is_package) in modules.items():
        package = name if is_package else name.rpartition(".")[0]
        targets: set[str] = set()
        if path.suffix != ".py":
            graph[name] = set()
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"))
        skip = _type_checking_only(tree) if runtime_only else set()
        for node in ast.walk(tree):
            if id(node) in skip:
                continue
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
    assert cycles(import_graph()) == []


def layer_of(module: str) -> int | None:
    name = module.removeprefix("delcheck").removeprefix(".")
    for level, (_, members) in enumerate(LAYERS):
        if any(name == m or (m and name.startswith(m + ".")) for m in members):
            return level
    return None


def test_every_module_has_a_layer():
    unplaced = [m for m in import_graph() if layer_of(m) is None]
    assert unplaced == [], "add them to LAYERS here and to docs/architecture.md"


def test_imports_go_down_the_layers():
    upward = [
        f"{name} ({LAYERS[layer_of(name)][0]}) imports {target} ({LAYERS[layer_of(target)][0]})"
        for name, targets in import_graph(runtime_only=True).items()
        for target in sorted(targets)
        if (layer_of(target) or 0) > (layer_of(name) or 0)
    ]
    assert upward == []


def test_type_checking_imports_are_seen_and_set_apart():
    assert "delcheck._star" in import_graph()["delcheck.report"]  # StarReport, in an annotation
    assert "delcheck._star" not in import_graph(runtime_only=True)["delcheck.report"]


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
