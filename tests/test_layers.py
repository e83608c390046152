"""The package's layout holds (issue 13): each subpackage a layer, imports pointing one way, no
import cycle, no import hidden in a function (save the CLI's, which only defer loading), no
module importing another's private names. Read from the source with ast; nothing is run."""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "planner"

# Lowest first; the reasons are in planner/__init__.py's docstring. A module may import from
# its own layer or any below.
LAYERS = [("core",), ("robots",), ("inputs",), ("physics",), ("model",), ("search",),
          ("checks",), ("output", "viewer"), ("api",), ("bench", "scan"), ("cli",)]
# Imports inside functions allowed here: each command loads what only it needs (planner/cli.py's
# docstring), so that `smplan --help` does not pay for MuJoCo, the viewer or Dask.
DEFERRED = {"planner.cli"}


def _modules() -> dict[str, Path]:
    out = {}
    for path in PACKAGE.rglob("*.py"):
        parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


MODULES = _modules()


def _targets(module: str, node, is_pkg: bool) -> list[tuple[str, list[str]]]:
    """The package modules an import statement names, each with the names taken from it."""
    if isinstance(node, ast.Import):
        return [(a.name, []) for a in node.names if a.name in MODULES]
    if node.level:
        base = module.split(".") if is_pkg else module.split(".")[:-1]
        base = base[: len(base) - (node.level - 1)]
        name = ".".join(base + ([node.module] if node.module else []))
    else:
        name = node.module or ""
    out = []
    for a in node.names:
        sub = f"{name}.{a.name}"
        if sub in MODULES:
            out.append((sub, []))
        elif name in MODULES:
            out.append((name, [a.name]))
    return out


def _imports() -> list[tuple[str, str, list[str], bool, int]]:
    """(importer, imported, names, inside a function, line) for every import of a package
    module."""
    out = []
    for module, path in MODULES.items():
        tree = ast.parse(path.read_text())
        inner = {id(k) for f in ast.walk(tree) if isinstance(f, (ast.FunctionDef,
                                                                 ast.AsyncFunctionDef))
                 for k in ast.walk(f) if k is not f}
        for node in ast.walk(tree):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                for target, names in _targets(module, node, path.name == "__init__.py"):
                    if target != module:
                        out.append((module, target, names, id(node) in inner, node.lineno))
    return out


IMPORTS = _imports()


def layer(module: str) -> int:
    if module == "planner":
        return -1                       # the package itself: only __version__
    top = module.split(".")[1]
    for i, names in enumerate(LAYERS):
        if top in names:
            return i
    raise AssertionError(f"{module} is in no layer: add it to a subpackage of LAYERS")


def test_every_module_is_in_a_layer():
    for module in MODULES:
        layer(module)
    assert not (PACKAGE / "__init__.py").read_text().count("import "), \
        "planner/__init__.py imports nothing, so that every layer can read __version__"


def test_imports_point_down():
    up = [f"{a} (layer {LAYERS[layer(a)]}) -> {b} (layer {LAYERS[layer(b)]}), line {line}"
          for a, b, _, _, line in IMPORTS if layer(b) > layer(a)]
    assert not up, "imports pointing up:\n" + "\n".join(up)


def test_no_imports_inside_functions():
    hidden = [f"{a} -> {b}, line {line}" for a, b, _, inside, line in IMPORTS
              if inside and a not in DEFERRED]
    assert not hidden, "imports inside functions:\n" + "\n".join(hidden)


def test_no_private_names_from_other_modules():
    private = [f"{a} takes {n} from {b}, line {line}" for a, b, names, _, line in IMPORTS
               for n in names if n.startswith("_") and not n.startswith("__")]
    assert not private, "\n".join(private)


def test_no_cycles():
    edges: dict[str, set[str]] = {m: set() for m in MODULES}
    for a, b, _, _, _ in IMPORTS:
        edges[a].add(b)
    state: dict[str, int] = {}           # 1 on the current path, 2 done
    path: list[str] = []

    def visit(m: str) -> None:
        state[m] = 1
        path.append(m)
        for n in sorted(edges[m]):
            if state.get(n) == 1:
                pytest.fail("import cycle: " + " -> ".join(path[path.index(n):] + [n]))
            if n not in state:
                visit(n)
        path.pop()
        state[m] = 2

    for m in sorted(MODULES):
        if m not in state:
            visit(m)


def test_the_walk_sees_the_package():
    """The checks above pass vacuously if the walk finds nothing: it sees the pipeline's
    modules and their imports (the api imports the search, the plan builder, the re-check)."""
    assert {"planner.api", "planner.search.algorithm", "planner.checks.verify",
            "planner.model.constraints.lever"} <= set(MODULES)
    seen = {(a, b) for a, b, _, _, _ in IMPORTS}
    assert {("planner.api", "planner.search.algorithm"), ("planner.api", "planner.output.plan"),
            ("planner.api", "planner.checks.verify")} <= seen
