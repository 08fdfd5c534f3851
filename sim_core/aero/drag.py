"""Zero-lift drag coefficient by component build-up, Mach 0 to 6.

The subsonic build-up follows S. Niskanen, *Development of an Open Source Model Rocket
Simulation Software* (OpenRocket technical documentation, M.Sc. thesis, Helsinki University of
Technology, 2009, §3.4) and J. S. Barrowman (1967) as summarised in thesis Rose 2021 Eq.
3.71–3.83 and 3.117–3.120; the supersonic terms come from the supersonic models (supersonic/)
and thesis Eq. 3.108–3.112, 3.142–3.145. Every coefficient is on A_ref = π d_ref²/4. Terms:

- skin friction (Eq. 3.71–3.76): laminar Blasius 1.328/√Re below Re_crit = 5·10⁵; above it the
  turbulent Prandtl–Schlichting form 1/(3.46·log₁₀Re − 5.6)² minus A/Re for the laminar run
  ahead of transition (Eq. 3.72; A is chosen so that Cf is continuous at Re_crit, 1.57·10³
  rather than the printed 1700); Re below 10⁴ is held at 10⁴. The rough-wall limit
  0.032·(k/ℓ)^0.2 (Eq. 3.74) applies where it exceeds the smooth value, which is where Eq. 3.73's
  critical Reynolds number puts it (the corner between the two laws rounded C¹ where they lie
  within 10 % of each other). A file's ``boundary_layer: "tripped"`` (a grit strip, rough leading
  edges) drops the laminar run: turbulent from every leading edge. Compressibility, smooth wall:
  turbulent skin friction /(1 + 0.15 M²)^0.58 (Eq. 3.109, adiabatic wall; within 1.5 % of
  1 − 0.1 M² up to M 0.8 and continuous through M 1, where the thesis's subsonic and supersonic
  forms are not), laminar /(1 + 0.045 M²)^0.25 (Eq. 3.108); the laminar run's A/Re term takes
  the factor that keeps Cf continuous at Re_crit. Rough wall 1 − 0.1 M² below M 0.9,
  1/(1 + 0.18 M²) above M 1.1 (Eq. 3.110), blended smoothly between. The body takes Re and k/ℓ
  on the body length, each fin set on its mean aerodynamic chord (its boundary layer starts at
  its own leading edge).
- body friction: Cf·(1 + 1/(2 f_B))·A_wet,body/A_ref, f_B = body length/d_ref (the fineness
  correction of Eq. 3.117 in Niskanen's form); fins: Cf·(1 + 2t/c̄)·2N·A_fin/A_ref (both faces,
  nothing subtracted where the fins join the body).
- nose pressure: subsonic, a sharp conical nose 0.8·sin²φ (Niskanen Eq. 3.86), smooth ogive,
  Haack, power and elliptical shapes ≈ 0; supersonic, the shock-expansion surface pressures
  integrated over the nose (Eq. 3.142). A blunt tip of radius r_n adds the stagnation term
  ½·0.85·C_p0(M)·π r_n²/A_ref at every Mach (C_p0 the exact stagnation-pressure coefficient,
  isentropic below M 1, Rayleigh pitot above; ½ for a rounded cap against a flat face).
- transitions: subsonic, shoulders like a conical nose on their annulus and boattails of length
  ratio γ = L/(d_f − d_a) the base-drag coefficient on their annulus times 1 (γ < 1),
  (3 − γ)/2 (1 ≤ γ ≤ 3) or 0 (γ > 3) (Niskanen §3.4.2); supersonic, the shock-expansion
  pressures on their frustum (flares add drag, boattails in the expansion as well).
- base drag: 0.12 + 0.13 M² subsonic, 0.25/M supersonic (Niskanen Eq. 3.94) on the aft base
  area (it stays below the vacuum limit 2/(γM²) up to M 5.7; the thesis's Eq. 3.143–3.144, with
  0.7/M² above M ≈ 1.8, gives 40 % more at M 2 and was not adopted). With the motor firing, a
  nozzle exit of diameter d_e fills part of the base: the term is scaled by 1 − (d_e/d_base)².
- fin leading edge, by cross-section, on the frontal area N·t·s times cos²Γ_L (Eq. 3.79):
  rounded/airfoil (radius ``leading_edge_radius`` or t/2) as a cylinder in cross-flow (Eq. 3.78);
  square as a flat face (0.85·C_p0); double wedge and hexagonal sharp (0). Trailing edge: square
  the full base-drag coefficient on N·t·s, rounded half of it, tapered sections (airfoil, double
  wedge, hexagonal) none.
- fin wave (thickness) drag: 0 subsonic; supersonic, Busemann strip theory over the section's
  faces with the tip Mach-cone halving (supersonic/fins.py; ≈ K(t/c)²/β: K = 4 double wedge, 16/3
  biconvex, 8 hexagonal with quarter-chord bevels; square and rounded plates 0).

Transonic band: every Mach-dependent pressure term is the subsonic law up to M_LO = 0.8, the
supersonic law from M_HI = 1.2, and the C¹ cubic Hermite of transonic.py between (the drag rise
peaks inside the band); friction and the tip stagnation term use one law throughout. Cd is
continuous in value and slope in Mach. Launch lugs and rail buttons are not modelled.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .barrowman import cached_per_vehicle, nose_outline
from .geometry import body_radius, fin_planform, nose_radius, shell_properties
from .supersonic import body_supersonic, fin_supersonic
from .transonic import M_HI, M_LO, band_ends, blend

if TYPE_CHECKING:  # pragma: no cover
    from ..vehicle.schema import Vehicle

__all__ = [
    "RE_CRIT",
    "base_drag_coefficient",
    "drag_breakdown",
    "drag_coefficient",
    "laminar_cf",
    "skin_friction",
    "smooth_cf",
    "stagnation_pressure_coefficient",
    "turbulent_cf",
]

Array = NDArray[np.float64]
Scalar = float | Array
RE_CRIT = 5.0e5  # laminar → turbulent transition Reynolds number (Eq. 3.72)
_RE_MIN = 1.0e4  # below this the laminar Cf is held (tiny speeds)
_GAMMA = 1.4


def laminar_cf(re: ArrayLike) -> Array:
    """Blasius flat-plate laminar skin-friction coefficient 1.328/√Re [-] (Eq. 3.71)."""
    return 1.328 / np.sqrt(np.asarray(re, dtype=float))


def turbulent_cf(re: ArrayLike) -> Array:
    """Fully turbulent flat-plate coefficient 1/(3.46·log₁₀Re − 5.6)² [-] (Eq. 3.72, Prandtl–
    Schlichting form; Niskanen's 1/(1.50 ln Re − 5.6)²)."""
    return 1.0 / (3.46 * np.log10(np.asarray(re, dtype=float)) - 5.6) ** 2


# Laminar run ahead of transition: Cf = Cf_turb(Re) − A/Re with A making Cf continuous.
_A_TRANSITION = float(RE_CRIT * (turbulent_cf(RE_CRIT) - laminar_cf(RE_CRIT)))


def smooth_cf(re: ArrayLike) -> Array:
    """Incompressible smooth-wall skin friction of a plate of Reynolds number Re [-]: laminar
    below ``RE_CRIT``, transitional/turbulent above (continuous), Re held at ≥ 10⁴."""
    r = np.maximum(np.asarray(re, dtype=float), _RE_MIN)
    return np.where(r < RE_CRIT, laminar_cf(r), turbulent_cf(r) - _A_TRANSITION / r)


def _smoothstep(m: Array, m0: float, m1: float) -> Array:
    t = np.clip((m - m0) / (m1 - m0), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def _rough_compressibility(m: Array) -> Array:
    w = _smoothstep(m, 0.9, 1.1)
    return (1.0 - w) * (1.0 - 0.1 * m * m) + w / (1.0 + 0.18 * m * m)


def _compressible_smooth_cf(re: ArrayLike, m: Array, tripped: bool = False) -> Array:
    """Smooth-wall Cf with compressibility: laminar × (1 + 0.045M²)^−¼ (Eq. 3.108), turbulent ×
    (1 + 0.15M²)^−0.58 (Eq. 3.109); the laminar run's A/Re term takes the factor that makes Cf
    continuous at Re_crit. ``tripped``: turbulent from the leading edge (no laminar run)."""
    r = np.maximum(np.asarray(re, dtype=float), _RE_MIN)
    f_turb = (1.0 + 0.15 * m * m) ** -0.58
    if tripped:
        return turbulent_cf(r) * f_turb
    f_lam = (1.0 + 0.045 * m * m) ** -0.25
    ct, cl = float(turbulent_cf(RE_CRIT)), float(laminar_cf(RE_CRIT))
    f_run = (ct * f_turb - cl * f_lam) / (ct - cl)
    turb = turbulent_cf(r) * f_turb - _A_TRANSITION / r * f_run
    return np.where(r < RE_CRIT, laminar_cf(r) * f_lam, turb)


def skin_friction(
    re: ArrayLike, roughness_ratio: float = 0.0, mach: ArrayLike = 0.0, tripped: bool = False
) -> Array:
    """Skin-friction coefficient [-] for Reynolds number ``re`` (on the length ℓ), equivalent
    sand roughness k/ℓ = ``roughness_ratio`` and Mach number: the larger of the compressible
    smooth-wall value and the compressible rough-wall limit 0.032·(k/ℓ)^0.2 (Eq. 3.71–3.76,
    3.108–3.110; forms in the module docstring). ``tripped``: the smooth-wall value is the fully
    turbulent one, without the laminar run ahead of transition."""
    m = np.abs(np.asarray(mach, dtype=float))
    smooth = _compressible_smooth_cf(re, m, tripped)
    if roughness_ratio <= 0.0:
        return smooth
    rough = 0.032 * roughness_ratio**0.2 * _rough_compressibility(m)
    # The larger of the two, its corner rounded where they are within 10 % of each other
    # (C¹ in Re and Mach; exact outside that band; the smooth-to-rough change is gradual anyway).
    width = 0.1 * np.maximum(smooth, rough)
    gap = np.abs(smooth - rough)
    return np.maximum(smooth, rough) + np.where(gap < width, (width - gap) ** 2 / (4 * width), 0.0)


def stagnation_pressure_coefficient(mach: ArrayLike) -> Array:
    """(p₀ − p)/q at a stagnation point [-]: isentropic below M 1, behind a normal shock
    (Rayleigh pitot formula) above; 1 + M²/4 + M⁴/40 + … at low speed, γ = 1.4."""
    m = np.maximum(np.abs(np.asarray(mach, dtype=float)), 1e-6)
    g = _GAMMA
    q_over_p = 0.5 * g * m * m
    sub = (1.0 + 0.5 * (g - 1.0) * m * m) ** (g / (g - 1.0))
    ms = np.maximum(m, 1.0)
    sup = ((g + 1.0) ** 2 * ms * ms / (4.0 * g * ms * ms - 2.0 * (g - 1.0))) ** (g / (g - 1.0)) * (
        (1.0 - g + 2.0 * g * ms * ms) / (g + 1.0)
    )
    # Series below M 0.01, where the difference of nearly equal numbers loses digits.
    low = 1.0 + m * m / 4.0 + m**4 / 40.0
    cp0 = np.where(m < 1.0, (sub - 1.0) / q_over_p, (sup - 1.0) / q_over_p)
    return np.where(m < 0.01, low, cp0)


def base_drag_coefficient(mach: ArrayLike) -> Array:
    """Base-drag coefficient on the base area [-]: 0.12 + 0.13 M² (M ≤ 1), 0.25/M (M > 1)
    (Niskanen 2009 Eq. 3.94). drag_breakdown bridges the M 0.8–1.2 part of this law (its slope
    jumps at M 1) with the transonic Hermite."""
    m = np.abs(np.asarray(mach, dtype=float))
    return np.where(m <= 1.0, 0.12 + 0.13 * m * m, 0.25 / np.maximum(m, 1.0))


def _cylinder_le_cd(m: Array) -> Array:
    """Pressure drag of a cylinder in cross-flow without its base drag (Eq. 3.78)."""
    sub = (1.0 - np.minimum(m, 0.9) ** 2) ** -0.417 - 1.0
    ms = np.maximum(m, 1.0)
    sup = 1.214 - 0.502 / ms**2 + 0.1095 / ms**4 + 0.0231 / ms**6
    v09 = (1.0 - 0.81) ** -0.417 - 1.0
    v10 = 1.214 - 0.502 + 0.1095 + 0.0231
    mid = v09 + (v10 - v09) * (m - 0.9) / 0.1
    return np.where(m < 0.9, sub, np.where(m <= 1.0, mid, sup))


@dataclass(frozen=True)
class _FinDrag:
    count: int
    area: float  # one fin's planform [m²]
    mac: float
    thickness: float
    span: float
    le_radius: float
    cos2_le: float
    section: str


@dataclass(frozen=True)
class _Geometry:
    a_ref: float
    length: float
    fineness: float
    wet_body: float
    base_area: float
    nose_share: float  # A_base,nose / A_ref
    nose_phi: float  # half-angle of the cone of equal fineness [rad]
    nose_conical: bool
    tip_area: float  # π r_n² [m²]
    transitions: tuple[tuple[float, float, float], ...]  # (ΔA/A_ref signed, φ, γ)
    fins: tuple[_FinDrag, ...]


def _geometry(vehicle: Vehicle) -> _Geometry:
    d_ref = vehicle.reference_diameter_m
    a_ref = math.pi * d_ref * d_ref / 4.0
    wet = 0.0
    nose_share = nose_phi = tip_area = 0.0
    conical = False
    trans: list[tuple[float, float, float]] = []
    fins: list[_FinDrag] = []
    for c in vehicle.components:
        if c.type == "nose":
            x, r = nose_outline(c)
            wet += shell_properties(x, r)[0]
            r_b = float(nose_radius(c, c.length))
            nose_share = math.pi * r_b * r_b / a_ref
            nose_phi = math.atan(r_b / c.length)
            conical = c.shape == "conical"
            tip_area = math.pi * c.tip_radius**2
        elif c.type == "body":
            wet += math.pi * c.diameter * c.length
        elif c.type == "transition":
            r0, r1 = c.fore_diameter / 2, c.aft_diameter / 2
            wet += math.pi * (r0 + r1) * math.hypot(c.length, r1 - r0)
            dd = abs(c.fore_diameter - c.aft_diameter)
            gamma = c.length / dd if dd > 0 else math.inf
            trans.append(
                (math.pi * (r1 * r1 - r0 * r0) / a_ref, math.atan(abs(r1 - r0) / c.length), gamma)
            )
        else:
            pl = fin_planform(c)
            tan_le = c.sweep / c.span
            r_le = c.leading_edge_radius if c.leading_edge_radius > 0 else c.thickness / 2
            fins.append(
                _FinDrag(
                    c.count,
                    pl["area"],
                    pl["mac"],
                    c.thickness,
                    c.span,
                    min(r_le, c.thickness / 2),
                    1.0 / (1.0 + tan_le * tan_le),
                    c.cross_section,
                )
            )
    length = vehicle.length_m
    r_end = float(body_radius(vehicle, length))
    return _Geometry(
        a_ref,
        length,
        length / d_ref,
        wet,
        math.pi * r_end * r_end,
        nose_share,
        nose_phi,
        conical,
        tip_area,
        tuple(trans),
        tuple(fins),
    )


_LE_SECTIONS_ROUND = ("rounded", "airfoil")
_TE_FACTOR = {"square": 1.0, "rounded": 0.5, "airfoil": 0.0, "double_wedge": 0.0, "hexagonal": 0.0}
_WAVE_SECTIONS = ("airfoil", "double_wedge", "hexagonal")


_PRESSURE_KEYS = (
    "nose_pressure",
    "transitions",
    "fin_leading_edge",
    "fin_trailing_edge",
    "fin_wave",
    "base",
)


def _pressure_sub(g: _Geometry, m: Array) -> Array:
    """Subsonic pressure terms (rows: _PRESSURE_KEYS; base without the nozzle fill)."""
    cb = base_drag_coefficient(m)
    cp0 = stagnation_pressure_coefficient(m)
    nose = np.full_like(m, (0.8 * math.sin(g.nose_phi) ** 2 if g.nose_conical else 0.0))
    tr = np.zeros_like(m)
    for d_area, phi, gamma in g.transitions:
        if d_area > 0:  # shoulder: a conical forebody on the annulus
            tr = tr + 0.8 * math.sin(phi) ** 2 * d_area
        elif d_area < 0:  # boattail: part of a base, by its length ratio
            share = 1.0 if gamma < 1.0 else max(0.0, (3.0 - gamma) / 2.0)
            tr = tr + share * cb * (-d_area)
    le, te = _fin_edges(g, m, cb, cp0)
    base = cb * g.base_area / g.a_ref
    return np.vstack([nose * g.nose_share, tr, le, te, np.zeros_like(m), base])


def _fin_edges(g: _Geometry, m: Array, cb: Array, cp0: Array) -> tuple[Array, Array]:
    le = np.zeros_like(m)
    te = np.zeros_like(m)
    for f in g.fins:
        if f.section in _LE_SECTIONS_ROUND:
            le = le + _cylinder_le_cd(m) * 2 * f.count * f.span * f.le_radius / g.a_ref * f.cos2_le
        elif f.section == "square":
            le = le + 0.85 * cp0 * f.count * f.span * f.thickness / g.a_ref * f.cos2_le
        te = te + _TE_FACTOR[f.section] * cb * f.count * f.span * f.thickness / g.a_ref
    return le, te


def _pressure_sup(vehicle: Vehicle, g: _Geometry, m: Array) -> Array:
    """Supersonic pressure terms: shock-expansion nose and transitions, Busemann fin thickness
    drag, blunt edges and base by the laws of the module docstring."""

    cb = base_drag_coefficient(m)
    cp0 = stagnation_pressure_coefficient(m)
    body = body_supersonic(vehicle, m)
    nose = np.zeros_like(m)
    tr = np.zeros_like(m)
    wave = np.zeros_like(m)
    d_ref = vehicle.reference_diameter_m
    for i, (c, (x0, _)) in enumerate(zip(vehicle.components, vehicle.stations(), strict=True)):
        if c.type == "nose":
            nose = nose + body.wave_cd[i]
        elif c.type == "transition":
            tr = tr + body.wave_cd[i]
        elif c.type == "fins" and c.cross_section in _WAVE_SECTIONS:
            r = float(body_radius(vehicle, x0 + 0.5 * c.root_chord))
            wave = wave + c.count * fin_supersonic(c, r, d_ref, m).wave_cd
    le, te = _fin_edges(g, m, cb, cp0)
    return np.vstack([nose, tr, le, te, wave, cb * g.base_area / g.a_ref])


def _pressure_ends(vehicle: Vehicle):

    g = cached_per_vehicle(vehicle, "drag", _geometry)
    return band_ends(lambda mm: _pressure_sub(g, mm), lambda mm: _pressure_sup(vehicle, g, mm))


def pressure_drag_terms(vehicle: Vehicle, mach: ArrayLike) -> Array:
    """The Mach-dependent pressure-drag terms on A_ref (rows in the order nose_pressure,
    transitions, fin_leading_edge, fin_trailing_edge, fin_wave, base — the base term without a
    nozzle's fill), over Mach 0–6 with the C¹ transonic bridge (transonic.py)."""

    m = np.atleast_1d(np.abs(np.asarray(mach, dtype=float)))
    g = cached_per_vehicle(vehicle, "drag", _geometry)
    ends = None
    if np.any((m > M_LO) & (m < M_HI)):
        ends = cached_per_vehicle(vehicle, "drag-transonic-ends", _pressure_ends)
    return blend(m, lambda mm: _pressure_sub(g, mm), lambda mm: _pressure_sup(vehicle, g, mm), ends)


def base_area_m2(vehicle: Vehicle) -> float:
    """Aft base area the base drag acts on [m²]."""
    return cached_per_vehicle(vehicle, "drag", _geometry).base_area


def base_fill(base_area: float, nozzle_exit_d: float) -> float:
    """Fraction of the base drag left with a firing nozzle of exit diameter ``nozzle_exit_d``
    [m] on a base of ``base_area`` [m²]: 1 − A_e/A_base, at least 0 (module docstring)."""
    if nozzle_exit_d <= 0.0 or base_area <= 0.0:
        return 1.0
    return max(0.0, 1.0 - (math.pi * nozzle_exit_d**2 / 4.0) / base_area)


def drag_breakdown(
    vehicle: Vehicle,
    mach: ArrayLike,
    reynolds_per_m: ArrayLike,
    power_on: bool = False,
    nozzle_exit_d: float = 0.0,
) -> dict[str, Scalar]:
    """Zero-lift drag coefficient terms on A_ref [-] and their sum under ``"total"``, Mach 0–6.

    ``mach`` and ``reynolds_per_m`` (free-stream Re per metre, ρV/μ) broadcast against each
    other; scalars give floats. ``power_on`` with ``nozzle_exit_d`` [m] reduces the base drag
    (module docstring). Keys: friction_body, friction_fins, nose_pressure, nose_tip,
    transitions, fin_leading_edge, fin_trailing_edge, fin_wave, base, total.
    """
    m_in, re_in = np.broadcast_arrays(
        np.asarray(mach, dtype=float), np.asarray(reynolds_per_m, dtype=float)
    )
    scalar = m_in.ndim == 0
    m = np.abs(m_in)
    g = cached_per_vehicle(vehicle, "drag", _geometry)
    k_s = vehicle.aerodynamics.surface_roughness
    tripped = vehicle.aerodynamics.boundary_layer == "tripped"
    out: dict[str, Array] = {}

    cf_body = skin_friction(re_in * g.length, k_s / g.length, m, tripped)
    out["friction_body"] = cf_body * (1.0 + 0.5 / g.fineness) * g.wet_body / g.a_ref

    fin_f = np.zeros_like(m)
    for f in g.fins:
        cf = skin_friction(re_in * f.mac, k_s / f.mac, m, tripped)
        fin_f = fin_f + cf * (1.0 + 2.0 * f.thickness / f.mac) * 2 * f.count * f.area / g.a_ref
    out["friction_fins"] = fin_f
    out["nose_tip"] = 0.5 * 0.85 * stagnation_pressure_coefficient(m) * g.tip_area / g.a_ref

    # Mach-only pressure terms on the distinct Mach numbers, bridged across the transonic band.
    uniq, inverse = np.unique(m.ravel(), return_inverse=True)
    terms = pressure_drag_terms(vehicle, uniq)
    fill = base_fill(g.base_area, nozzle_exit_d) if power_on else 1.0
    for i, key in enumerate(_PRESSURE_KEYS):
        v = terms[i][inverse].reshape(m.shape)
        out[key] = v * fill if key == "base" else v

    out["total"] = sum(out.values())
    return {k: (float(v) if scalar else np.asarray(v)) for k, v in out.items()}


def drag_coefficient(
    vehicle: Vehicle,
    mach: ArrayLike,
    reynolds_per_m: ArrayLike,
    power_on: bool = False,
    nozzle_exit_d: float = 0.0,
) -> Scalar:
    """Zero-lift drag coefficient on A_ref [-] at Mach ``mach`` and free-stream Reynolds number
    per metre ``reynolds_per_m``; vectorised (broadcast) over both. See :func:`drag_breakdown`
    and the module docstring for the terms, their sources and what is approximate above M 0.8."""
    return drag_breakdown(vehicle, mach, reynolds_per_m, power_on, nozzle_exit_d)["total"]
