"""Vehicle files: the schema (``schema``), the physical cross-field checks (``checks``) and
loading (``load``), in that order of imports: the schema imports no physics, the physics that
reads a vehicle (aerodynamic geometry, mass properties, engine checks) imports only the schema,
and the checks and the loader sit on top. The public names are re-exported here:
``from sim_core.vehicle import Vehicle, VehicleError, load_vehicle, vehicle_from_dict``.
"""

from .load import load_vehicle, vehicle_from_dict
from .schema import (
    KARMAN_LINE_M,
    Aerodynamics,
    BodyTube,
    Component,
    FinSet,
    LandingZone,
    MassOverride,
    Mission,
    Motor,
    Nose,
    Parachute,
    PointMass,
    Rail,
    Site,
    Transition,
    Vehicle,
    VehicleError,
)

__all__ = [
    "KARMAN_LINE_M",
    "Aerodynamics",
    "BodyTube",
    "Component",
    "FinSet",
    "LandingZone",
    "MassOverride",
    "Mission",
    "Motor",
    "Nose",
    "Parachute",
    "PointMass",
    "Rail",
    "Site",
    "Transition",
    "Vehicle",
    "VehicleError",
    "load_vehicle",
    "vehicle_from_dict",
]
