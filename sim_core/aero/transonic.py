"""Normal force, centre of pressure and roll from Mach 0 to 6: subsonic Barrowman below
``M_LO``, the supersonic models above ``M_HI``, and a C¹ transonic bridge between them.

Transonic band (item 6). Neither linear subsonic theory (Prandtl–Glauert singular at M 1) nor the
supersonic methods (attached shocks, supersonic strip theory, β > 0) hold near Mach 1, so every
coefficient is bridged from M_LO = 0.8 (where barrowman.py stops its compressibility factor) by
the cubic Hermite polynomial that matches the value *and* the Mach slope of each side at its end.
The drag terms (drag.py) join the supersonic laws at M_HI = 1.2, where the thesis starts its
supersonic methods. The normal force and roll join them only at M_HI_NORMAL = 1.5 (OpenRocket's
fin model also switches to supersonic theory at 1.5): supersonic strip theory's 4/β is far above
the measured lift of low aspect-ratio fins just above Mach 1. The Arcas Robin wind-tunnel models
(tests/data/wind_tunnel) carry 15.4 per radian at Mach 1.2, where a bridge ending at 1.2 gave
29–31, and 13.4 at Mach 1.5, where strip theory still gives 17.8 (Pitts interference). The end
slopes are one-sided, second-order finite differences of each model at its own end, so the
result is continuous in value and slope everywhere, the subsonic values below M_LO are exactly
Barrowman's and the supersonic ones above the band exactly the supersonic model's. Blended
quantities are the linear ones per component — CNα_i, CNα_i·x_i and CNα_i·x_i² — so that the
centre of pressure Σ CNα_i x_i / Σ CNα_i is a ratio of two C¹ functions with a positive
denominator: it cannot spike.

Supersonic vehicle assembly (:func:`supersonic_parts`): body components from
:func:`supersonic.body_supersonic` (the nose, tubes and transitions each carry the lift of their
own stretch of outline); each fin set from :func:`supersonic.fin_supersonic` as
(N/2)·[K_W(B)·CNα_1 + CNα_B(W)] (N/2 = Σ sin² of the fin dihedral angles for 3 or 4 fins), where
the carry-over CNα_B(W) blends the planar supersonic value of :func:`interference.
carryover_supersonic` and the slender-body K_B(W)·CNα_1 by :func:`interference.carryover_weight`
(Eq. 3.148, smoothed). The interference option "barrowman" keeps 1 + r/(s + r) on the fins and no
separate carry-over at all speeds. Roll: N times the one-fin strip-theory values (no body
interference, as subsonic). Fins whose root runs onto a transition take the body radius at mid
root chord (as barrowman.py) and the length behind their trailing edge as afterbody.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .barrowman import (
    TRANSONIC_LIMIT_MACH,
    cached_per_vehicle,
    component_coefficients,
    fin_interference_factor,
    roll_coefficients,
    roll_forcing,
)
from .geometry import body_radius, fin_planform
from .interference import (
    carryover_supersonic,
    carryover_weight,
    k_body_wing,
    k_wing_body,
    radius_ratio,
    roll_factors,
)
from .supersonic import body_supersonic, fin_supersonic

if TYPE_CHECKING:  # pragma: no cover
    from collections.abc import Callable

    from ..vehicle.schema import Vehicle

__all__ = [
    "M_HI",
    "M_HI_NORMAL",
    "M_LO",
    "NormalForceParts",
    "blend",
    "hermite_bridge",
    "normal_force_parts",
    "subsonic_parts",
    "supersonic_parts",
]

Array = NDArray[np.float64]
M_LO = TRANSONIC_LIMIT_MACH
"""Upper end of the subsonic model [-]."""
M_HI = 1.2
"""Lower end of the supersonic drag laws [-]."""
M_HI_NORMAL = 1.5
"""Lower end of the supersonic normal-force and roll models [-]."""
_H_SUB = 1e-4  # finite-difference steps for the end slopes
_H_SUP = 1e-3


def hermite_bridge(
    mach: ArrayLike, m0: float, m1: float, f0: Array, d0: Array, f1: Array, d1: Array
) -> Array:
    """Cubic Hermite through (m0, f0, slope d0) and (m1, f1, slope d1), evaluated at ``mach``
    (last axis of the result; f and d broadcast against it with a trailing Mach axis)."""
    h = m1 - m0
    t = (np.asarray(mach, dtype=float) - m0) / h
    h00, h10 = 2 * t**3 - 3 * t**2 + 1, t**3 - 2 * t**2 + t
    h01, h11 = -2 * t**3 + 3 * t**2, t**3 - t**2
    e = np.newaxis
    return h00 * f0[..., e] + h10 * h * d0[..., e] + h01 * f1[..., e] + h11 * h * d1[..., e]


def blend(
    mach: ArrayLike,
    sub: Callable[[Array], Array],
    sup: Callable[[Array], Array],
    ends: tuple[Array, Array, Array, Array] | None = None,
    m_lo: float = M_LO,
    m_hi: float = M_HI,
) -> Array:
    """A coefficient over the whole Mach range: ``sub(m)`` for m ≤ m_lo, ``sup(m)`` for m ≥ m_hi
    and :func:`hermite_bridge` between. ``sub`` and ``sup`` take a 1-D Mach array and return
    arrays with Mach as the last axis. ``ends`` = (f_lo, slope_lo, f_hi, slope_hi) may be given
    (see :func:`band_ends`); otherwise they are computed here."""
    m = np.atleast_1d(np.asarray(mach, dtype=float))
    lo, hi = m <= m_lo, m >= m_hi
    mid = ~lo & ~hi
    parts: dict[str, Array] = {}
    if lo.any():
        parts["lo"] = sub(m[lo])
    if hi.any():
        parts["hi"] = sup(m[hi])
    if mid.any():
        f0, d0, f1, d1 = ends if ends is not None else band_ends(sub, sup, m_lo, m_hi)
        parts["mid"] = hermite_bridge(m[mid], m_lo, m_hi, f0, d0, f1, d1)
    sample = next(iter(parts.values()))
    out = np.zeros(sample.shape[:-1] + m.shape)
    for key, mask in (("lo", lo), ("hi", hi), ("mid", mid)):
        if key in parts:
            out[..., mask] = parts[key]
    return out


def band_ends(
    sub: Callable[[Array], Array],
    sup: Callable[[Array], Array],
    m_lo: float = M_LO,
    m_hi: float = M_HI,
) -> tuple[Array, Array, Array, Array]:
    """(value, slope) of ``sub`` at m_lo from the left and of ``sup`` at m_hi from the right
    (one-sided second-order differences: each model is only evaluated inside its own range)."""
    a = sub(np.array([m_lo - 2 * _H_SUB, m_lo - _H_SUB, m_lo]))
    b = sup(np.array([m_hi, m_hi + _H_SUP, m_hi + 2 * _H_SUP]))
    d0 = (3 * a[..., 2] - 4 * a[..., 1] + a[..., 0]) / (2 * _H_SUB)
    d1 = (-3 * b[..., 0] + 4 * b[..., 1] - b[..., 2]) / (2 * _H_SUP)
    return a[..., 2], d0, b[..., 0], d1


# --- per-component normal force and roll -----------------------------------------------------


@dataclass(frozen=True)
class NormalForceParts:
    """Per component of ``vehicle.components`` (rows) and Mach (columns): CNα_i [1/rad on
    A_ref], CNα_i·x_i [m] and CNα_i·x_i² [m²] (x from the nose tip); and per Mach the roll
    forcing derivative C_lδ [per rad of cant], the forcing at the file's cant C_l [-] and the
    roll damping C_lp [per unit p·d/(2V), negative]."""

    cn_alpha: Array
    cn_x: Array
    cn_xx: Array
    cl_delta: Array
    cl_cant: Array
    clp: Array

    def stacked(self) -> Array:
        return np.vstack(
            [self.cn_alpha, self.cn_x, self.cn_xx, self.cl_delta, self.cl_cant, self.clp]
        )

    @classmethod
    def unstack(cls, a: Array, n_comp: int) -> NormalForceParts:
        n = n_comp
        return cls(a[:n], a[n : 2 * n], a[2 * n : 3 * n], a[3 * n], a[3 * n + 1], a[3 * n + 2])


def subsonic_parts(vehicle: Vehicle, mach: Array) -> NormalForceParts:
    """Barrowman's per-component slopes at their component CPs and roll (barrowman.py)."""
    m = np.atleast_1d(np.asarray(mach, dtype=float))
    comps = component_coefficients(vehicle, m)
    cn = np.array([np.broadcast_to(c.cn_alpha, m.shape) for c in comps], dtype=float)
    x = np.array([c.cp_m for c in comps])[:, None]
    cld, clp = roll_coefficients(vehicle, m)
    forcing = roll_forcing(vehicle, m)
    full = np.broadcast_to
    return NormalForceParts(
        cn,
        cn * x,
        cn * x * x,
        full(cld, m.shape) + 0.0,
        full(forcing, m.shape) + 0.0,
        full(clp, m.shape) + 0.0,
    )


