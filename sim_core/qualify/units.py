"""The project's unit table (:mod:`sim_core.units`) as dispersion specs read and write values.

Vehicle files hold SI numbers or strings with an explicit unit suffix (``"12 in"``, ``"350 psi"``,
docs/architecture.md §7). The qualification package needs to read such values, perturb them in SI
and write them back in the unit they were given in, using the project's unit table
(:mod:`sim_core.units`).

Conventions:

* A bare number is SI (metre, kilogram, second, newton, pascal, radian).
* A dict key ending in ``_<unit>`` (for example ``elevation_deg`` or ``pressure_psi``) holds a bare
  number in that unit; see :func:`key_unit`.
* ``cal`` (calibers) is a dimension of its own with factor 1 (no conversion to length: the body
  diameter is not known here); ``%`` is a dimensionless factor 0.01.
"""

from __future__ import annotations

import re

from sim_core.units import UNITS as SHARED_UNITS

__all__ = [
    "UNITS",
    "UnitError",
    "dimension",
    "format_quantity",
    "from_si",
    "key_unit",
    "parse_quantity",
    "to_si",
]


def _from_shared() -> dict[str, tuple[float, str]]:
    """This module's view of the project's one unit table (sim_core.units): the suffixes a
    quantity string can carry here (letters and %), plus ``cal``."""
    table = {
        unit: (factor, dim)
        for dim, units in SHARED_UNITS.items()
        for unit, factor in units.items()
        if unit and re.fullmatch(r"[A-Za-z%]+", unit)
    }
    table["cal"] = (1.0, "caliber")
    return table


#: unit -> (factor to SI, dimension)
UNITS: dict[str, tuple[float, str]] = _from_shared()

_LOWER = {name.lower(): name for name in UNITS}
_QUANTITY = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*([A-Za-z%]+)?\s*$")


class UnitError(ValueError):
    """A unit string that is not in :data:`UNITS`, or a value that cannot be parsed."""


def _canonical(unit: str) -> str:
    if unit in UNITS:
        return unit
    name = _LOWER.get(unit.lower())
    if name is None:
        raise UnitError(f"unknown unit {unit!r} (known: {', '.join(UNITS)})")
    return name


def dimension(unit: str | None) -> str:
    """Dimension of ``unit`` (``"length"``, ``"pressure"``, ...); ``"si"`` for None (bare SI)."""
    if unit is None:
        return "si"
    return UNITS[_canonical(unit)][1]


def to_si(value: float, unit: str | None) -> float:
    """Convert ``value`` given in ``unit`` to SI (``unit=None``: already SI)."""
    if unit is None:
        return float(value)
    return float(value) * UNITS[_canonical(unit)][0]


def from_si(value_si: float, unit: str | None) -> float:
    """Convert an SI value to ``unit`` (``unit=None``: keep SI)."""
    if unit is None:
        return float(value_si)
    return float(value_si) / UNITS[_canonical(unit)][0]


def parse_quantity(value: float | int | str) -> tuple[float, str | None]:
    """Parse a vehicle-file value into ``(SI value, unit it was written in)``.

    ``12`` -> ``(12.0, None)``; ``"12 in"`` -> ``(0.3048, "in")``;
    ``"350psi"`` -> ``(2.413e6, "psi")``.
    Booleans and non-numeric strings raise :class:`UnitError`.
    """
    if isinstance(value, bool):
        raise UnitError(f"expected a number or a quantity string, got {value!r}")
    if isinstance(value, int | float):
        return float(value), None
    if isinstance(value, str):
        match = _QUANTITY.match(value)
        if match is None:
            raise UnitError(f"cannot parse quantity {value!r} (expected e.g. '12 in')")
        number, unit = match.groups()
        if unit is None:
            return float(number), None
        unit = _canonical(unit)
        return to_si(float(number), unit), unit
    raise UnitError(f"expected a number or a quantity string, got {type(value).__name__}")


def format_quantity(value_si: float, unit: str | None) -> float | str:
    """Write an SI value back as the file had it: a bare number, or ``"<number> <unit>"``."""
    if unit is None:
        return float(value_si)
    return f"{from_si(value_si, unit):.12g} {unit}"


def key_unit(key: str) -> str | None:
    """Unit implied by a dict key's suffix (``"elevation_deg"`` -> ``"deg"``), or None.

    Only the text after the last underscore counts, and only units of :data:`UNITS`
    (case-insensitive, ``%`` excluded). SI suffixes (``_m``, ``_pa``) give factor 1, so the rule
    only changes anything for keys such as ``_deg``, ``_in`` or ``_psi``.
    """
    if "_" not in key:
        return None
    suffix = key.rsplit("_", 1)[1]
    name = _LOWER.get(suffix.lower())
    if name is None or name == "%":
        return None
    return name
