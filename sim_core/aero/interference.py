"""Wing–body interference factors of slender-body theory (Pitts, Nielsen & Kaattari 1957).

NACA Report 1307 ("Lift and center of pressure of wing-body-tail combinations at subsonic,
transonic, and supersonic speeds") expresses the lift of a fin set mounted on a cylindrical body
as the lift of the exposed fins alone, CNα_W, times two factors of the radius ratio
λ = r/(r + s) alone (r body radius at the fins, s exposed semi-span):

- K_W(B): lift on the fins in the presence of the body (the body's upwash raises the fins'
  local angle of attack; 1 at λ = 0, 2 as λ → 1);
- K_B(W): lift carried over onto the body by the fins (0 at λ = 0, 2 as λ → 1).

Their sum is the slender-body total (1 + λ)². These are the slender-body values, independent of
Mach number; K_W(B) is used at all speeds (as NACA Report 1307 does).

Supersonic carry-over (:func:`carryover_supersonic`, Eq. 3.148–3.151): for large βA, Report 1307
computes the lift carried onto the body by linear theory with the body unrolled into a plane of
width d (the body diameter) beside the fin root. Beside a root chord whose lifting pressure is
ΔC_p,root, the pressure on that plane inside the Mach cone from the root leading edge is
ΔC_p,root·(1/π)·arccos(βy/x) (the conical solution for a step in surface incidence: half the
load on the junction line, none on the Mach line); the root trailing edge sends the same field
with the opposite sign. Both are integrated in closed form over the plane up to the body's aft
end, so a short afterbody loses the part of the carry-over that lies behind its base (the
supersonic afterbody correction); a long one recovers ΔC_p,root·c_r·d/2 (for a rectangular
fin K_B(W) → r/s, within 2 % of the slender value at λ = 0.3). The switch between the two
regimes, Eq. 3.148's βA(1+λ)(1 + 1/(βm)) > 4, is made smooth: a C¹ weight from 3 to 5.

Note the thesis's Eq. 3.146 lacks the ``+ π/4`` inside the bracket (docs/references.md §0.4);
the form below is the report's.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "carryover_supersonic",
    "carryover_weight",
    "k_body_wing",
    "k_wing_body",
    "radius_ratio",
    "roll_damping_factor",
    "roll_factors",
    "roll_forcing_factor",
    "tip_radius_ratio",
]

# At λ → 1 the closed form is 0/0; the factors are smooth there, so stay just inside.
_LAMBDA_MAX = 1.0 - 1e-4
# The roll factors' closed forms are 0/0 at τ = 1 (no fin) and smooth there: stay just outside.
_TAU_MIN = 1.0 + 1e-3


def radius_ratio(body_radius: float, span: float) -> float:
    """λ = r/(r + s): body radius at the fins over the radius of the fin tips [-]."""
    return body_radius / (body_radius + span)


def _as_output(x: NDArray[np.float64], scalar: bool) -> float | NDArray[np.float64]:
    return float(x) if scalar else x


def k_wing_body(lam: ArrayLike) -> float | NDArray[np.float64]:
    """K_W(B)(λ): lift of the fins in the presence of the body over the fins alone [-].

    Slender-body theory (NACA Report 1307; docs/references.md §1.5):
    K_W(B) = (2/π)·{(1+λ⁴)[½·atan(½(1/λ−λ)) + π/4] − λ²[(1/λ−λ) + 2·atan λ]}/(1−λ)².
    λ = r/(r+s) in [0, 1); λ = 0 gives 1 exactly.
    """
    scalar = np.ndim(lam) == 0
    x = np.clip(np.asarray(lam, dtype=float), 0.0, _LAMBDA_MAX)
    # atan(½(1/λ − λ)) = atan2(1 − λ², 2λ): finite at λ = 0 (π/2), no division by λ.
    bracket = 0.5 * np.arctan2(1.0 - x * x, 2.0 * x) + 0.25 * math.pi
    # λ²(1/λ − λ) = λ − λ³, again without dividing by λ.
    num = (1.0 + x**4) * bracket - (x - x**3) - 2.0 * x * x * np.arctan(x)
    k = (2.0 / math.pi) * num / (1.0 - x) ** 2
    return _as_output(k, scalar)


def k_body_wing(lam: ArrayLike) -> float | NDArray[np.float64]:
    """K_B(W)(λ): lift carried over onto the body by the fins, over the fins alone [-].

    K_B(W) = (1 + λ)² − K_W(B) (slender-body theory, NACA Report 1307).
    """
    scalar = np.ndim(lam) == 0
    x = np.clip(np.asarray(lam, dtype=float), 0.0, _LAMBDA_MAX)
    k = (1.0 + x) ** 2 - np.asarray(k_wing_body(x))
    return _as_output(k, scalar)


def _plane_moments(x_end: NDArray[np.float64], b: NDArray[np.float64], beta: NDArray[np.float64]):
    """∫₀^X x^k g(x) dx (k = 0, 1, 2) with g(x) = ∫₀^min(d, x/β) (1/π)·arccos(βy/x) dy, the
    spanwise integral of the unit carry-over field on a plane of width d = b/β (closed form)."""
    xx = np.maximum(x_end, 0.0)
    inner = xx <= b
    safe = np.where(inner, 1.0, xx)
    bb = np.where(inner, 0.0, b)
    ac = np.arccos(np.clip(bb / safe, -1.0, 1.0))
    root = np.sqrt(np.maximum(safe * safe - bb * bb, 0.0))
    ach = np.arccosh(np.maximum(safe / np.where(bb > 0, bb, 1.0), 1.0))
    pb = math.pi * beta
    i0 = xx**2 / (2 * pb) + bb * safe * ac / pb - safe * root / (2 * pb) - bb * bb * ach / (2 * pb)
    i1 = safe**3 / (3 * pb) + bb / pb * (safe**2 / 2 * ac - bb / 2 * root) - root**3 / (3 * pb)
    i2 = (
        safe**4 / (4 * pb)
        + bb / pb * (safe**3 / 3 * ac - bb / 6 * (safe * root + bb * bb * ach))
        - (safe * (2 * safe**2 - bb * bb) * root - bb**4 * ach) / (8 * pb)
    )
    lo = [xx**2 / (2 * pb), xx**3 / (3 * pb), xx**4 / (4 * pb)]
    return [np.where(inner, a, c) for a, c in zip(lo, [i0, i1, i2], strict=True)]


def carryover_supersonic(
    root_chord: float, body_diameter: float, afterbody: float, mach: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Carry-over lift of one fin onto the body per unit root lifting pressure ΔC_p,root/α,
    as (area [m²], first and second moments about the root leading edge [m³, m⁴]): multiply by
    ΔC_p,root/α and divide by A_ref for CNα. ``afterbody`` [m] is the body length behind the root
    trailing edge (module docstring)."""
    m = np.atleast_1d(np.asarray(mach, dtype=float))
    beta = np.sqrt(np.maximum(m * m - 1.0, 1e-12))
    b = beta * body_diameter
    c = root_chord
    le = _plane_moments(np.full_like(m, c + afterbody), b, beta)
    te = _plane_moments(np.full_like(m, afterbody), b, beta)
    area = le[0] - te[0]
    first = le[1] - (te[1] + c * te[0])
    second = le[2] - (te[2] + 2 * c * te[1] + c * c * te[0])
    return area, first, second


