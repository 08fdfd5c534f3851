"""Mass properties: total mass, CG and inertia of the vehicle over the burn (thesis Eq. 3.159).

Structure: each component is a thin shell of revolution (nose, tubes, transitions) or a set of
flat fins, with its stated mass; its CG is the shell centroid unless the file gives one. Point
masses add mass and pitch inertia. A ``mass_override`` replaces all of that by measured values.
Prescribed-thrust motor: the casing (dry mass) is a thin tube, the propellant a solid cylinder
centred in the casing whose mass drains with the impulse delivered (CG of the propellant stays
at the casing centre — uniform burning). Inertias are about the current CG; Ixx is roll.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..aero.geometry import body_radius, fin_planform, profile, shell_properties
from ..propulsion.engine import N_ENGINE_STATES, engine_arrays, liquid_mass_properties

if TYPE_CHECKING:  # pragma: no cover
    # Annotations only: importing the schema at run time would first run
    # sim_core/vehicle/__init__.py, whose loader imports the checks that import this module.
    from ..vehicle.schema import Vehicle


@dataclass(frozen=True)
class MassProperties:
    """Mass [kg], CG [m aft of the nose tip], roll and pitch inertia about the CG [kg·m²]."""

    mass_kg: float
    cg_m: float
    ixx: float
    iyy: float


@dataclass(frozen=True)
class _Part:
    mass: float
    x: float  # CG station from the nose tip
    ixx: float  # about the roll axis
    iyy: float  # about its own CG, lateral axis


def _combine(parts: list[_Part]) -> MassProperties:
    m = sum(p.mass for p in parts)
    if m <= 0:
        return MassProperties(0.0, 0.0, 0.0, 0.0)
    xc = sum(p.mass * p.x for p in parts) / m
    ixx = sum(p.ixx for p in parts)
    iyy = sum(p.iyy + p.mass * (p.x - xc) ** 2 for p in parts)
    return MassProperties(m, xc, ixx, iyy)


def structure_parts(vehicle: Vehicle) -> list[_Part]:
    """Mass parts of the airframe (without motor), or the override as one part."""
    if vehicle.mass_override is not None:
        o = vehicle.mass_override
        return [_Part(o.mass, o.cg, o.ixx, o.iyy)]
    parts: list[_Part] = []
    stations = vehicle.stations()
    for c, (x0, _x1) in zip(vehicle.components, stations, strict=True):
        if c.mass == 0:
            continue
        if c.type == "fins":
            pl = fin_planform(c)
            r_body = float(body_radius(vehicle, x0 + 0.5 * c.root_chord))
            xc = x0 + (c.cg if c.cg is not None else pl["x_c"])
            y = r_body + pl["y_c"]
            # Fins spread evenly around the axis: each lateral axis sees half the radial spread.
            ixx = c.mass * (y * y + c.span * c.span / 18.0)
            iyy = c.mass * (0.5 * y * y + c.root_chord**2 / 18.0)
            parts.append(_Part(c.mass, xc, ixx, iyy))
            continue
        x, r = profile(c)
        _area, _vol, xc_shell, ixx_u, iyy_u = shell_properties(x, r)
        xc = x0 + (c.cg if c.cg is not None else xc_shell)
        parts.append(_Part(c.mass, xc, c.mass * ixx_u, c.mass * iyy_u))
    for p in vehicle.point_masses:
        parts.append(_Part(p.mass, p.position, 0.0, 0.0))
    return parts


def dry_mass_properties(vehicle: Vehicle) -> MassProperties:
    """Airframe plus the engine's dry mass (liquid vehicles) or the motor casing (motors):
    everything that does not drain."""
    parts = structure_parts(vehicle)
    if vehicle.engine is not None:
        e = vehicle.engine
        if e.dry_mass > 0:
            x = e.cg if e.cg is not None else e.position - 0.3
            parts.append(_Part(e.dry_mass, x, 0.0, 0.0))
        # The empty pressurant bottle's mass is part of the airframe/point masses; its gas is not.
    return _combine(parts)


@dataclass(frozen=True)
class MotorMass:
    """Motor casing and propellant geometry for the mass model (SI)."""

    dry_mass: float
    propellant_mass: float
    x_center: float  # casing centre station from the nose tip
    length: float
    radius: float


def motor_mass(vehicle: Vehicle) -> MotorMass:
    """Motor masses and geometry from the vehicle's motor block and thrust-curve header."""
    m = vehicle.motor
    curve = vehicle.thrust_curve
    mp = m.propellant_mass if m.propellant_mass is not None else curve.propellant_mass_kg
    if m.dry_mass is not None:
        md = m.dry_mass
    else:
        md = max(curve.total_mass_kg - mp, 0.0)
    length = m.length or curve.length_m or 0.5
    diameter = m.diameter or curve.diameter_m or 0.5 * vehicle.reference_diameter_m
    return MotorMass(md, mp, m.position - 0.5 * length, length, 0.5 * diameter)


def mass_properties(vehicle: Vehicle, propellant_kg: np.ndarray) -> np.ndarray:
    """Mass properties for each remaining propellant mass [kg]: array (n, 4) of mass [kg],
    CG [m from the nose tip], Ixx and Iyy about the CG [kg·m²] (vectorised over the masses)."""
    struct = _combine(structure_parts(vehicle))
    mm = motor_mass(vehicle)
    casing = _Part(
        mm.dry_mass,
        mm.x_center,
        mm.dry_mass * mm.radius**2,
        mm.dry_mass * (mm.radius**2 / 2 + mm.length**2 / 12),
    )
    base = _combine([_Part(struct.mass_kg, struct.cg_m, struct.ixx, struct.iyy), casing])
    mp = np.asarray(propellant_kg, dtype=float)
    m = base.mass_kg + mp
    xc = (base.mass_kg * base.cg_m + mp * mm.x_center) / m
    ixx = base.ixx + mp * mm.radius**2 / 2
    iyy = (
        base.iyy
        + base.mass_kg * (base.cg_m - xc) ** 2
        + mp * (3 * mm.radius**2 + mm.length**2) / 12
        + mp * (mm.x_center - xc) ** 2
    )
    return np.column_stack([m, xc, ixx, iyy])


def _liquid_properties(vehicle: Vehicle, full: bool) -> MassProperties:
    dry = dry_mass_properties(vehicle)
    arrays = engine_arrays(vehicle.engine, dry.mass_kg, dry.cg_m, dry.ixx, dry.iyy)
    y = np.zeros(13 + N_ENGINE_STATES)
    y[13:] = arrays.y0
    if not full:
        y[13:15] = 0.0
    out = np.empty(4)
    liquid_mass_properties(y, arrays.eng, arrays.tanks, out, np.empty(8))
    return MassProperties(*map(float, out))


def liftoff_mass_properties(vehicle: Vehicle) -> MassProperties:
    """Mass properties with a full motor or full tanks (t = 0)."""
    if vehicle.engine is not None:
        return _liquid_properties(vehicle, True)
    mp = motor_mass(vehicle).propellant_mass
    row = mass_properties(vehicle, np.array([mp]))[0]
    return MassProperties(*map(float, row))


def burnout_mass_properties(vehicle: Vehicle) -> MassProperties:
    """Mass properties with the propellant spent."""
    if vehicle.engine is not None:
        return _liquid_properties(vehicle, False)
    row = mass_properties(vehicle, np.array([0.0]))[0]
    return MassProperties(*map(float, row))
