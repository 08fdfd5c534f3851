"""The map of the house (docs/architecture.md) against the code it describes.

* Every Python module of the packages (``sim_core/``, ``api/``, ``worker/``, ``db/``, and the
  ``bench/`` and ``scripts/`` tools; ``__init__.py`` included, Alembic revisions under
  ``db/migrations/versions/`` excepted) has a row in one of the map's module tables, with a
  description; and every file path the map or docs/references.md names in backticks exists.
* Every index constant of the flight core's flat arrays (``sim_core/flight/layout.py``) is on the
  map, and every array-slot name the map gives is defined where the hot path defines them.
* Imports flow one way: ``api -> worker/db -> sim_core``.
* No file cites the folder outside the repository or the design and reference pages that used to
  live there: their content is in docs/architecture.md and docs/references.md.

Everything is read from the files (``ast``, regular expressions); nothing is imported.
"""

from __future__ import annotations

import ast
import os
import re
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
MAP = REPO / "docs" / "architecture.md"
REFERENCES = REPO / "docs" / "references.md"

PACKAGES = ("sim_core", "api", "worker", "db", "bench", "scripts")
NOT_ON_THE_MAP = ("db/migrations/versions/",)  # Alembic revisions: one file per schema change

# A table row whose first cell is a module path: | `sim_core/flight/integrate.py` | text |
ROW = re.compile(r"^\|\s*`(?P<path>[\w./-]+\.py)`\s*\|(?P<text>[^|]*)\|\s*$")
# A file path in backticks, optionally followed by ::name (a function or class in it).
PATH = re.compile(r"`(?P<path>[\w.-]+(?:/[\w.-]+)+\.[A-Za-z0-9]+)(?:::[\w.]+)?`")
# Array-slot and grid names of the hot path, in backticks (defined in HOT_PATH_MODULES).
SLOT = re.compile(
    r"`(?P<name>(?:P|X|A|M|C|E|EA|ERR|Y|SLOT|PH|TRIG|LINE|T|N|MAX)_[A-Z0-9_]*[A-Z0-9])`"
)
HOT_PATH_MODULES = (
    "sim_core/flight/layout.py",
    "sim_core/flight/phases.py",
    "sim_core/flight/integrate.py",
    "sim_core/flight/simulate.py",
    "sim_core/propulsion/engine.py",
    "sim_core/propulsion/feed.py",
    "sim_core/propulsion/tanks.py",
    "sim_core/aero/transonic.py",
)

# What may import what (top-level package of the importer -> packages it must not import).
FORBIDDEN_IMPORTS = {
    "sim_core": ("api", "worker", "db"),
    "db": ("api", "worker"),
    "worker": ("api",),
}

# Citations of the pages that lived outside the repository (built so that this file does not
# match itself).
STALE_CITATIONS = re.compile(
    "|".join(
        (
            re.escape("../" + "shared/"),
            r"\bDESIGN" + r"\.md\b",
            r"\bDESIGN" + r" ?§",
            r"\bREFERENCES" + r"(?:\.md)?\s*(?:§|section\b)",
            r"\bREFERENCES" + r"\.md\b",
        )
    )
)
CITATION_SUFFIXES = (".py", ".md", ".json")
NOT_SCANNED_DIRS = {".venv", "var", ".git", "__pycache__", ".hypothesis", "karman.egg-info"}
NOT_SCANNED_PATHS = ("sim_core/validation/data/",)  # data sets copied from their sources


def _modules() -> set[str]:
    """Repository paths of the Python modules the map must list."""
    out = set()
    for package in PACKAGES:
        for path in (REPO / package).rglob("*.py"):
            rel = path.relative_to(REPO).as_posix()
            if "__pycache__" in path.parts or rel.startswith(NOT_ON_THE_MAP):
                continue
            out.add(rel)
    return out


def _map_rows() -> dict[str, str]:
    """Module path -> description, from the map's tables."""
    rows = {}
    for line in MAP.read_text(encoding="utf-8").splitlines():
        m = ROW.match(line)
        if m:
            rows[m["path"]] = m["text"].strip()
    return rows


def _named_paths(doc: Path) -> set[str]:
    """File paths named in backticks in ``doc`` that lie inside the repository's folders."""
    tops = {p.name for p in REPO.iterdir() if p.is_dir() and p.name not in NOT_SCANNED_DIRS}
    return {
        m["path"]
        for m in PATH.finditer(doc.read_text(encoding="utf-8"))
        if m["path"].split("/", 1)[0] in tops
    }