def carryover_weight(
    mach: ArrayLike, pair_aspect_ratio: float, taper: float, cot_le_sweep: float
) -> NDArray[np.float64]:
    """Weight of the supersonic (planar) carry-over against the slender-body K_B(W): Eq. 3.148's
    criterion c = βA(1+λ)(1 + 1/(βm)) through a C¹ smoothstep from c = 3 to c = 5 (m = cot Γ_L,
    infinite for an unswept leading edge; 0 below M 1)."""
    m = np.atleast_1d(np.asarray(mach, dtype=float))
    beta = np.sqrt(np.maximum(m * m - 1.0, 0.0))
    inv = 0.0 if cot_le_sweep <= 0 or not math.isfinite(cot_le_sweep) else 1.0 / cot_le_sweep
    crit = beta * pair_aspect_ratio * (1 + taper) + pair_aspect_ratio * (1 + taper) * inv
    t = np.clip((crit - 3.0) / 2.0, 0.0, 1.0)
    return t * t * (3 - 2 * t)


# --- roll: Barrowman's fin–body interference (thesis Eq. 3.152–3.153) ---------------------------


def tip_radius_ratio(body_radius: float, span: float) -> float:
    """τ = (s + r)/r: radius of the fin tips over the body radius at the fins [-] (∞ without a
    body)."""
    return math.inf if body_radius <= 0 else (span + body_radius) / body_radius


