"""The one unit table (sim_core/units.py) against the definitions of its units, and the views
of it that other modules use (dispersion specs, the API's sweep units).

Definitions: NIST SP 811 (2008), Appendix B, whose factors for these units are exact: the
international inch 0.0254 m, foot 0.3048 m and mile 1609.344 m, the avoirdupois pound
0.45359237 kg, standard gravity 9.80665 m/s² (so lbf = 4.4482216152605 N exactly and psi =
lbf/in² = 6894.757293168361… Pa), the U.S. gallon 231 in³, the knot 1852 m/h. Each float must be
the exact value rounded to double precision, within one unit in the last place where it is
computed from others (lbf/in² rounds twice).
"""

from __future__ import annotations

import math
from fractions import Fraction

import pytest

from sim_core import units
from sim_core.qualify import units as spec_units

IN = Fraction("0.0254")
FT = Fraction("0.3048")
MI = Fraction("1609.344")
LB = Fraction("0.45359237")
G0 = Fraction("9.80665")
LBF = LB * G0
HOUR = Fraction(3600)

DEFINITIONS: dict[tuple[str, str], Fraction] = {
    ("length", "mm"): Fraction(1, 1000),
    ("length", "cm"): Fraction(1, 100),
    ("length", "km"): Fraction(1000),
    ("length", "in"): IN,
    ("length", "ft"): FT,
    ("length", "mi"): MI,
    ("mass", "g"): Fraction(1, 1000),
    ("mass", "lb"): LB,
    ("mass", "lbm"): LB,
    ("mass", "oz"): LB / 16,
    ("force", "kN"): Fraction(1000),
    ("force", "lbf"): LBF,
    ("pressure", "kPa"): Fraction(1000),
    ("pressure", "MPa"): Fraction(10**6),
    ("pressure", "bar"): Fraction(10**5),
    ("pressure", "psi"): LBF / IN**2,
    ("pressure", "psia"): LBF / IN**2,
    ("pressure", "atm"): Fraction(101325),
    ("area", "cm2"): Fraction(1, 10**4),
    ("area", "in2"): IN**2,
    ("area", "ft2"): FT**2,
    ("volume", "L"): Fraction(1, 1000),
    ("volume", "in3"): IN**3,
    ("volume", "gal"): 231 * IN**3,
    ("time", "ms"): Fraction(1, 1000),
    ("time", "min"): Fraction(60),
    ("speed", "ft/s"): FT,
    ("speed", "km/h"): Fraction(1000) / HOUR,
    ("speed", "mph"): MI / HOUR,
    ("speed", "kt"): Fraction(1852) / HOUR,
    ("density", "g/cm3"): Fraction(1000),
    ("density", "lb/ft3"): LB / FT**3,
    ("inertia", "lb*in2"): LB * IN**2,
    ("inertia", "lb*ft2"): LB * FT**2,
    ("mass_flow", "lb/s"): LB,
    ("dimensionless", "%"): Fraction(1, 100),
}


@pytest.mark.parametrize(
    ("dimension", "unit"), sorted(DEFINITIONS), ids=[f"{d}:{u}" for d, u in sorted(DEFINITIONS)]
)
def test_each_factor_is_its_definition_to_double_precision(dimension: str, unit: str) -> None:
    exact = DEFINITIONS[dimension, unit]
    factor = units.UNITS[dimension][unit]
    error = abs(Fraction(factor) - exact)
    assert error <= Fraction(math.ulp(float(exact))), (unit, factor, float(exact))


def test_the_factors_engineers_quote_are_exact() -> None:
    table = units.UNITS
    assert table["length"]["in"] == 0.0254
    assert table["length"]["ft"] == 0.3048
    assert table["mass"]["lbm"] == 0.45359237
    assert table["force"]["lbf"] == 4.4482216152605
    assert f"{table['pressure']['psi']:.13g}" == "6894.757293168"
    assert table["speed"]["kt"] == 1852 / 3600  # 0.514444… m/s (not 0.514444)
    assert table["angle"]["deg"] == math.pi / 180


def test_every_non_si_unit_has_a_definition_here() -> None:
    si_names = {"m", "kg", "N", "Pa", "m2", "m^2", "m3", "m^3", "s", "rad", "m/s", "mps", "K"}
    si_names |= {"kg/m3", "kg/m^3", "kg*m2", "kg*m^2", "kg m2", "kg/s", ""}
    spelled_alike = {"cm^2": "cm2", "in^2": "in2", "ft^2": "ft2", "in^3": "in3", "l": "L"}
    for dimension, table in units.UNITS.items():
        for unit, factor in table.items():
            if unit in si_names:
                assert factor == 1.0, unit
            elif unit in spelled_alike:
                assert factor == table[spelled_alike[unit]], unit
            elif (dimension, unit) not in DEFINITIONS:
                assert dimension == "angle" and unit == "deg", unit


def test_the_dispersion_units_are_the_same_table() -> None:
    for unit, (factor, dimension) in spec_units.UNITS.items():
        if unit == "cal":
            assert (factor, dimension) == (1.0, "caliber")
            continue
        assert units.UNITS[dimension][unit] == factor
    assert spec_units.parse_quantity("350 psi")[0] == units.to_si("350 psi", "pressure")
