"""Viscous cross-flow ("body lift") normal force of the body at incidence.

Linear theory (barrowman.py, supersonic/) gives the body only the potential lift CNα·α, which
vanishes on a cylinder. A real body at incidence also carries the cross-flow drag of its
planform (Allen & Perkins, NACA TR 1048, 1951): the term the thesis's Barrowman model and RASAero
II's linear CNα leave out. As in Jorgensen's method (NASA TR R-474, 1977, Eq. 1):

    C_N,cf = η·C_dc·(A_plan/A_ref)·sin²α,

acting at the centroid of the planform A_plan = ∫ 2r dx. C_dc = 1.2 is the cross-flow drag
coefficient of a circular cylinder at subcritical cross-flow Reynolds number and cross-flow Mach
number M·sin α below about 0.4 (Jorgensen's Fig. 4), which covers the incidence of a flight. η,
the drag of a finite cylinder in cross flow over that of an infinite one, grows with the body's
fineness l/d (0.61 at 4, 0.75 at 20; Jorgensen's Fig. 3, after Allen & Perkins). The file's
``aerodynamics.crossflow_k`` replaces η·C_dc by a fixed K (OpenRocket's body lift correction,
after Galejs 1999, uses K = 1.1, :data:`GALEJS_K`; 0 switches the term off).

It grows with α², so it is nil at the small angles of a well-behaved flight and large in
weathercocking off the rail, where it adds normal force ahead of the fins and so *reduces* the
stability margin the linear CP promises. Measured: against the Arcas Robin wind-tunnel models
(tests/data/wind_tunnel, l/d 18.2 and 23.8: η·C_dc = 0.89 and 0.92) the fins-off slopes fitted
over ±4° exceed the potential-flow body lift by 0.5–1.5 per radian, the size of this term over
that range; K = 1.1 over-predicts them more.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .geometry import body_radius

if TYPE_CHECKING:  # pragma: no cover
    from ..vehicle import Vehicle

__all__ = [
    "CROSSFLOW_DRAG",
    "GALEJS_K",
    "Crossflow",
    "body_crossflow",
    "body_planform",
    "crossflow_eta",
    "crossflow_factor",
]

GALEJS_K = 1.1
"""Cross-flow coefficient K of the body lift correction (Galejs 1999; OpenRocket) [-]."""

CROSSFLOW_DRAG = 1.2
"""C_dc of a circular cylinder in subcritical cross flow (Jorgensen 1977, Fig. 4) [-]."""

# η against fineness l/d: Jorgensen (NASA TR R-474) Fig. 3, as digitised and fitted by the
# AeroSandbox project (studies/FuselageJorgensenEtaFitting, MIT licence); the fit evaluated here.
_ETA_FINENESS = np.array([2.0, 4.0, 6.0, 8.0, 10.0, 12.0, 15.0, 20.0, 25.0, 30.0, 40.0, 50.0])
_ETA = np.array(
    [0.572, 0.608, 0.638, 0.663, 0.683, 0.701, 0.724, 0.753, 0.775, 0.792, 0.818, 0.836]
)


def crossflow_eta(fineness: float) -> float:
    """η(l/d) [-]: cross-flow drag of a finite cylinder of fineness l/d over the infinite one's
    (Jorgensen 1977, Fig. 3), linear in the table, held at its ends outside 2–50."""
    return float(np.interp(fineness, _ETA_FINENESS, _ETA))


@dataclass(frozen=True)
class Crossflow:
    """``k``: C_N,cf / sin²α [-] on A_ref; ``x_m``: where it acts (planform centroid) [m aft of
    the nose tip]; ``planform_m2``: A_plan [m²]."""

    k: float
    x_m: float
    planform_m2: float

    def normal_force(self, alpha_rad: float | np.ndarray) -> np.ndarray:
        """C_N,cf at incidence α [rad], odd in α: k·sin α·|sin α|."""
        s = np.sin(np.asarray(alpha_rad, dtype=float))
        return self.k * s * np.abs(s)


def body_planform(vehicle: Vehicle, n: int = 4001) -> tuple[float, float]:
    """Planform area A_plan = ∫ 2r dx [m²] of the body (nose tip to aft end) and its centroid
    [m aft of the nose tip], by the trapezoidal rule on ``n`` stations."""
    x = np.linspace(0.0, vehicle.length_m, n)
    w = 2.0 * body_radius(vehicle, x)
    area = float(np.trapezoid(w, x))
    return area, float(np.trapezoid(w * x, x)) / area


def crossflow_factor(vehicle: Vehicle) -> float:
    """The multiplier of A_plan/A_ref·sin²α [-]: the file's ``aerodynamics.crossflow_k`` when set,
    else Jorgensen's η(l/d)·C_dc with l/d = body length over reference diameter."""
    k = vehicle.aerodynamics.crossflow_k
    if k is not None:
        return float(k)
    return crossflow_eta(vehicle.length_m / vehicle.reference_diameter_m) * CROSSFLOW_DRAG


def body_crossflow(vehicle: Vehicle) -> Crossflow:
    """The vehicle's cross-flow term (:func:`crossflow_factor`; a file's ``crossflow_k`` of 0
    switches it off)."""
    area, xc = body_planform(vehicle)
    d = vehicle.reference_diameter_m
    k = crossflow_factor(vehicle) * area / (math.pi * d * d / 4.0)
    return Crossflow(k, xc, area)
