"""Unit parsing for vehicle files: ``"12 in"``, ``"350 psi"``, ``"1500 lbf"`` → SI floats.

Numbers without a suffix are taken as SI already. Each quantity has a dimension; a suffix of the
wrong dimension (``"12 psi"`` for a length) is an error that names both.
"""

from __future__ import annotations

import math
import re
from typing import Any

from pydantic import BeforeValidator

# The project's one table of conversion factors to SI, grouped by dimension (dispersion specs,
# sim_core.qualify.units, and the API's sweep units read it rather than keep their own). Each is
# its definition (NIST SP 811, Appendix B) to double precision: inch = 0.0254 m, foot = 0.3048 m,
# pound = 0.45359237 kg, lbf = pound × 9.80665 m/s², psi = lbf/in², knot = 1852 m/h;
# tests/unit/sim_core/test_units.py checks every factor against its definition.
_LB = 0.45359237
_LBF = _LB * 9.80665
_IN = 0.0254
UNITS: dict[str, dict[str, float]] = {
    "length": {
        "m": 1.0,
        "mm": 1e-3,
        "cm": 1e-2,
        "km": 1e3,
        "in": _IN,
        "ft": 0.3048,
        "mi": 1609.344,
    },
    "mass": {"kg": 1.0, "g": 1e-3, "lb": _LB, "lbm": _LB, "oz": _LB / 16},
    "force": {"N": 1.0, "kN": 1e3, "lbf": _LBF},
    "pressure": {
        "Pa": 1.0,
        "kPa": 1e3,
        "MPa": 1e6,
        "bar": 1e5,
        "psi": _LBF / _IN**2,
        "psia": _LBF / _IN**2,
        "atm": 101325.0,
    },
    "area": {
        "m2": 1.0,
        "m^2": 1.0,
        "cm2": 1e-4,
        "cm^2": 1e-4,
        "in2": _IN**2,
        "in^2": _IN**2,
        "ft2": 0.3048**2,
        "ft^2": 0.3048**2,
    },
    "volume": {
        "m3": 1.0,
        "m^3": 1.0,
        "L": 1e-3,
        "l": 1e-3,
        "in3": _IN**3,
        "in^3": _IN**3,
        "gal": 3.785411784e-3,
    },
    "time": {"s": 1.0, "ms": 1e-3, "min": 60.0},
    "angle": {"rad": 1.0, "deg": 3.141592653589793 / 180.0},
    "speed": {
        "m/s": 1.0,
        "mps": 1.0,
        "ft/s": 0.3048,
        "km/h": 1 / 3.6,
        "mph": 0.44704,
        "kt": 1852 / 3600,
    },
    "temperature": {"K": 1.0},
    "density": {"kg/m3": 1.0, "kg/m^3": 1.0, "g/cm3": 1e3, "lb/ft3": _LB / 0.3048**3},
    "inertia": {
        "kg*m2": 1.0,
        "kg*m^2": 1.0,
        "kg m2": 1.0,
        "lb*in2": _LB * _IN**2,
        "lb*ft2": _LB * 0.3048**2,
    },
    "mass_flow": {"kg/s": 1.0, "lb/s": _LB},
    "dimensionless": {"": 1.0, "%": 0.01},
}

_NUMBER = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(.*?)\s*$")


class UnitError(ValueError):
    """A value whose unit suffix is unknown or of the wrong dimension."""


def to_si(value: float | int | str, dimension: str) -> float:
    """Convert ``value`` (a number in SI, or ``"<number> <unit>"``) to SI units of ``dimension``.

    Temperatures also accept ``degC``/``degF`` (offset units). Raises :class:`UnitError`
    naming the value and the units accepted for that dimension, and for a string whose number
    or SI value is not finite (``"1e309 m"``, ``"1e308 mi"``): no unit string may smuggle an
    infinity past a schema that refuses non-finite numbers. Bare numbers pass through unchanged
    (the schema's own checks judge them).
    """
    if isinstance(value, bool):
        raise UnitError(f"expected a {dimension}, got a boolean")
    if isinstance(value, int | float):
        return float(value)
    if not isinstance(value, str):
        raise UnitError(f"expected a number or a string like '12 in', got {type(value).__name__}")
    m = _NUMBER.match(value)
    if m is None:
        raise UnitError(f"cannot read {value!r} as a number with an optional unit")
    number, unit = float(m.group(1)), m.group(2)
    if dimension == "temperature" and unit in ("degC", "C"):
        return _finite(number + 273.15, value)
    if dimension == "temperature" and unit in ("degF", "F"):
        return _finite((number - 32.0) * 5.0 / 9.0 + 273.15, value)
    if dimension == "temperature" and unit == "R":
        return _finite(number * 5.0 / 9.0, value)
    table = UNITS[dimension]
    if unit in table:
        return _finite(number * table[unit], value)
    for other, other_table in UNITS.items():
        if unit in other_table and other != dimension:
            raise UnitError(f"{value!r} is a {other}, expected a {dimension}")
    accepted = ", ".join(u for u in table if u) or "no suffix"
    raise UnitError(f"unknown unit {unit!r} in {value!r}; a {dimension} accepts: {accepted}")


def _finite(si: float, given: str) -> float:
    if not math.isfinite(si):
        raise UnitError(f"{given!r} is not a finite number in SI units")
    return si


def si_field(dimension: str) -> BeforeValidator:
    """A pydantic validator converting ``"<number> <unit>"`` strings of ``dimension`` to SI
    (numbers pass through as SI), for vehicle-file schemas."""

    def convert(v: Any) -> Any:
        return to_si(v, dimension) if isinstance(v, str) else v

    return BeforeValidator(convert)