def roll_forcing_factor(tau: float) -> float:
    """k_T(B)(τ): roll moment of canted fins in the presence of the body over the fins alone [-]
    (Barrowman 1967; thesis Eq. 3.152). Slightly below 1 (0.935 at τ = 3), → 1 both for tiny fins
    (τ → 1) and a vanishing body (τ → ∞)."""
    if not math.isfinite(tau) or tau > 1e6:
        return 1.0
    t = max(float(tau), _TAU_MIN)
    a = math.asin((t * t - 1.0) / (t * t + 1.0))
    q = (t * t + 1.0) ** 2 / (t * t * (t - 1.0) ** 2)
    p = (t + 1.0) / (t * (t - 1.0))
    bracket = (
        math.pi**2 * (t + 1.0) ** 2 / (4.0 * t * t)
        + math.pi * q * a
        - 2.0 * math.pi * p
        + q * a * a
        - 4.0 * p * a
        + 8.0 / (t - 1.0) ** 2 * math.log((t * t + 1.0) / (2.0 * t))
    )
    return bracket / math.pi**2


def roll_damping_factor(tau: float, taper: float) -> float:
    """k_R(B)(τ, λ): roll damping of a trapezoidal fin set in the presence of the body over the
    fins alone [-] (Barrowman 1967; thesis Eq. 3.153), λ = c_t/c_r.

    With η = y/r from the axis and the chord c(η)/c_r = 1 − (1 − λ)(η − 1)/(τ − 1) on 1 ≤ η ≤ τ:
    k_R(B) = 1 + ∫c/η² dη / ∫c·η dη. The printed Eq. 3.153 has this numerator,
    (τ − λ)/τ − (1 − λ)·ln τ/(τ − 1), but a denominator whose first term (τ + 1)(τ − 1)/2 lacks
    the factor (τ − λ)/(τ − 1): the two agree for rectangular fins (λ = 1, where
    k_R(B) = 1 + 2/(τ(τ + 1))) and the printed one turns negative for tapered fins (τ = 3,
    λ = 0 gives −0.35). The form here integrates one chord law in both places.
    """
    if not math.isfinite(tau) or tau > 1e6:
        return 1.0
    t, lam = max(float(tau), _TAU_MIN), float(taper)
    num = (t - lam) / t - (1.0 - lam) / (t - 1.0) * math.log(t)
    den = (t - lam) / (t - 1.0) * (t * t - 1.0) / 2.0 - (1.0 - lam) * (t**3 - 1.0) / (
        3.0 * (t - 1.0)
    )
    return 1.0 + num / den


def roll_factors(body_radius: float, span: float, taper: float) -> tuple[float, float]:
    """(k_T(B), k_R(B)) of a fin set of exposed ``span`` and taper ratio ``taper`` on a body of
    radius ``body_radius`` at the fins: the multipliers of its roll forcing and roll damping."""
    tau = tip_radius_ratio(body_radius, span)
    return roll_forcing_factor(tau), roll_damping_factor(tau, taper)
