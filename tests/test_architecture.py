"""No import cycle in python/shallowsph (issue 10), function-local imports included.

Run it alone with ``python -m pytest -q tests/test_architecture.py``, or as a script,
``python tests/test_architecture.py``, which prints the intra-package import graph and any
cycle. It reads the sources with ``ast`` and imports nothing of the package, so it needs no
compiled core.
"""

from __future__ import annotations

import ast
import pathlib
import sys

PACKAGE = pathlib.Path(__file__).resolve().parent.parent / "python" / "shallowsph"


def imports(package: pathlib.Path) -> dict:
    """Module name -> the set of modules of ``package`` it imports, at module level or inside
    functions (``__init__`` for the package itself)."""
    name = package.name
    modules = {p.stem for p in package.glob("*.py")}
    graph = {}
    for path in sorted(package.glob("*.py")):
        found = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), filename=str(path))):
            if isinstance(node, ast.Import):
                for alias in node.names:
                    parts = alias.name.split(".")
                    if parts[0] == name:
                        found.add(parts[1] if len(parts) > 1 else "__init__")
            elif isinstance(node, ast.ImportFrom):
                if node.level == 0:
                    parts = (node.module or "").split(".")
                    if parts[0] != name:
                        continue
                    parts = parts[1:]
                elif node.level == 1:
                    parts = node.module.split(".") if node.module else []
                else:  # beyond the package
                    continue
                if parts:
                    found.add(parts[0])
                else:  # from . import a, b: submodules, or names of __init__
                    found.update(a.name if a.name in modules else "__init__" for a in node.names)
        graph[path.stem] = {m for m in found if m in modules and m != path.stem}
    return graph


def find_cycle(graph: dict):
    """A list of modules [a, b, ..., a] that import each other in a circle, or None."""
    state = {}  # module -> "open" while on the stack, "done" after
    stack = []

    def visit(module):
        state[module] = "open"
        stack.append(module)
        for target in sorted(graph.get(module, ())):
            if state.get(target) == "open":
                return stack[stack.index(target):] + [target]
            if target not in state:
                cycle = visit(target)
                if cycle:
                    return cycle
        stack.pop()
        state[module] = "done"
        return None

    for module in sorted(graph):
        if module not in state:
            cycle = visit(module)
            if cycle:
                return cycle
    return None


def test_the_package_has_no_import_cycle():
    graph = imports(PACKAGE)
    assert {"simulation", "scene", "run", "io", "scenefile"} <= set(graph)
    cycle = find_cycle(graph)
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_function_local_imports_count(tmp_path):
    """The check sees a cycle closed by an import inside a function, and by `from . import`."""
    package = tmp_path / "pkg"
    package.mkdir()
    (package / "__init__.py").write_text("from .a import f\n")
    (package / "a.py").write_text("from . import b\n\ndef f():\n    return b.g()\n")
    (package / "b.py").write_text("def g():\n    from .a import f\n    return f\n")
    (package / "c.py").write_text("import pkg.a\n")
    graph = imports(package)
    assert graph == {"__init__": {"a"}, "a": {"b"}, "b": {"a"}, "c": {"a"}}
    assert find_cycle(graph) == ["a", "b", "a"]
    (package / "b.py").write_text("def g():\n    return 1\n")
    assert find_cycle(imports(package)) is None


if __name__ == "__main__":
    graph = imports(PACKAGE)
    for module in sorted(graph):
        print(f"{module:12s} -> {', '.join(sorted(graph[module])) or '-'}")
    cycle = find_cycle(graph)
    print("import cycle: " + " -> ".join(cycle) if cycle else "no import cycle")
    sys.exit(1 if cycle else 0)