def _assigned_names(path: Path) -> set[str]:
    """Names bound at module level by plain or tuple assignment (the index constants)."""
    names: set[str] = set()
    for node in ast.parse(path.read_text(encoding="utf-8")).body:
        targets = (
            node.targets
            if isinstance(node, ast.Assign)
            else [node.target]
            if isinstance(node, ast.AnnAssign)
            else []
        )
        for target in targets:
            for t in ast.walk(target):
                if isinstance(t, ast.Name):
                    names.add(t.id)
    return names


def test_every_module_is_on_the_map():
    rows = _map_rows()
    missing = sorted(_modules() - set(rows))
    assert not missing, (
        "modules missing from docs/architecture.md (add a table row `path` | what it does): "
        + ", ".join(missing)
    )
    empty = sorted(path for path, text in rows.items() if not text)
    assert not empty, "map rows without a description: " + ", ".join(empty)


def test_the_map_names_no_missing_module():
    stale = sorted(path for path in _map_rows() if not (REPO / path).is_file())
    assert not stale, "docs/architecture.md lists modules that do not exist: " + ", ".join(stale)


@pytest.mark.parametrize("doc", [MAP, REFERENCES], ids=lambda p: p.name)
def test_the_docs_name_no_missing_file(doc):
    stale = sorted(path for path in _named_paths(doc) if not (REPO / path).exists())
    assert not stale, f"{doc.name} names files that do not exist: " + ", ".join(stale)


def test_every_layout_constant_is_on_the_map():
    text = MAP.read_text(encoding="utf-8")
    names = _assigned_names(REPO / "sim_core/flight/layout.py")
    missing = sorted(n for n in names if n.isupper() and not re.search(rf"\b{n}\b", text))
    assert not missing, (
        "sim_core/flight/layout.py constants missing from docs/architecture.md §3: "
        + ", ".join(missing)
    )


def test_the_map_names_no_missing_array_slot():
    defined: set[str] = set()
    for module in HOT_PATH_MODULES:
        defined |= _assigned_names(REPO / module)
    named = {m["name"] for m in SLOT.finditer(MAP.read_text(encoding="utf-8"))}
    stale = sorted(named - defined)
    assert not stale, (
        "docs/architecture.md names array slots no hot-path module defines: " + ", ".join(stale)
    )


def _imported_packages(path: Path) -> set[str]:
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out |= {alias.name.split(".")[0] for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            out.add(node.module.split(".")[0])
    return out


def test_imports_flow_from_the_api_to_the_workers_to_the_library():
    wrong = []
    for rel in sorted(_modules()):
        top = rel.split("/", 1)[0]
        bad = _imported_packages(REPO / rel) & set(FORBIDDEN_IMPORTS.get(top, ()))
        wrong += [f"{rel} imports {name}" for name in sorted(bad)]
    for rel in sorted(m for m in _modules() if m.startswith("api/")):
        tree = ast.parse((REPO / rel).read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            names = (
                [a.name for a in node.names]
                if isinstance(node, ast.Import)
                else [f"{node.module}.{a.name}" for a in node.names]
                if isinstance(node, ast.ImportFrom) and node.module
                else []
            )
            if any(n == "worker.tasks" or n.startswith("worker.tasks.") for n in names):
                wrong.append(f"{rel} imports worker.tasks (enqueue by name instead)")
    assert not wrong, "imports against the layering of docs/architecture.md §1: " + "; ".join(wrong)


def _scanned_files():
    me = Path(__file__).resolve()
    for root, dirs, files in os.walk(REPO):
        dirs[:] = [d for d in dirs if d not in NOT_SCANNED_DIRS]
        for name in files:
            path = Path(root, name)
            rel = path.relative_to(REPO).as_posix()
            scanned = name.endswith(CITATION_SUFFIXES) and not rel.startswith(NOT_SCANNED_PATHS)
            if scanned and path.resolve() != me:
                yield rel, path


def test_no_file_cites_pages_outside_the_repository():
    hits = []
    for rel, path in _scanned_files():
        try:
            text = path.read_text(encoding="utf-8")
        except (UnicodeDecodeError, OSError):
            continue
        for number, line in enumerate(text.splitlines(), 1):
            m = STALE_CITATIONS.search(line)
            if m:
                hits.append(f"{rel}:{number}: {m.group(0)!r}")
    assert not hits, (
        "cite docs/architecture.md §N or docs/references.md §N.M instead:\n" + "\n".join(hits)
    )
