"""Karman flight core: ``from sim_core import load_vehicle, fly``.

The public names load on first use (PEP 562), so importing a light part of the package
(``sim_core.jsonsafe``, ``sim_core.limits``) does not load numba, scipy and the flight core.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from ._cache import configure_numba_cache

configure_numba_cache()  # before anything compiles: every import of sim_core passes here first

if TYPE_CHECKING:  # pragma: no cover
    from .atmosphere.environment import Environment
    from .flight.result import FlightResult
    from .flight.simulate import FlightOptions, FlightOptionsError, fly
    from .vehicle import VehicleError, load_vehicle, vehicle_from_dict

__version__ = "0.1.0"

#: Public name -> the module that defines it.
_EXPORTS = {
    "Environment": ".atmosphere.environment",
    "FlightResult": ".flight.result",
    "FlightOptions": ".flight.simulate",
    "FlightOptionsError": ".flight.simulate",
    "fly": ".flight.simulate",
    "VehicleError": ".vehicle",
    "load_vehicle": ".vehicle",
    "vehicle_from_dict": ".vehicle",
}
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


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(module, __name__), name)
    globals()[name] = value  # later lookups are plain attribute reads
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS))
