"""Viscous cross-flow ("body lift") normal force of the body at incidence.

Linear theory (barrowman.py, supersonic/) gives the body only the potential lift CNα·α, which
vanishes on a cylinder. A real body at incidence also carries the cross-flow drag of its
planform (Allen & Perkins, NACA TR 1048, 1951): the term the thesis's Barrowman model and RASAero
II's linear CNα leave out. As in Jorgensen's method (NASA TR R-474, 1977, Eq. 2.12):

    C_N,cf = η·C_dn·(A_plan/A_ref)·sin²α,

acting at the centroid of the planform A_plan = ∫ 2r dx. C_dn is a circular cylinder's
cross-flow drag coefficient and η the drag of a finite cylinder in cross flow over that of an
infinite one; both depend on the cross-flow Mach number M_n = M·sin α (Eq. 2.3), η also on the
body's fineness l/d. Jorgensen's prescription, as used here (:func:`crossflow_coefficient`):

- M_n → 0: C_dn = 1.2 (subcritical cross-flow Reynolds number) and η(l/d) of his Fig. 4 (0.61 at
  l/d 4, 0.75 at 20), measured at very low Mach numbers;
- M_n 0.4–1.6: his Fig. 5, η·C_dn back-computed from the measured normal force of two bodies of
  fineness 10 and 12 at 45–60° (he offers it "in lieu of better information"): it rises to
  1.5–1.6 near M_n = 1, where a two-dimensional cylinder's C_dn peaks near 2;
- M_n > 1.6: η = 1 ("probably can be assumed to be unity") times Fig. 1's supersonic C_dn,
  falling to 1.27 at M_n 4.8 (held beyond, near the modified-Newtonian 1.23).

A body of another fineness keeps its own η(l/d) at M_n = 0; the ratio to Fig. 5's bodies fades
linearly to nil at M_n = 0.8, where Jorgensen's η reaches 0.98–0.99 and the length no longer
counts (his Fig. 6) — a judgement, kept simple. The flight's hot path carries this as C_N,cf/sin²α
at M_n = 0 times a ratio tabulated on a uniform M_n grid (:func:`crossflow_ratio_table`).

The file's ``aerodynamics.crossflow_k`` replaces η·C_dn by a fixed K at every Mach number
(OpenRocket's body lift, after Galejs 1999, uses K = 1.1, :data:`GALEJS_K`; 0 switches it off).

It grows with α², so it is nil at the small angles of a well-behaved flight and large in
weathercocking off the rail, where it adds normal force ahead of the fins and so *reduces* the
stability margin the linear CP promises. Measured: against the Arcas Robin wind-tunnel models
(tests/data/wind_tunnel, l/d 18.2 and 23.8: η·C_dn = 0.89 and 0.92 at low M_n) the fins-off
slopes fitted over ±4° exceed the potential-flow body lift by 0.5–1.5 per radian, the size of
this term over that range; and at 6–21° and Mach 1.5–4.63 (M_n up to 1.6) the Mach-dependent
coefficient is what brings the bodies' normal force from 17–24 % low on average to within a few
per cent (high_alpha_validation.py).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .geometry import body_radius

if TYPE_CHECKING:  # pragma: no cover
    from ..vehicle.schema import Vehicle

__all__ = [
    "CROSSFLOW_DRAG",
    "CROSSFLOW_MACH_STEP",
    "GALEJS_K",
    "N_CROSSFLOW_MACH",
    "Crossflow",
    "body_crossflow",
    "body_planform",
    "crossflow_coefficient",
    "crossflow_eta",
    "crossflow_factor",
    "crossflow_ratio_table",
    "ratio_at",
]

GALEJS_K = 1.1
"""Cross-flow coefficient K of the body lift correction (Galejs 1999; OpenRocket) [-]."""

CROSSFLOW_DRAG = 1.2
"""C_dn of a circular cylinder in subcritical cross flow at low cross-flow Mach number
(Jorgensen 1977, p. 15 and Fig. 1) [-]."""

# η against fineness l/d at low cross-flow Mach number: Jorgensen (NASA TR R-474) Fig. 4, as
# digitised and fitted by the AeroSandbox project (studies/FuselageJorgensenEtaFitting, MIT
# licence); the fit evaluated here.
_ETA_FINENESS = np.array([2.0, 4.0, 6.0, 8.0, 10.0, 12.0, 15.0, 20.0, 25.0, 30.0, 40.0, 50.0])
_ETA = np.array(
    [0.572, 0.608, 0.638, 0.663, 0.683, 0.701, 0.724, 0.753, 0.775, 0.792, 0.818, 0.836]
)


# η·C_dn against the cross-flow Mach number M_n for Jorgensen's bodies of fineness 10 and 12:
# readings of NASA TR R-474 published by the hpr-sim project (github.com/nrdptel/hpr-sim,
# crates/hpr-aero/src/crossflow.rs, read by hand from the page images, ±0.01): at 0, η(10…12) of
# Fig. 4 times 1.2; at 0.4, Fig. 6's η (0.717) times Fig. 1's C_dn (1.271); 0.5–1.6, Fig. 5's
# faired η·C_dn; from 1.8, η = 1 times Fig. 1's supersonic C_dn (held past 4.8).
_MN = np.array(
    [0.0, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.4, 1.6, 1.8, 2.0, 2.4, 2.8, 3.2, 3.6]
    + [4.0, 4.4, 4.8]
)
_ETA_REF = 0.692  # η(l/d) of Fig. 4 for Jorgensen's two bodies, l/d 10 and 12 (mean)
_ETA_CDN = np.array(
    [_ETA_REF * CROSSFLOW_DRAG, 0.911, 1.08, 1.20, 1.33, 1.52, 1.55, 1.52, 1.63, 1.61, 1.51]
    + [1.46, 1.44, 1.403, 1.363, 1.336, 1.320, 1.305, 1.285, 1.272, 1.266]
)
_LENGTH_FADE_MN = 0.8  # where the body's own η(l/d) stops counting (Fig. 6: η 0.98–0.99)

CROSSFLOW_MACH_STEP = 0.1
"""Spacing of the cross-flow Mach grid of :func:`crossflow_ratio_table` [-]."""
N_CROSSFLOW_MACH = 49
"""Points of that grid (M_n 0 to 4.8; the ratio is held beyond)."""


def crossflow_eta(fineness: float) -> float:
    """η(l/d) [-]: cross-flow drag of a finite cylinder of fineness l/d over the infinite one's
    at low cross-flow Mach number (Jorgensen 1977, Fig. 4), linear in the table, held at its ends
    outside 2–50."""
    return float(np.interp(fineness, _ETA_FINENESS, _ETA))


def crossflow_coefficient(fineness: float, crossflow_mach: ArrayLike) -> np.ndarray:
    """Jorgensen's η·C_dn [-] for a body of fineness l/d at cross-flow Mach number(s)
    M_n = M·sin α (module docstring): Fig. 5 / Fig. 1 of NASA TR R-474, the body's own η(l/d)
    counting fully at M_n = 0 and not at all from M_n = 0.8. Linear in the table, held past
    M_n 4.8."""
    mn = np.abs(np.asarray(crossflow_mach, dtype=float))
    own = crossflow_eta(fineness) / _ETA_REF - 1.0
    fade = np.clip(1.0 - mn / _LENGTH_FADE_MN, 0.0, 1.0)
    return np.interp(mn, _MN, _ETA_CDN) * (1.0 + own * fade)


def ratio_at(ratio: tuple[float, ...], crossflow_mach: ArrayLike) -> np.ndarray:
    """A ratio table of :func:`crossflow_ratio_table` read at cross-flow Mach number(s) M_n [-]:
    linear between its grid points (spacing :data:`CROSSFLOW_MACH_STEP`), held past the last."""
    grid = CROSSFLOW_MACH_STEP * np.arange(len(ratio))
    return np.interp(np.abs(np.asarray(crossflow_mach, dtype=float)), grid, ratio)


@dataclass(frozen=True)
class Crossflow:
    """``k``: C_N,cf / sin²α [-] on A_ref at cross-flow Mach number 0; ``x_m``: where it acts
    (planform centroid) [m aft of the nose tip]; ``planform_m2``: A_plan [m²]; ``ratio``: the
    coefficient at M_n = i·:data:`CROSSFLOW_MACH_STEP` over its M_n = 0 value
    (:func:`crossflow_ratio_table`)."""

    k: float
    x_m: float
    planform_m2: float
    ratio: tuple[float, ...] = (1.0,) * N_CROSSFLOW_MACH

    def ratio_at(self, crossflow_mach: ArrayLike) -> np.ndarray:
        """The tabulated ratio at M_n [-] (:func:`ratio_at`)."""
        return ratio_at(self.ratio, crossflow_mach)

    def normal_force(self, alpha_rad: float | np.ndarray, mach: float = 0.0) -> np.ndarray:
        """C_N,cf at incidence α [rad] and free-stream Mach ``mach``, odd in α:
        k·r(M·|sin α|)·sin α·|sin α|."""
        s = np.sin(np.asarray(alpha_rad, dtype=float))
        return self.k * self.ratio_at(mach * np.abs(s)) * s * np.abs(s)


def body_planform(vehicle: Vehicle, n: int = 4001) -> tuple[float, float]:
    """Planform area A_plan = ∫ 2r dx [m²] of the body (nose tip to aft end) and its centroid
    [m aft of the nose tip], by the trapezoidal rule on ``n`` stations."""
    x = np.linspace(0.0, vehicle.length_m, n)
    w = 2.0 * body_radius(vehicle, x)
    area = float(np.trapezoid(w, x))
    return area, float(np.trapezoid(w * x, x)) / area


def crossflow_factor(vehicle: Vehicle, crossflow_mach: float = 0.0) -> float:
    """The multiplier of A_plan/A_ref·sin²α [-] at cross-flow Mach number M_n: the file's
    ``aerodynamics.crossflow_k`` when set (at every M_n), else Jorgensen's η·C_dn
    (:func:`crossflow_coefficient`) with l/d = body length over reference diameter."""
    k = vehicle.aerodynamics.crossflow_k
    if k is not None:
        return float(k)
    fineness = vehicle.length_m / vehicle.reference_diameter_m
    return float(crossflow_coefficient(fineness, crossflow_mach))


def crossflow_ratio_table(vehicle: Vehicle) -> tuple[float, ...]:
    """:func:`crossflow_factor` on the uniform grid M_n = 0, 0.1, … 4.8 over its value at
    M_n = 0 [-] (all ones for a fixed K, or where the term is off)."""
    base = crossflow_factor(vehicle)
    if vehicle.aerodynamics.crossflow_k is not None or base <= 0.0:
        return (1.0,) * N_CROSSFLOW_MACH
    fineness = vehicle.length_m / vehicle.reference_diameter_m
    grid = CROSSFLOW_MACH_STEP * np.arange(N_CROSSFLOW_MACH)
    return tuple(float(v) for v in crossflow_coefficient(fineness, grid) / base)


def body_crossflow(vehicle: Vehicle) -> Crossflow:
    """The vehicle's cross-flow term (:func:`crossflow_factor`; a file's ``crossflow_k`` of 0
    switches it off)."""
    area, xc = body_planform(vehicle)
    d = vehicle.reference_diameter_m
    k = crossflow_factor(vehicle) * area / (math.pi * d * d / 4.0)
    return Crossflow(k, xc, area, crossflow_ratio_table(vehicle))
