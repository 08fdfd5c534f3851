"""Import cycles among the modules of a package, read from the sources with ``ast``.

Two graphs. ``runtime``: the imports that run when a module is imported (module level, outside
``if TYPE_CHECKING:``), each to the module it names and to the packages above that module which
are not above the importer too (importing ``sim_core.vehicle.schema`` from ``sim_core.aero``
first runs ``sim_core/vehicle/__init__.py``); a cycle there can fail at import time, depending on
which module is imported first. ``all``: those edges and every other import, also those inside
functions and under ``TYPE_CHECKING`` (each to the module it names only); a cycle there but not
in ``runtime`` is a circle of modules that need each other, hidden by deferring one import.
The module an import names: ``from .aero import geometry`` names ``sim_core.aero.geometry``,
``from .aero import coefficients`` names ``sim_core.aero``.

    python scripts/import_cycles.py [package ...]      # default: sim_core; exit 1 on a cycle

Prints each strongly connected component of more than one module (every module in it reaches
every other) with one cycle through it, for both graphs.
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def module_files(package: str, root: Path = REPO) -> dict[str, Path]:
    """Dotted module name → source file of every module under ``root/package``."""
    out = {}
    for path in sorted((root / package).rglob("*.py")):
        parts = list(path.relative_to(root).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _imports(tree: ast.Module) -> list[tuple[ast.Import | ast.ImportFrom, bool]]:
    """Every import statement with whether it runs at import time."""
    found: list[tuple[ast.Import | ast.ImportFrom, bool]] = []

    def visit(nodes: list[ast.stmt], runtime: bool) -> None:
        for node in nodes:
            if isinstance(node, ast.Import | ast.ImportFrom):
                found.append((node, runtime))
            elif isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                visit(node.body, False)
            elif isinstance(node, ast.ClassDef):
                visit(node.body, runtime)  # a class body runs at import time
            elif isinstance(node, ast.If):
                visit(node.body, runtime and not _is_type_checking(node.test))
                visit(node.orelse, runtime)
            else:  # try, with, for, while, match: their blocks run with the statement
                for name in ("body", "orelse", "finalbody"):
                    visit(getattr(node, name, []), runtime)
                for handler in getattr(node, "handlers", []):
                    visit(handler.body, runtime)
                for case in getattr(node, "cases", []):
                    visit(case.body, runtime)

    visit(tree.body, True)
    return found


def _resolve(
    node: ast.Import | ast.ImportFrom, module: str, is_package: bool, known: set[str]
) -> list[str]:
    """Modules of ``known`` that one import statement names."""
    if isinstance(node, ast.Import):
        return [a.name for a in node.names if a.name in known]
    if node.level:
        base = module.split(".") if is_package else module.split(".")[:-1]
        base = base[: len(base) - (node.level - 1)]
        target = ".".join(base + ([node.module] if node.module else []))
    else:
        target = node.module or ""
    out = []
    for alias in node.names:
        sub = f"{target}.{alias.name}"
        if sub in known:
            out.append(sub)
        elif target in known:
            out.append(target)
    return out


def import_graph(
    packages: tuple[str, ...], root: Path = REPO
) -> tuple[dict[str, set[str]], dict[str, set[str]]]:
    """(runtime graph, all-imports graph): module → modules it imports, within ``packages``
    (folders under ``root``)."""
    files = {name: path for p in packages for name, path in module_files(p, root).items()}
    known = set(files)
    runtime: dict[str, set[str]] = {m: set() for m in files}
    every: dict[str, set[str]] = {m: set() for m in files}
    for module, path in files.items():
        tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
        is_package = path.name == "__init__.py"
        for node, at_import in _imports(tree):
            for target in _resolve(node, module, is_package, known):
                if target == module:
                    continue
                edges = {target}
                if at_import:
                    edges |= _packages_run_first(module, is_package, target, known)
                    runtime[module] |= edges
                every[module] |= edges
    return runtime, every


def _packages_run_first(module: str, is_package: bool, target: str, known: set[str]) -> set[str]:
    """Packages above ``target`` whose ``__init__`` importing it runs: those not above
    ``module`` (which are already imported, or being imported, when ``module`` runs)."""
    own = module.split(".") if is_package else module.split(".")[:-1]
    above_module = {".".join(own[:i]) for i in range(1, len(own) + 1)}
    parts = target.split(".")
    above_target = {".".join(parts[:i]) for i in range(1, len(parts))}
    return {p for p in above_target - above_module if p in known}


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[list[str]] = []
    counter = 0

    def strongconnect(v: str) -> None:
        nonlocal counter
        index[v] = low[v] = counter
        counter += 1
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                strongconnect(w)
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
                out.append(sorted(component))

    sys.setrecursionlimit(max(sys.getrecursionlimit(), 10_000))
    for v in sorted(graph):
        if v not in index:
            strongconnect(v)
    return sorted(out)


def one_cycle(graph: dict[str, set[str]], component: list[str]) -> list[str]:
    """A shortest cycle through the component's first module, staying inside the component."""
    members = set(component)
    start = component[0]
    previous: dict[str, str] = {}
    frontier = [start]
    while frontier:
        nxt = []
        for v in frontier:
            for w in sorted(graph[v] & members):
                if w == start:
                    path = [v]
                    while path[-1] != start:
                        path.append(previous[path[-1]])
                    return [*reversed(path), start]
                if w not in previous:
                    previous[w] = v
                    nxt.append(w)
        frontier = nxt
    return component


def main(argv: list[str]) -> int:
    packages = tuple(argv) or ("sim_core",)
    runtime, every = import_graph(packages)
    found = False
    for label, graph in (("runtime (module-level) imports", runtime), ("all imports", every)):
        components = cycles(graph)
        print(f"{label}: {len(components)} cycle(s)")
        for component in components:
            found = True
            print(f"  {len(component)} modules: {', '.join(component)}")
            print(f"    e.g. {' -> '.join(one_cycle(graph, component))}")
    return 1 if found else 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
