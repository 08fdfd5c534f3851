"""Body-of-revolution geometry: nose profiles, radius along the vehicle, shell properties.

Profiles (x from the tip, R base radius, L length):
- conical  r = R x/L
- ogive    tangent ogive, ρ = (R² + L²)/(2R), r = √(ρ² − (L − x)²) + R − ρ
- haack    θ = acos(1 − 2x/L), r = (R/√π)·√(θ − sin 2θ/2 + C sin³θ); von Kármán is C = 0
- power    r = R (x/L)^n
- elliptical r = R √(1 − (1 − x/L)²)
- custom   piecewise-linear through the file's (x, r) points
A blunt tip of radius r_n replaces the profile by a spherical cap where the cap is wider.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    # Annotations only: importing the schema at run time would first run
    # sim_core/vehicle/__init__.py, whose loader imports the checks that import this module.
    from ..vehicle.schema import Nose, Vehicle


def nose_radius(nose: Nose, x: np.ndarray | float) -> np.ndarray:
    """Radius [m] of the nose at distance x [m] from its tip (array in, array out)."""
    x = np.clip(np.asarray(x, dtype=float), 0.0, nose.length)
    L, R = nose.length, nose.diameter / 2
    shape = nose.shape
    if shape == "conical":
        r = R * x / L
    elif shape == "ogive":
        rho = (R * R + L * L) / (2 * R)
        r = np.sqrt(np.maximum(rho * rho - (L - x) ** 2, 0.0)) + R - rho
    elif shape in ("von_karman", "haack"):
        c = 0.0 if shape == "von_karman" else nose.haack_c
        theta = np.arccos(np.clip(1 - 2 * x / L, -1.0, 1.0))
        r = (
            R
            / math.sqrt(math.pi)
            * np.sqrt(np.maximum(theta - np.sin(2 * theta) / 2 + c * np.sin(theta) ** 3, 0.0))
        )
    elif shape == "power":
        r = R * (x / L) ** nose.power
    elif shape == "elliptical":
        r = R * np.sqrt(np.maximum(1 - (1 - x / L) ** 2, 0.0))
    else:  # custom
        px = np.array([p[0] for p in nose.profile])
        pr = np.array([p[1] for p in nose.profile])
        r = np.interp(x, px, pr)
    if nose.tip_radius > 0:
        rn = nose.tip_radius
        cap = np.sqrt(np.maximum(2 * rn * x - x * x, 0.0))
        r = np.where(x < rn, np.maximum(r, cap), r)
    return r


def body_radius(vehicle: Vehicle, x: float | np.ndarray) -> np.ndarray:
    """Radius [m] of the stacked body at stations x [m] aft of the nose tip (0 outside)."""
    x = np.asarray(x, dtype=float)
    r = np.zeros_like(x)
    for c, (x0, x1) in zip(vehicle.components, vehicle.stations(), strict=True):
        if c.type == "fins":
            continue
        inside = (x >= x0) & (x <= x1)
        local = x - x0
        if c.type == "nose":
            r = np.where(inside, nose_radius(c, local), r)
        elif c.type == "body":
            r = np.where(inside, c.diameter / 2, r)
        else:
            rr = c.fore_diameter / 2 + (c.aft_diameter - c.fore_diameter) / 2 * local / c.length
            r = np.where(inside, rr, r)
    return r


def profile(component, n: int = 201) -> tuple[np.ndarray, np.ndarray]:
    """(x, r) samples of a body component's outline, x from its fore end [m]."""
    x = np.linspace(0.0, component.length, n)
    if component.type == "nose":
        return x, nose_radius(component, x)
    if component.type == "body":
        return x, np.full_like(x, component.diameter / 2)
    r0, r1 = component.fore_diameter / 2, component.aft_diameter / 2
    return x, r0 + (r1 - r0) * x / component.length


def shell_properties(x: np.ndarray, r: np.ndarray) -> tuple[float, float, float, float, float]:
    """Thin-shell surface of revolution through (x, r): wetted area [m²], volume [m³], and for a
    unit-mass shell its centroid x [m], Ixx and Iyy about the centroid [m²·(kg/kg)]."""
    dx = np.diff(x)
    dr = np.diff(r)
    rm = 0.5 * (r[1:] + r[:-1])
    xm = 0.5 * (x[1:] + x[:-1])
    ds = np.sqrt(dx * dx + dr * dr)
    dA = 2 * math.pi * rm * ds
    area = float(dA.sum())
    volume = float(np.sum(math.pi * dx * (r[1:] ** 2 + r[1:] * r[:-1] + r[:-1] ** 2) / 3))
    if area <= 0:
        return 0.0, volume, float(x.mean()), 0.0, 0.0
    w = dA / area
    xc = float(np.sum(w * xm))
    ixx = float(np.sum(w * rm * rm))
    iyy = float(np.sum(w * (0.5 * rm * rm + (xm - xc) ** 2)))
    return area, volume, xc, ixx, iyy


def fin_planform(fins) -> dict[str, float]:
    """Trapezoidal fin planform of one fin: area [m²], mean aerodynamic chord [m], its leading
    edge x from the root leading edge [m] and span station y from the root [m], mid-chord
    sweep length L_F [m] (Barrowman), and the planform centroid (x from the root LE, y) [m]."""
    cr, ct, s, xt = fins.root_chord, fins.tip_chord, fins.span, fins.sweep
    area = 0.5 * (cr + ct) * s
    mac = (2.0 / 3.0) * (cr + ct - cr * ct / (cr + ct)) if cr + ct > 0 else 0.0
    y_mac = s / 3 * (cr + 2 * ct) / (cr + ct)
    x_mac = xt * y_mac / s
    lf = math.sqrt(s * s + (xt + 0.5 * ct - 0.5 * cr) ** 2)
    # Centroid of the trapezoid (area-weighted strips).
    y_c = y_mac
    x_c = (cr * cr + cr * ct + ct * ct + xt * (cr + 2 * ct)) / (3 * (cr + ct))
    return dict(area=area, mac=mac, x_mac=x_mac, y_mac=y_mac, lf=lf, x_c=x_c, y_c=y_c)
