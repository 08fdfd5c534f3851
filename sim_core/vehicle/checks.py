"""Cross-field checks of a vehicle that need its physics: motor masses against the motor file,
engine feasibility, components and masses inside the airframe, the CG at lift-off.

They run on a vehicle the schema (:mod:`sim_core.vehicle.schema`) accepted and whose motor file
was read (:mod:`sim_core.vehicle.load`), and raise :class:`VehicleError` naming the fields.
"""

from __future__ import annotations

from ..flight.mass import liftoff_mass_properties
from ..propulsion.engine_checks import check_engine
from .schema import Vehicle, VehicleError


def check_physical(vehicle: Vehicle, source: str | None = None) -> None:
    """Raise :class:`VehicleError` (``source``: the file named in its message) listing every
    impossible combination of fields: motor masses the file does not give, an impossible
    engine, a motor, fin set or point mass behind the aft end, two parachutes at apogee, then a
    lift-off CG outside the airframe (computed only when the rest holds)."""
    errors: list[tuple[str, str]] = []
    if vehicle.engine is not None:
        errors.extend(check_engine(vehicle))
    motor, curve = vehicle.motor, vehicle.thrust_curve
    if motor is None:
        pass
    elif motor.propellant_mass is None and curve.propellant_mass_kg is None:
        errors.append(
            ("motor.propellant_mass", "required: the motor file gives no propellant mass")
        )
    if motor is not None and motor.dry_mass is None and curve.total_mass_kg is None:
        errors.append(("motor.dry_mass", "required: the motor file gives no total mass"))
    if motor is not None and motor.position > vehicle.length_m + 0.5:
        errors.append(
            (
                "motor.position",
                f"aft end {motor.position:.3f} m is behind the vehicle "
                f"(length {vehicle.length_m:.3f} m)",
            )
        )
    for i, c in enumerate(vehicle.components):
        if c.type == "fins":
            le, te = vehicle.stations()[i]
            if te > vehicle.length_m + 1e-9:
                errors.append(
                    (
                        f"components[{i}] (fins).position",
                        f"fin trailing edge at {te:.3f} m is behind the aft end "
                        f"({vehicle.length_m:.3f} m)",
                    )
                )
    for i, p in enumerate(vehicle.point_masses):
        if p.position > vehicle.length_m:
            errors.append(
                (
                    f"point_masses[{i}].position",
                    f"{p.position:.3f} m is behind the aft end ({vehicle.length_m:.3f} m)",
                )
            )
    for i, ch in enumerate(vehicle.parachutes):
        if ch.trigger == "apogee" and any(o.trigger == "apogee" for o in vehicle.parachutes[:i]):
            errors.append((f"parachutes[{i}].trigger", "only one parachute can deploy at apogee"))
    if errors:
        raise VehicleError(errors, source)
    props = liftoff_mass_properties(vehicle)
    if not (0.0 < props.cg_m < vehicle.length_m):
        where = "mass_override.cg" if vehicle.mass_override else "components"
        raise VehicleError(
            [
                (
                    where,
                    f"the centre of gravity at lift-off ({props.cg_m:.3f} m from the tip) lies "
                    f"outside the airframe (0 to {vehicle.length_m:.3f} m)",
                )
            ],
            source,
        )
