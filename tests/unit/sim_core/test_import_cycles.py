"""sim_core imports without cycles where they can break (``scripts/import_cycles.py``): no module
imported at load time waits on itself, and the vehicle chain is one way — the schema imports no
physics, geometry, mass properties and engine checks import the schema, the physical checks and
the loader sit on top — also counting the imports deferred into functions or ``TYPE_CHECKING``.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

from karman_testlib import REPO

_spec = importlib.util.spec_from_file_location("import_cycles", REPO / "scripts/import_cycles.py")
import_cycles = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(import_cycles)

VEHICLE_CHAIN = (
    "sim_core.vehicle",
    "sim_core.vehicle.schema",
    "sim_core.vehicle.checks",
    "sim_core.vehicle.load",
    "sim_core.aero.geometry",
    "sim_core.flight.mass",
    "sim_core.propulsion.engine_checks",
)


def test_no_cycle_among_the_imports_that_run_at_load_time() -> None:
    runtime, _ = import_cycles.import_graph(("sim_core",))
    assert import_cycles.cycles(runtime) == []


def test_the_vehicle_chain_is_one_way_counting_deferred_imports() -> None:
    _, every = import_cycles.import_graph(("sim_core",))
    assert set(VEHICLE_CHAIN) <= set(every)
    tangled = [c for c in import_cycles.cycles(every) if set(c) & set(VEHICLE_CHAIN)]
    assert tangled == []
    assert every["sim_core.vehicle.schema"].isdisjoint(
        {"sim_core.aero.geometry", "sim_core.flight.mass", "sim_core.vehicle.checks"}
    )


def test_the_check_sees_deferred_imports_and_package_inits(tmp_path: Path) -> None:
    files = {
        "p/__init__.py": "",
        "p/a.py": "from .b.c import X\n",  # runs p/b/__init__.py first
        "p/b/__init__.py": "from ..a import Y\n",
        "p/b/c.py": "X = 1\n",
        "p/d.py": "def f():\n    from . import e\n",
        "p/e.py": "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from .d import f\n",
    }
    for name, text in files.items():
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text(text)
    runtime, every = import_cycles.import_graph(("p",), tmp_path)
    assert import_cycles.cycles(runtime) == [["p.a", "p.b"]]
    assert import_cycles.cycles(every) == [["p.a", "p.b"], ["p.d", "p.e"]]
    assert import_cycles.one_cycle(every, ["p.d", "p.e"]) == ["p.d", "p.e", "p.d"]
