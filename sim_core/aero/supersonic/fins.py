"""Supersonic fins by Busemann strip theory with the tip Mach cone.

Busemann strip theory with the load from both surfaces (thesis Rose 2021 §3.1.8, Eq. 3.84–3.107).
Each surface panel of inclination ε to the chord carries C_p = C₁η + C₂η² + C₃η³ at incidence
η = ε ± α, so the lifting slope of a panel is 2(C₁ + 2C₂ε + 3C₃ε²) per radian (C₂ cancels for a
flat plate; for sections whose forward and aft faces match, the 4C₂ε terms cancel over the
chord). C₃ is the shock value ``c3_shock`` on faces compressed at zero incidence (ε > 0) and the
isentropic value on expanded faces: then the windward/leeward plate pressures are exact to third
order against oblique-shock and Prandtl–Meyer theory, where the classical isentropic C₃ on both
faces leaves an α³ error. The tip Mach cone (the region aft of the Mach line
x = x_tip + β(s − y) from the tip's leading edge) carries half the strip pressure (Barrowman
1967; exact in linear theory for a streamwise tip, where it gives CNα = (4/β)(1 − 1/(2βA)) per
unit area); the clipped panel areas and their moments are integrated exactly as polygons, so the
result is smooth in Mach. Strip theory assumes a supersonic leading edge; behind a subsonic one
(β·cot Γ_L < 1, swept fins at low supersonic Mach) it overestimates the load (4/β grows without
bound as M → 1), so the load is multiplied by the flat delta wing's linear-theory ratio
(:func:`subsonic_edge_factor`; Stewart 1946, Puckett 1946). Wave drag: Σ 2C_p(ε)·tan ε over the
faces, with the same tip-cone halving (Eq. 3.97, 3.102). The fin's CNα (tip-cone exact for
βA ≥ 2 with a streamwise tip), its centre of pressure, roll forcing C_lδ = Σ k·∫ρ dA/(A_ref d)
and damping C_lp = −2Σ k·∫ρ² dA/(A_ref d²) (ρ from the body axis, k the local ∂ΔC_p/∂α) come
from the same weighted polygon integrals.

Units (conventions as in barrowman.py): CNα per radian on A_ref = π d_ref²/4, moments about the
root leading edge in m and m², roll forcing per radian of cant and damping per unit p·d/(2V) on
A_ref·d_ref, fin dimensions in metres; γ = 1.4.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ..compressible import busemann
from .gas import _G1, GAMMA, Array

if TYPE_CHECKING:  # pragma: no cover
    from ...vehicle.schema import FinSet

__all__ = [
    "FinSupersonic",
    "busemann_arrays",
    "fin_supersonic",
    "strip_pressure_difference",
    "subsonic_edge_factor",
]


def _section_bands(section: str) -> list[tuple[float, float, float]]:
    """Chordwise bands (ξ_start, ξ_end, slope/(t/c)) of a fin section's upper surface: the
    surface inclination to the chord is slope·t/c. Rounded and square sections are flat plates
    here (their blunt edges are drag terms in drag.py); hexagonal has quarter-chord bevels like
    drag.py; the biconvex airfoil z = 2tξ(1−ξ) is split in 8 bands carrying the band's rms slope
    (so that ∫ε² is exact)."""
    if section == "double_wedge":
        return [(0.0, 0.5, 1.0), (0.5, 1.0, -1.0)]
    if section == "hexagonal":
        return [(0.0, 0.25, 2.0), (0.25, 0.75, 0.0), (0.75, 1.0, -2.0)]
    if section == "airfoil":
        edges = np.linspace(0.0, 1.0, 9)
        out = []
        for a, b in zip(edges[:-1], edges[1:], strict=True):
            ua, ub = 1 - 2 * a, 1 - 2 * b  # slope 2(1 − 2ξ): mean of its square over the band
            rms = 2.0 * math.sqrt((ua**3 - ub**3) / (3 * (ub - ua) * -1.0) if ua != ub else ua**2)
            out.append((float(a), float(b), math.copysign(rms, ua + ub)))
        return out
    return [(0.0, 1.0, 0.0)]


def _polygon_integrals(px: Array, py: Array) -> list[Array]:
    """∫1, ∫x, ∫y, ∫x², ∫y² over a closed polygon (vertices along the last axis, any order
    sense gives a signed result; repeated vertices contribute nothing)."""
    x1, y1 = np.roll(px, -1, axis=-1), np.roll(py, -1, axis=-1)
    c = px * y1 - x1 * py
    return [
        0.5 * c.sum(-1),
        ((px + x1) * c).sum(-1) / 6.0,
        ((py + y1) * c).sum(-1) / 6.0,
        ((px * px + px * x1 + x1 * x1) * c).sum(-1) / 12.0,
        ((py * py + py * y1 + y1 * y1) * c).sum(-1) / 12.0,
    ]


def _clip_integrals(vx: Array, vy: Array, h: Array) -> list[Array]:
    """Integrals of :func:`_polygon_integrals` over the part of the convex polygon (vx, vy) where
    the linear function h ≥ 0; ``h`` holds its vertex values, shape (..., n). Sutherland–Hodgman
    with a fixed two slots per edge; unused slots repeat the previous point (zero-length edges),
    so the result is exact and vectorised over the leading axes."""
    n = vx.size
    shape = h.shape[:-1]
    px, py, ok = [], [], []
    for i in range(n):
        j = (i + 1) % n
        hi, hj = h[..., i], h[..., j]
        cross = (hi >= 0) != (hj >= 0)
        t = np.where(cross, hi / np.where(cross, hi - hj, 1.0), 0.0)
        px += [vx[i] + t * (vx[j] - vx[i]), np.broadcast_to(vx[j], shape)]
        py += [vy[i] + t * (vy[j] - vy[i]), np.broadcast_to(vy[j], shape)]
        ok += [cross, hj >= 0]
    px, py, ok = np.stack(px, -1), np.stack(py, -1), np.stack(ok, -1)
    # Fill unused slots with the last used one before them (cyclically).
    last_x, last_y = np.zeros(shape), np.zeros(shape)
    for k in range(2 * n):
        last_x = np.where(ok[..., k], px[..., k], last_x)
        last_y = np.where(ok[..., k], py[..., k], last_y)
    for k in range(2 * n):
        px[..., k] = np.where(ok[..., k], px[..., k], last_x)
        py[..., k] = np.where(ok[..., k], py[..., k], last_y)
        last_x, last_y = px[..., k], py[..., k]
    return _polygon_integrals(px, py)


def busemann_arrays(mach: ArrayLike) -> tuple[Array, Array, Array, Array]:
    """Busemann C₁, C₂, C₃ (isentropic) and C₃,shock of :func:`compressible.busemann`,
    vectorised over Mach (same formulas; γ = 1.4)."""
    m2 = np.asarray(mach, dtype=float) ** 2
    b2 = m2 - 1.0
    b = np.sqrt(b2)
    k, g = 0.5 * _G1, GAMMA
    c1 = 2.0 / b
    c2 = ((g + 1.0) * m2 * m2 - 4.0 * b2) / (2.0 * b2 * b2)
    c3 = (
        2.0 * (1.0 + k * m2) * (k * m2**3 - 3.0 * k * m2 * m2 + 4.0 * k * m2 + 2.0)
        - 3.0 * g * m2 * (m2 - 2.0) * (1.0 + k * m2) * b2
        + g * g * m2 * m2 * b2 * b2
    ) / (3.0 * b**7)
    d = (g + 1.0) * m2 * m2 * ((5.0 - 3.0 * g) * m2 * m2 + 4.0 * (g - 3.0) * m2 + 8.0)
    return c1, c2, c3, c3 - d / (48.0 * b**7)


def strip_pressure_difference(mach: float, alpha_rad: float, slope: float = 0.0) -> float:
    """Lower minus upper Busemann C_p on a face of inclination ``slope`` [rad] to the chord at
    incidence α (third order, C₃ from the shock on compressed faces, isentropic on expanded ones);
    for a flat plate 2C₁α + (C₃,shock + C₃)α³ (module docstring)."""
    co = busemann(mach, GAMMA)

    def cp(eta: float) -> float:
        c3 = co.c3_shock if eta > 0 else co.c3
        return eta * (co.c1 + eta * (co.c2 + eta * c3))

    return cp(slope + alpha_rad) - cp(slope - alpha_rad)


def subsonic_edge_factor(m: ArrayLike) -> Array:
    """Lift of a wing with a subsonic leading edge relative to the supersonic-edge (strip)
    value, F = (πm/2)/E(√(1 − m²)) for m = β·cot Γ_L < 1 (linear theory of the flat delta wing:
    C_Lα = 2π tan ε/E(k), which equals 4/β at a sonic edge; Stewart 1946, Puckett 1946), 1 for a
    supersonic edge, joined C¹ over 0.9 ≤ m ≤ 1.1 by a cubic Hermite. Strip theory has no
    meaning behind a subsonic edge; this keeps the fin load finite and realistic as M → 1."""
    from scipy.special import ellipe

    m = np.asarray(m, dtype=float)

    def raw(x: Array) -> Array:
        x = np.clip(x, 1e-9, 1.0)
        return 0.5 * math.pi * x / ellipe(1.0 - x * x)

    f09 = float(raw(np.array(0.9)))
    d09 = float((raw(np.array(0.9 + 1e-6)) - raw(np.array(0.9 - 1e-6))) / 2e-6)
    t = np.clip((m - 0.9) / 0.2, 0.0, 1.0)
    bridge = (
        (2 * t**3 - 3 * t**2 + 1) * f09 + (t**3 - 2 * t**2 + t) * 0.2 * d09 + (3 * t**2 - 2 * t**3)
    )
    return np.where(m <= 0.9, raw(m), np.where(m >= 1.1, 1.0, bridge))


@dataclass(frozen=True)
class FinSupersonic:
    """One fin of a set, per Mach: normal-force slope [1/rad on A_ref] and its first and second
    moments about the root leading edge (``cn_x`` [m], ``cn_xx`` [m²]), roll forcing per radian of
    cant and damping per unit p·d/(2V) (one fin, no body interference), thickness wave drag on
    A_ref at zero lift, and the mean lifting pressure slope ΔC_p/α over the root chord (for the
    body carry-over)."""

    cn_alpha: Array
    cn_x: Array
    cn_xx: Array
    cl_delta: Array
    clp: Array
    wave_cd: Array
    root_loading: Array


def fin_supersonic(
    fins: FinSet, root_radius: float, d_ref: float, mach: ArrayLike, n_span: int = 4
) -> FinSupersonic:
    """Busemann strip theory for one trapezoidal fin at each supersonic Mach (module docstring).

    The planform is cut into ``n_span`` spanwise trapezoids (each with its own thickness ratio
    t/c at mid-span) × the section's chordwise bands; each piece is a polygon whose part inside
    the tip Mach cone carries half the pressure."""
    m = np.atleast_1d(np.asarray(mach, dtype=float))
    a_ref = math.pi * d_ref * d_ref / 4.0
    beta = np.sqrt(m * m - 1.0)
    c1, c2, c3, c3s = busemann_arrays(m)
    cr, ct, s, xt = fins.root_chord, fins.tip_chord, fins.span, fins.sweep
    bands = _section_bands(fins.cross_section)
    out = np.zeros((7, m.size))
    for j in range(n_span):
        y0, y1 = s * j / n_span, s * (j + 1) / n_span

        def chord(y: float) -> tuple[float, float]:
            return xt * y / s, cr + (ct - cr) * y / s

        (l0, c0), (l1, cc1) = chord(y0), chord(y1)
        tau = fins.thickness / (0.5 * (c0 + cc1))
        for xa, xb, k_slope in bands:
            eps = k_slope * tau
            vx = np.array([l0 + xa * c0, l0 + xb * c0, l1 + xb * cc1, l1 + xa * cc1])
            vy = np.array([y0, y0, y1, y1])
            full = _polygon_integrals(vx, vy)
            hv = vx[None, :] - xt - beta[:, None] * (s - vy[None, :])
            cone = _clip_integrals(vx, vy, hv)
            w = [f - 0.5 * c for f, c in zip(full, cone, strict=True)]  # tip cone: half load
            c3e = c3s if eps > 0 else c3
            k = 2.0 * (c1 + 2.0 * c2 * eps + 3.0 * c3e * eps * eps)  # ∂ΔC_p/∂α of the face
            area, ix, iy, ixx, iyy = w
            iy_ax = iy + root_radius * area  # moments about the body axis
            iyy_ax = iyy + 2.0 * root_radius * iy + root_radius**2 * area
            out[0] += k * area
            out[1] += k * ix
            out[2] += k * ixx
            out[3] += k * iy_ax
            out[4] += k * iyy_ax
            cp0 = eps * (c1 + eps * (c2 + eps * c3e))
            out[5] += 2.0 * cp0 * math.tan(eps) * area
            if j == 0:
                out[6] += k * (xb - xa)
    le = subsonic_edge_factor(beta * (s / xt if xt > 0 else math.inf))
    out[[0, 1, 2, 3, 4, 6]] *= le
    return FinSupersonic(
        cn_alpha=out[0] / a_ref,
        cn_x=out[1] / a_ref,
        cn_xx=out[2] / a_ref,
        cl_delta=out[3] / (a_ref * d_ref),
        clp=-2.0 * out[4] / (a_ref * d_ref * d_ref),
        wave_cd=out[5] / a_ref,
        root_loading=out[6],
    )