def supersonic_parts(vehicle: Vehicle, mach: Array) -> NormalForceParts:
    """Supersonic per-component slopes, moments and roll (module docstring); M > 1."""
    m = np.atleast_1d(np.asarray(mach, dtype=float))
    body = body_supersonic(vehicle, m)
    cn, cnx, cnxx = body.cn_alpha.copy(), body.cn_x.copy(), body.cn_xx.copy()
    cld = np.zeros_like(m)
    forcing = np.zeros_like(m)
    clp = np.zeros_like(m)
    d_ref = vehicle.reference_diameter_m
    a_ref = math.pi * d_ref * d_ref / 4.0
    option = vehicle.aerodynamics.interference
    for i, (c, (x0, x1)) in enumerate(zip(vehicle.components, vehicle.stations(), strict=True)):
        if c.type != "fins":
            continue
        r = float(body_radius(vehicle, x0 + 0.5 * c.root_chord))
        f = fin_supersonic(c, r, d_ref, m)
        half_n = 0.5 * c.count
        if option == "pitts":
            lam = radius_ratio(r, c.span)
            k_wb, k_bw = float(k_wing_body(lam)), float(k_body_wing(lam))
            pl = fin_planform(c)
            aspect = 2 * c.span**2 / pl["area"]
            cot_le = c.span / c.sweep if c.sweep > 0 else math.inf
            w = carryover_weight(m, aspect, c.tip_chord / c.root_chord, cot_le)
            area, first, second = carryover_supersonic(
                c.root_chord, 2 * r, max(vehicle.length_m - x1, 0.0), m
            )
            # Planar carry-over (moments about the root LE) against slender K_B(W) at the fin CP.
            k_root = f.root_loading
            cb = w * k_root * area / a_ref + (1 - w) * k_bw * f.cn_alpha
            cbx = w * k_root * first / a_ref + (1 - w) * k_bw * f.cn_x
            cbxx = w * k_root * second / a_ref + (1 - w) * k_bw * f.cn_xx
            fin_n, fin_x, fin_xx = k_wb * f.cn_alpha, k_wb * f.cn_x, k_wb * f.cn_xx
        else:
            k = fin_interference_factor(c, r, option)
            fin_n, fin_x, fin_xx = k * f.cn_alpha, k * f.cn_x, k * f.cn_xx
            cb = cbx = cbxx = np.zeros_like(m)
        n_tot = half_n * (fin_n + cb)
        x_tot = half_n * (fin_x + cbx)  # about the root LE
        xx_tot = half_n * (fin_xx + cbxx)
        cn[i] = n_tot
        cnx[i] = x_tot + x0 * n_tot
        cnxx[i] = xx_tot + 2 * x0 * x_tot + x0 * x0 * n_tot
        # Barrowman's roll interference, as subsonic
        k_t, k_r = roll_factors(r, c.span, c.tip_chord / c.root_chord)
        cld = cld + k_t * c.count * f.cl_delta
        forcing = forcing + k_t * c.count * f.cl_delta * math.radians(c.cant_deg)
        clp = clp + k_r * c.count * f.clp
    return NormalForceParts(cn, cnx, cnxx, cld, forcing, clp)


def _ends(vehicle: Vehicle) -> tuple[Array, Array, Array, Array]:
    n = len(vehicle.components)
    return (
        band_ends(
            lambda mm: subsonic_parts(vehicle, mm).stacked(),
            lambda mm: supersonic_parts(vehicle, mm).stacked(),
            M_LO,
            M_HI_NORMAL,
        )
        if n
        else (np.zeros(0),) * 4
    )


def normal_force_parts(vehicle: Vehicle, mach: ArrayLike) -> NormalForceParts:
    """Per-component normal force moments and roll over Mach 0–6 (module docstring), bridged
    over M_LO–M_HI_NORMAL; the band ends are computed once per vehicle."""
    m = np.atleast_1d(np.abs(np.asarray(mach, dtype=float)))
    n = len(vehicle.components)
    ends = None
    if np.any((m > M_LO) & (m < M_HI_NORMAL)):
        ends = cached_per_vehicle(vehicle, "transonic-ends", _ends)
    stacked = blend(
        m,
        lambda mm: subsonic_parts(vehicle, mm).stacked(),
        lambda mm: supersonic_parts(vehicle, mm).stacked(),
        ends,
        M_LO,
        M_HI_NORMAL,
    )
    return NormalForceParts.unstack(stacked, n)
