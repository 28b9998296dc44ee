"""The modules of wingslevel import each other without cycles.

Every ``import`` statement counts, the ones inside functions too (a late import hides a
cycle, it does not remove it); only imports under ``if TYPE_CHECKING:`` are left out, since
they never run. ``import wingslevel`` and ``from wingslevel import name`` are edges to the
package ``__init__``; ``from wingslevel import submodule`` is an edge to that submodule (it
needs the submodule, not a finished ``__init__``: Python imports a submodule named in a
``from`` import that the package does not have yet, as ``import wingslevel.submodule`` does).
Importing ``wingslevel.a.b`` also runs ``wingslevel/__init__`` and ``wingslevel/a/__init__``
first, but those parent edges are not counted: the package ``__init__`` imports nearly every
module, so they would make every module part of a cycle and hide the real ones.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = "wingslevel"
ROOT = Path(__file__).resolve().parents[1] / "python" / PACKAGE

# Edges allowed to close a cycle, each imported inside a function (checked below), with
# the reason; nothing else may close one.
ALLOWED: frozenset[tuple[str, str]] = frozenset(
    {
        # Simulator.from_profile imports build_simulator when called. The public API has
        # both Simulator.from_profile and wingslevel.profiles.build.build_simulator (which
        # builds the Simulator, so profiles.build imports sim), and profiles/build.py also
        # holds the part builders (aircraft_for, plan_for, ...) that any profile-to-
        # Simulator code needs. Without this edge build.py would have to become a shell
        # re-exporting parts moved to another module, with build_simulator moved into
        # sim.py: two public entry points of one operation cannot sit on one side only.
        ("wingslevel.sim", "wingslevel.profiles.build"),
    }
)


def _module_names() -> dict[str, Path]:
    """Module name -> source file, for every ``.py`` module of the package."""
    modules = {}
    for path in sorted(ROOT.rglob("*.py")):
        parts = [PACKAGE, *path.relative_to(ROOT).with_suffix("").parts]
        if parts[-1] == "__init__":
            parts.pop()
        modules[".".join(parts)] = path
    return modules


def _extension_names() -> set[str]:
    """Names of the compiled modules (``wingslevel._core``): submodules without imports,
    found by their stubs (``_core.pyi``, in the repository) or their binaries (present only
    after an in-place build such as ``maturin develop``; an installed wheel puts them in
    site-packages)."""
    names = set()
    for pattern in ("*.pyi", "*.so", "*.pyd"):
        for path in ROOT.rglob(pattern):
            stem = path.name.split(".", 1)[0]
            names.add(".".join([PACKAGE, *path.relative_to(ROOT).parent.parts, stem]))
    return names


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _imports(tree: ast.AST, *, in_functions: bool = True) -> list[ast.Import | ast.ImportFrom]:
    """Every import statement of ``tree``, at any depth, except under ``if TYPE_CHECKING:``
    (the ``else:`` branch of such an ``if`` does run and is kept); with ``in_functions``
    false only those that run when the module is imported (not in a function body)."""
    found: list[ast.Import | ast.ImportFrom] = []
    functions = (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)

    def visit(node: ast.AST) -> None:
        if isinstance(node, ast.Import | ast.ImportFrom):
            found.append(node)
            return
        if isinstance(node, ast.If) and _is_type_checking(node.test):
            for child in node.orelse:
                visit(child)
            return
        if not in_functions and isinstance(node, functions):
            return
        for child in ast.iter_child_nodes(node):
            visit(child)

    visit(tree)
    return found


def _graph(*, in_functions: bool = True) -> dict[str, set[str]]:
    """Module -> the package modules it imports (see the module docstring)."""
    modules = _module_names()
    submodules = set(modules) | _extension_names()
    graph: dict[str, set[str]] = {name: set() for name in modules}
    for name, path in modules.items():
        is_package = path.name == "__init__.py"
        package = name if is_package else name.rpartition(".")[0]
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        targets: set[str] = set()
        for node in _imports(tree, in_functions=in_functions):
            if isinstance(node, ast.Import):
                targets.update(alias.name for alias in node.names)
                continue
            if node.level:
                base = package.split(".")
                if node.level > 1:
                    base = base[: -(node.level - 1)]
                source = ".".join([*base, *([node.module] if node.module else [])])
            else:
                source = node.module or ""
            for alias in node.names:
                # ``from package import submodule`` needs the submodule, any other name
                # the module (for a package, its ``__init__``)
                child = f"{source}.{alias.name}"
                targets.add(child if child in submodules else source)
        graph[name] = {t for t in targets if t in modules and t != name}
    return graph


def _find_cycle(
    graph: dict[str, set[str]], allowed: frozenset[tuple[str, str]] = frozenset()
) -> list[str] | None:
    """A cycle of ``graph`` without the ``allowed`` edges, as ``[a, b, ..., a]``, or None.

    Iterative depth-first search."""
    state: dict[str, int] = {}  # 1: on the current path, 2: finished
    for start in sorted(graph):
        if state.get(start):
            continue
        path = [start]
        stack = [iter(sorted(graph[start]))]
        state[start] = 1
        while stack:
            nxt = next(stack[-1], None)
            if nxt is None:
                state[path.pop()] = 2
                stack.pop()
                continue
            if (path[-1], nxt) in allowed:
                continue
            if state.get(nxt) == 1:
                return [*path[path.index(nxt) :], nxt]
            if not state.get(nxt):
                state[nxt] = 1
                path.append(nxt)
                stack.append(iter(sorted(graph[nxt])))
    return None


def test_graph_sees_the_package_modules() -> None:
    graph = _graph()
    assert "wingslevel" in graph and "wingslevel.logs.load" in graph
    # the package __init__ imports its submodules, so the graph is not trivially empty
    assert "wingslevel.sim" in graph["wingslevel"]


def test_no_import_cycle() -> None:
    cycle = _find_cycle(_graph(), ALLOWED)
    if cycle is not None:
        pytest.fail("import cycle: " + " -> ".join(cycle))


def test_allowed_edges_are_needed_and_late() -> None:
    graph = _graph()
    at_import = _graph(in_functions=False)
    for source, target in ALLOWED:
        assert target in graph[source], f"allowed edge {source} -> {target} no longer exists"
        # at module level it would fail at import time, not only hide a cycle
        assert target not in at_import[source], f"{source} imports {target} at module level"
        others = ALLOWED - {(source, target)}
        assert _find_cycle(graph, others) is not None, f"{source} -> {target} closes no cycle"


def test_cycle_detection_reports_a_cycle() -> None:
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    cycle = _find_cycle(graph)
    assert cycle is not None and cycle[0] == cycle[-1] and set(cycle) == {"a", "b", "c"}
    assert _find_cycle({"a": {"b"}, "b": set()}) is None
    assert _find_cycle(graph, frozenset({("c", "a")})) is None
