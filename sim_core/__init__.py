"""Karman flight core: ``from sim_core import load_vehicle, fly``."""

from ._cache import configure_numba_cache

configure_numba_cache()

# ruff: noqa: E402  (the cache must be configured before numba compiles anything)

from .atmosphere.environment import Environment
from .flight.result import FlightResult
from .flight.simulate import FlightOptions, FlightOptionsError, fly
from .vehicle import VehicleError, load_vehicle, vehicle_from_dict

__version__ = "0.1.0"
__all__ = [
    "Environment",
    "FlightOptions",
    "FlightOptionsError",
    "FlightResult",
    "VehicleError",
    "fly",
    "load_vehicle",
    "vehicle_from_dict",
    "__version__",
]
