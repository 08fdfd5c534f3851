"""Load-time checks of a liquid engine: things that make the design impossible, named by field.

A design that is possible but will not perform (e.g. tanks too weak to push flow into the
chamber) is not rejected here: it flies and its result carries an ``engine_fault``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..aero.geometry import body_radius
from .cea import _check_propellant
from .tanks import tank_volume

if TYPE_CHECKING:  # pragma: no cover
    # Annotations only: importing the schema at run time would first run
    # sim_core/vehicle/__init__.py, whose loader imports the checks that import this module.
    from ..vehicle.schema import Vehicle


def check_engine(vehicle: Vehicle) -> list[tuple[str, str]]:
    """(field path, message) for every impossible engine input."""
    e = vehicle.engine
    errors: list[tuple[str, str]] = []
    length = vehicle.length_m
    if e.pressurant.pressure < e.regulator.pressure:
        errors.append(
            (
                "engine.regulator.pressure",
                f"set pressure {e.regulator.pressure / 1e5:.2f} bar is above the pressurant "
                f"bottle's {e.pressurant.pressure / 1e5:.2f} bar: the system could never "
                "regulate",
            )
        )
    spans = []
    for name in ("oxidizer", "fuel"):
        p = getattr(e, name)
        where = f"engine.{name}"
        if p.tank_pressure >= e.regulator.pressure:
            errors.append(
                (
                    f"{where}.tank_pressure",
                    f"initial {p.tank_pressure / 1e5:.2f} bar is not below the regulator's "
                    f"{e.regulator.pressure / 1e5:.2f} bar: no pressurant can flow in, the "
                    "venturi can never choke",
                )
            )
        t = p.tank
        top, bottom = t.fore_station, t.fore_station + t.inner_diameter + t.cylinder_length
        if bottom > length + 1e-9:
            errors.append(
                (
                    f"{where}.tank.fore_station",
                    f"the tank ends at {bottom:.3f} m, behind the aft end ({length:.3f} m)",
                )
            )
        r_body = float(body_radius(vehicle, 0.5 * (top + bottom)))
        if t.inner_diameter / 2 > r_body + 1e-9:
            errors.append(
                (
                    f"{where}.tank.inner_diameter",
                    f"{t.inner_diameter:.4f} m does not fit the body "
                    f"({2 * r_body:.4f} m) at its station",
                )
            )
        if tank_volume(t) <= 0:
            errors.append((f"{where}.tank", "the tank has no volume"))
        spans.append((name, top, bottom))
    (n1, a0, a1), (n2, b0, b1) = spans
    if a0 < b1 - 1e-9 and b0 < a1 - 1e-9:
        errors.append(
            (
                "engine.fuel.tank.fore_station",
                f"the {n1} tank ({a0:.3f}–{a1:.3f} m) and the {n2} tank ({b0:.3f}–{b1:.3f} m) "
                "overlap",
            )
        )
    if e.position > length + 0.5:
        errors.append(
            (
                "engine.position",
                f"nozzle exit {e.position:.3f} m is far behind the vehicle ({length:.3f} m)",
            )
        )
    if e.pressurant.station > length:
        errors.append(
            (
                "engine.pressurant.station",
                f"{e.pressurant.station:.3f} m is behind the aft end ({length:.3f} m)",
            )
        )
    try:
        _check_propellant(e.propellants.oxidizer, "oxidizer")
    except ValueError as exc:
        errors.append(("engine.propellants.oxidizer", str(exc)))
    try:
        _check_propellant(e.propellants.fuel, "fuel")
    except ValueError as exc:
        errors.append(("engine.propellants.fuel", str(exc)))
    return errors
