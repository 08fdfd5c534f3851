"""Bodies of revolution at supersonic speed by the second-order shock-expansion method.

The method of Syvertson & Dennis (NACA TN 3527 / Report 1328, 1957; thesis Rose 2021 §3.1.8,
Eq. 3.132–3.142). A sharp tip cone (Taylor–Maccoll and Stone's yawed cone, read from
:func:`cone.cone_table`), then frusta along the outline; at each corner a Prandtl–Meyer turn and
the surface pressure gradient just downstream
(∂p/∂s)₂ = (B₂/r)(Ω₁/Ω₂·sin δ₁ − sin δ₂) + (B₂/B₁)(Ω₁/Ω₂)(∂p/∂s)₁,
B = γpM²/(2(M²−1)), Ω the isentropic area ratio A/A* (thesis Eq. 3.132 misprints sin δ₂ for
sin δ₁ in the first bracket: with it a cone–cylinder would never recompress). Along a frustum
the pressure relaxes to the tangent-cone value, p = p_c − (p_c − p₂)e^(−η),
η = (∂p/∂s)₂(x − x₂)/((p_c − p₂) cos δ) (Eq. 3.135–3.137), and the lifting pressure
(loading Λ = ½∂C_p/∂α on the windward meridian) relaxes the same way to the tangent cone's
Λ_tc = tan δ·CNα_cone (Eq. 3.138–3.139): Λ = (1 − e^(−η))Λ_tc + e^(−η)(λ₂/λ₁)Λ₁, where
λ = pM²/√(M² − 1) carries a pressure perturbation through the corner (dν is unchanged by
incidence in each meridian plane, and dp = −γpM²/√(M²−1)·dν). Then
CNα = (2π/A_ref)∫Λ r dx (Eq. 3.140), its moment for the CP, and the wave drag
C_D = (2π/A_ref)∫C_p r tan δ dx. Boattails (δ < 0) have no tangent cone: their pressure relaxes
to free stream, the loading carried in from upstream decays to nil, and the boattail's own lift
is linear theory's (linear.py, Tsien's cross-flow march from the boattail's corner with a long
cylinder ahead), handed on unscaled to the panel behind. Against the slender-body value 2 tan δ
that the loading relaxed to before, this is the Mach lag of a thick boattail: on the Arcas Robin
(15°, 0.78 cal) −0.87/−0.56/−0.29 at Mach 1.5/2.3/4.63 against −1.32, where the old relaxation
gave −0.18/−0.10/−0.03.
A blunt tip is replaced by the sharp profile beyond the cap (its drag is a separate term).
The loading derivative follows the published form, which neglects ∂η/∂α (including it moves
the afterbody and ogive predictions of the table in docs/references.md §1.4 by 6–40 %).

A compression corner sharper than any attached oblique shock can turn (more than
arcsin(1/γ) = 45.6°, the M → ∞ limit of the largest deflection, so the same panels at every
Mach) has no shock-expansion solution: the turbulent boundary layer separates ahead of it, as
ahead of a forward-facing step, and the face carries the free-interaction plateau pressure
p₁(1 + M₁/2) (E. E. Zukoski, AIAA J. 5(10), 1967; turbulent, M 1.5–6) from the state p₁, M₁
just ahead, the incoming loading carried on unchanged. On the Arcas Robin models' 57° base lip
behind a 15° boattail (TN D-4014) the inviscid compression had given the lip 0.09–0.27 of drag
at Mach 2.3–4.63, more than the measured forebody drag's whole excess over friction; the
plateau gives 0.00–0.01, and the fins-on forebody drag then lies within +5 … +12 % of the
tunnel's from Mach 1.5 (drag_validation.py). Separation ahead of milder flares (laminar layers;
turbulent ones beyond about 20°) is not modelled.

Outside the method's range, kept smooth in Mach: a tip slope steeper than 20° is replaced by
a 12° secant tip cone (Haack/power/elliptical/blunt noses); where p₂ lies beyond p_c the
pressure still relaxes towards p_c (|rate|); cones near detachment are read at a limited
angle and a surface Mach number below 1.2 is bent to stay above 1.09 (both C²).
Checked against the method's own published predictions (NACA TN 3527): cone 3 ± 10-cal
cylinder and tangent ogives of fineness 3/5/7 at M 3–5.05 within 1 % in CNα and 0.04 cal in
CP, the fineness-5 ogive + 4-cal cylinder within 3.6 % and 0.14 cal; and against the same
report's 120 wind-tunnel measurements (cone- and ogive-cylinders, M 3–6.28): CNα −8.1 … +8.8 %
(rms 3.3 %), CP within 0.33 cal but for one block (validation.compare_tn3527).

Units (conventions as in barrowman.py): CNα per radian on A_ref = π d_ref²/4, its moments about
the nose tip in m and m², outline stations and radii in metres aft of the tip, pressures inside
the marching in units of p∞; γ = 1.4.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ..barrowman import cached_per_vehicle
from ..geometry import nose_radius
from .cone import cone_table
from .gas import _G1, GAMMA, Array, _bend, inverse_prandtl_meyer_rad, prandtl_meyer_rad
from .linear import crossflow_loading

if TYPE_CHECKING:  # pragma: no cover
    from ...vehicle.schema import Vehicle

__all__ = ["BodySupersonic", "body_outline", "body_supersonic"]


def _p0_over_p(mach: Array) -> Array:
    return (1.0 + 0.5 * _G1 * mach * mach) ** (GAMMA / _G1)


def _mach_floor(m: Array) -> Array:
    """The surface Mach number used by the shock-expansion steps: unchanged from 1.2 up, bent
    (C², monotone) below to be held at 1.093 from M 1 down — behind steep tips at low supersonic
    Mach the surface flow is not supersonic and the method has no meaning; this keeps it smooth."""
    u = np.clip((1.2 - m) / 0.2, 0.0, 1.0)
    return np.where(m >= 1.2, m, 1.2 - 0.2 * _bend(u))


def _mach_from_p0_over_p(ratio: Array) -> Array:
    return _mach_floor(np.sqrt(np.maximum(2.0 / _G1 * (ratio ** (_G1 / GAMMA) - 1.0), 0.0)))


def body_outline(vehicle: Vehicle, n_nose: int = 40) -> tuple[Array, Array, Array]:
    """Nodes (x, r) [m] of the body outline from the tip and, per panel between nodes, the index
    of its component in ``vehicle.components``. The nose is sampled on x = L·t² (finer at the tip)
    plus a custom profile's knots, with the sharp profile under a blunt cap; tubes and transitions
    are one straight panel each."""
    xs, rs, comp = [0.0], [0.0], []
    for i, (c, (x0, x1)) in enumerate(zip(vehicle.components, vehicle.stations(), strict=True)):
        if c.type == "fins":
            continue
        if c.type == "nose":
            sharp = c.model_copy(update={"tip_radius": 0.0})
            t = np.linspace(0.0, 1.0, n_nose + 1)[1:]
            x = c.length * t * t
            if c.shape == "custom" and c.profile:
                knots = [p[0] for p in c.profile if 0.0 < p[0] < c.length]
                x = np.unique(np.concatenate([x, knots]))
            r = np.asarray(nose_radius(sharp, x), dtype=float)
            xs.extend(x0 + x)
            rs.extend(r)
            comp.extend([i] * x.size)
        else:
            r1 = c.diameter / 2 if c.type == "body" else c.aft_diameter / 2
            if c.type == "transition" and abs(c.fore_diameter / 2 - rs[-1]) > 1e-12:
                xs.append(x0)  # a step in radius: a vertical face, no panel
                rs.append(c.fore_diameter / 2)
                comp.append(i)
            xs.append(x1)
            rs.append(r1)
            comp.append(i)
    return np.asarray(xs), np.asarray(rs), np.asarray(comp, dtype=int)


def _exp_moments(a: Array, length: Array, kmax: int = 3) -> list[Array]:
    """E_k = ∫₀^L ξ^k e^(−aξ) dξ for k = 0…kmax (a ≥ 0): series for aL < 0.5, else recursion."""
    x = a * length
    small = x < 0.5
    out = []
    for k in range(kmax + 1):
        series = np.zeros_like(x)
        term = np.ones_like(x)
        for n in range(11):
            series = series + term / (n + k + 1)
            term = term * (-x) / (n + 1)
        out.append(length ** (k + 1) * series)
    safe_a = np.where(small, 1.0, a)
    e = np.exp(-x)
    rec = (1.0 - e) / safe_a
    for k in range(kmax + 1):
        if k > 0:
            rec = (k * rec - length**k * e) / safe_a
        out[k] = np.where(small, out[k], rec)
    return out


@dataclass(frozen=True)
class BodySupersonic:
    """Per body component (rows in ``vehicle.components`` order; fins rows are zero), per Mach
    (columns): normal-force slope [1/rad on A_ref], its first and second moments about the nose
    tip [m, m²] (Σ CNα·x, Σ CNα·x²) and the pressure (wave) drag coefficient on A_ref."""

    cn_alpha: Array
    cn_x: Array
    cn_xx: Array
    wave_cd: Array


_MAX_ATTACHED_TURN_RAD = math.asin(1.0 / GAMMA)  # 45.58°: the largest deflection any attached
# oblique shock turns (the M → ∞ limit of the θ–β–M relation)
_VERTEX_MAX_RAD = math.radians(20.0)  # pointed noses up to this keep their own vertex
_TIP_MAX_RAD = math.radians(12.0)  # secant tip cone of steeper noses (M_c > 1 from M 1.2)


def _relaxation_rate(grad: Array, gap: Array, cos_d: float, r: Array, scale: Array) -> Array:
    """Relaxation rate a = |(∂p/∂s)₂|/(|p_c − p₂| cos δ) [1/m] of the exponential approach to the
    tangent-cone state (Eq. 3.136). Where p₂ already lies beyond p_c (the published exponential
    would diverge) the pressure still relaxes towards p_c. |p_c − p₂| is rounded to
    √((p_c − p₂)² + ε²) with ε = ``scale`` (a small fraction of the tangent cone's overpressure)
    and the rate is capped smoothly at 1000/r, so that it stays finite and smooth in Mach where
    p_c − p₂ changes sign (the state there already equals the tangent cone's)."""
    raw = np.abs(grad) / (np.sqrt(gap * gap + scale * scale) * cos_d)
    cap = 1000.0 / np.maximum(r, 1e-9)
    return raw * cap / (raw + cap)


_BOATTAIL_STATIONS = 24  # linear-theory stations per boattail panel (lift within 0.2 % of 96)


def _boattail_loading(
    x: Array, r: Array, tan_d: Array, keep: Array, mach: Array
) -> dict[int, tuple[Array, Array, Array]]:
    """Linear-theory loading on every boattail panel (linear.py): per panel index, its stations
    x [m], radii [m] and Λ [1/rad, shape (Mach, station)]. Consecutive inward panels form one
    run, marched from its first corner with a long cylinder of the corner's radius ahead."""
    out: dict[int, tuple[Array, Array, Array]] = {}
    i = 0
    while i < tan_d.size:
        if not (keep[i] and tan_d[i] < 0.0):
            i += 1
            continue
        run = [i]
        while run[-1] + 1 < tan_d.size and keep[run[-1] + 1] and tan_d[run[-1] + 1] < 0.0:
            run.append(run[-1] + 1)
        xs = np.concatenate(
            [np.linspace(x[j], x[j + 1], _BOATTAIL_STATIONS + 1)[(j > run[0]) :] for j in run]
        )
        rs = np.interp(xs, x[run[0] : run[-1] + 2], r[run[0] : run[-1] + 2])
        lam = crossflow_loading(xs, rs, mach, float(r[run[0]]))
        for n, j in enumerate(run):
            sl = slice(n * _BOATTAIL_STATIONS, (n + 1) * _BOATTAIL_STATIONS + 1)
            out[j] = (xs[sl], rs[sl], lam[:, sl])
        i = run[-1] + 1
    return out


def body_supersonic(vehicle: Vehicle, mach: ArrayLike) -> BodySupersonic:
    """Per-vehicle memoised :func:`_body_supersonic` (the drag and normal-force tables ask for the
    same Mach numbers)."""

    m = np.atleast_1d(np.asarray(mach, dtype=float))
    key = f"supersonic-body-{hashlib.sha1(m.tobytes()).hexdigest()}"
    return cached_per_vehicle(vehicle, key, lambda v: _body_supersonic(v, m))


def _body_supersonic(vehicle: Vehicle, mach: Array) -> BodySupersonic:
    """Second-order shock-expansion normal force, moments and wave drag of the body at each
    supersonic Mach (module docstring). Tip cone: pointed noses whose vertex half-angle is at most
    20° (cones, tangent ogives as in Syvertson & Dennis) keep their own vertex cone; noses with a
    steeper or infinite tip slope (Haack, power and elliptical shapes, blunt caps) get the secant
    cone from the vertex to the first outline point at most 12° off the axis (attached, with
    supersonic surface flow, from M 1.2). Beyond it, one frustum per outline panel. Cones close
    to detachment (low supersonic Mach) are read at a limited angle (:meth:`ConeTable.lookup`)."""
    m = np.atleast_1d(np.asarray(mach, dtype=float))
    tab = cone_table()
    d_ref = vehicle.reference_diameter_m
    a_ref = math.pi * d_ref * d_ref / 4.0

    x, r, comp = cached_per_vehicle(vehicle, "supersonic-outline", body_outline)
    n_comp = len(vehicle.components)
    cn = np.zeros((n_comp, m.size))
    cnx, cnxx, cd = np.zeros_like(cn), np.zeros_like(cn), np.zeros_like(cn)
    dx = np.diff(x)
    keep = dx > 0
    tan_d = np.where(keep, np.diff(r) / np.where(keep, dx, 1.0), 0.0)
    # Tip cone (one geometry at every Mach): a nose whose vertex half-angle is at most 20°
    # (cones, ogives) keeps its vertex; a steeper or infinite tip slope (Haack, power,
    # elliptical, blunt caps) gets the secant to the first node at most 12° off the axis.
    n_nose = int(np.sum(comp == comp[0]))
    sec = r[1 : n_nose + 1] / x[1 : n_nose + 1]
    t_lim = sec[0] if sec[0] <= math.tan(_VERTEX_MAX_RAD) else math.tan(_TIP_MAX_RAD)
    below = np.nonzero(sec <= t_lim * (1.0 + 1e-9))[0]
    k = int(below[0]) if below.size else n_nose - 1
    if k == 0 or not below.size:
        x_tip = float(x[k + 1])
    else:
        x_tip = float(np.clip((r[k] - tan_d[k] * x[k]) / (t_lim - tan_d[k]), x[k], x[k + 1]))
    r_tip = r[k] + tan_d[k] * (x_tip - x[k])
    tan_v = np.full_like(m, r_tip / x_tip)
    d_v = np.arctan(tan_v)
    cp_v, cn_v, p0r = tab.lookup(m, d_v)
    q_over_p = 0.5 * GAMMA * m * m  # q∞/p∞
    p_inf = np.ones_like(m)  # pressures in units of p∞
    p0_loc = _p0_over_p(m) * p0r
    p = 1.0 + q_over_p * cp_v
    lam = tan_v * cn_v  # loading Λ = ½ ∂C_p/∂α
    c0 = comp[0]
    f = 2.0 * math.pi / a_ref
    cn[c0] += f * lam * tan_v * x_tip**2 / 2
    cnx[c0] += f * lam * tan_v * x_tip**3 / 3
    cnxx[c0] += f * lam * tan_v * x_tip**4 / 4
    cd[c0] += f * cp_v * tan_v * tan_v * x_tip**2 / 2
    # Tangent cones of every forward-facing panel, all Mach numbers at once.
    cone_cp, cone_cn, _ = tab.lookup(m[None, :], np.arctan(np.maximum(tan_d, 0.0))[:, None])
    boattail = _boattail_loading(x, r, tan_d, keep, m)
    carry = np.zeros_like(m)  # linear-theory loading handed from a boattail to the next panel
    grad = np.zeros_like(m)  # ∂p/∂s [p∞ per metre]
    mloc = _mach_from_p0_over_p(p0_loc / p)
    d_prev = d_v
    for i in range(dx.size):
        if not keep[i]:
            continue
        xs = np.maximum(x[i], x_tip)
        length = np.maximum(x[i + 1] - xs, 0.0)
        active = length > 0.0
        if not active.any():
            continue
        t = tan_d[i]
        d2 = math.atan(t)
        cos2 = math.cos(d2)
        rs = r[i] + t * (xs - x[i])
        # Corner at xs: Prandtl–Meyer turn from d_prev to d2, pressure gradient just downstream.
        m2 = _mach_floor(inverse_prandtl_meyer_rad(prandtl_meyer_rad(mloc) + (d_prev - d2)))
        p2 = p * _p0_over_p(mloc) / _p0_over_p(m2)  # = p0_loc/(p0/p)(M2) unless M was floored
        b1 = GAMMA * p * mloc**2 / (2 * (mloc**2 - 1))
        b2 = GAMMA * p2 * m2**2 / (2 * (m2**2 - 1))
        om1 = (1 / mloc) * ((1 + 0.5 * _G1 * mloc**2) / (0.5 * (GAMMA + 1))) ** (
            0.5 * (GAMMA + 1) / _G1
        )
        om2 = (1 / m2) * ((1 + 0.5 * _G1 * m2**2) / (0.5 * (GAMMA + 1))) ** (
            0.5 * (GAMMA + 1) / _G1
        )
        g2 = (
            b2 / np.maximum(rs, 1e-12) * (om1 / om2 * np.sin(d_prev) - math.sin(d2))
            + (b2 / b1) * (om1 / om2) * grad
        )
        lam2 = lam * (p2 * m2**2 / np.sqrt(m2**2 - 1)) / (p * mloc**2 / np.sqrt(mloc**2 - 1))
        # A boattail's linear-theory loading enters the next panel additively, as linear theory
        # carries a perturbation (unscaled by the corner: through a steep base flare the scaling
        # of the shock-expansion state would multiply it many times over).
        lam2 = lam2 + carry
        if t > 0.0:
            p_c = 1.0 + q_over_p * cone_cp[i]
            lam_c = t * cone_cn[i]
        else:  # cylinder or boattail: free-stream pressure; a boattail's lift from linear theory
            p_c, lam_c = p_inf, np.zeros_like(m)
        a = _relaxation_rate(g2, p_c - p2, cos2, rs, 2e-3 * np.abs(p_c - 1.0) + 1e-6 * q_over_p)
        # A compression corner no attached shock can turn (module docstring): the boundary
        # layer separates ahead of it and the face carries the free-interaction plateau pressure.
        step = (d2 - d_prev) > _MAX_ATTACHED_TURN_RAD
        if np.any(step):
            p_step = p * (1.0 + 0.5 * mloc)
            p2, p_c = np.where(step, p_step, p2), np.where(step, p_step, p_c)
            lam2 = np.where(step, lam + carry, lam2)
            lam_c = np.where(step, lam2, lam_c)
            a = np.where(step, 0.0, a)
        e0, e1, e2, e3 = _exp_moments(a, length)
        ir = [rs * length + t * length**2 / 2]
        ir.append(rs * xs * length + (rs + t * xs) * length**2 / 2 + t * length**3 / 3)
        ir.append(
            rs * xs**2 * length
            + (2 * rs * xs + t * xs**2) * length**2 / 2
            + (rs + 2 * t * xs) * length**3 / 3
            + t * length**4 / 4
        )
        ie = [rs * e0 + t * e1, rs * xs * e0 + (rs + t * xs) * e1 + t * e2]
        ie.append(
            rs * xs**2 * e0 + (2 * rs * xs + t * xs**2) * e1 + (rs + 2 * t * xs) * e2 + t * e3
        )
        ci = comp[i]
        w = np.where(active, f, 0.0)
        cn[ci] += w * (lam_c * ir[0] - (lam_c - lam2) * ie[0])
        cnx[ci] += w * (lam_c * ir[1] - (lam_c - lam2) * ie[1])
        cnxx[ci] += w * (lam_c * ir[2] - (lam_c - lam2) * ie[2])
        carry = np.zeros_like(m)
        if i in boattail:  # linear-theory lift of the boattail, added to the decaying residual
            xg, rg, lg = boattail[i]
            for k, wx in enumerate((np.ones_like(xg), xg, xg * xg)):
                (cn, cnx, cnxx)[k][ci] += w * np.trapezoid(lg * rg * wx, xg, axis=1)
            if i + 1 not in boattail:  # within a run the march itself carries it on
                carry = np.where(active, lg[:, -1], 0.0)
        cpc, cp2 = (p_c - 1.0) / q_over_p, (p2 - 1.0) / q_over_p
        cd[ci] += w * t * (cpc * ir[0] - (cpc - cp2) * ie[0])
        decay = np.exp(-a * length)
        p3 = p_c - (p_c - p2) * decay
        p = np.where(active, p3, p)
        lam = np.where(active, lam_c - (lam_c - lam2) * decay, lam)
        grad = np.where(active, a * cos2 * (p_c - p3), grad)  # (∂p/∂s)₃, Eq. 3.137
        mloc = np.where(active, _mach_from_p0_over_p(p0_loc / p3), mloc)
        d_prev = np.where(active, d2, d_prev)
    return BodySupersonic(cn, cnx, cnxx, cd)
