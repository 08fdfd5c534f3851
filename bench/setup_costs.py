"""Set-up cost benchmark: what a worker pays once per vehicle or per process, outside the step
loop.

    python bench/setup_costs.py [VEHICLE.json ...] [--repeat N]

Prints, per vehicle, the median over N fresh loads of building its aerodynamic flight tables
(``sim_core.aero.tables._build_tables``: normal force, CP, roll and damping over Mach 0–6, drag
over Mach × altitude; the supersonic body's linear-theory boattail included), and for the US 1976
atmosphere the first call (its upper-atmosphere tables built) and a 10 000-point evaluation.
Prints figures; asserts nothing (the tests do not assert wall times).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

DEFAULT_VEHICLES = ["vehicles/hpr-example.json", "vehicles/osu-karman.json"]


def _table_build(path: str, repeat: int) -> list[float]:
    from sim_core import load_vehicle
    from sim_core.aero.tables import _build_tables

    _build_tables(load_vehicle(path))  # warm: imports, cone table, compiled splines
    times = []
    for _ in range(repeat):
        fresh = load_vehicle(path)  # a new Vehicle: nothing cached for it
        t0 = time.perf_counter()
        _build_tables(fresh)
        times.append(time.perf_counter() - t0)
    return times


def _atmosphere(repeat: int) -> tuple[float, list[float]]:
    import importlib

    us_mod = importlib.import_module("sim_core.atmosphere.us1976")  # the package shadows it
    us_mod._upper_table.cache_clear()
    us_mod._species_profiles.cache_clear()
    z = np.linspace(0.0, 1e6, 10_000)
    t0 = time.perf_counter()
    us_mod.us1976(z)
    first = time.perf_counter() - t0
    runs = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        us_mod.us1976(z)
        runs.append(time.perf_counter() - t0)
    return first, runs


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("vehicles", nargs="*", default=DEFAULT_VEHICLES)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    print("aerodynamic flight tables, per vehicle (fresh load each time):")
    for path in args.vehicles:
        t = _table_build(str(REPO / path) if not Path(path).is_absolute() else path, args.repeat)
        print(
            f"  {Path(path).name:<24} median {statistics.median(t) * 1e3:7.1f} ms"
            f"  (min {min(t) * 1e3:.1f}, max {max(t) * 1e3:.1f}; {len(t)} builds)"
        )
    first, runs = _atmosphere(args.repeat)
    print(
        f"US 1976, 10 000 altitudes 0–1000 km: first call {first * 1e3:.0f} ms "
        f"(upper tables built), then median {statistics.median(runs) * 1e3:.1f} ms"
    )


if __name__ == "__main__":
    main()
