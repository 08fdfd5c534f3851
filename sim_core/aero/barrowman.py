"""Subsonic normal force, centre of pressure and roll coefficients (Barrowman's method).

Sources: J. S. Barrowman, *The Practical Calculation of the Aerodynamic Characteristics of
Slender Finned Vehicles* (M.S. thesis, Catholic University of America, 1967) and
J. & J. Barrowman, *The Theoretical Prediction of the Center of Pressure* (NARAM-8, 1966;
Centuri TIR-33); thesis Rose 2021 §3.1.8 (Eq. 3.60–3.70, 3.113–3.116, 3.155, 3.158).

Conventions: normal-force slopes CNα are per radian on the reference area A_ref = π d_ref²/4
(d_ref the largest body diameter); stations are metres aft of the nose tip.

Per component (linear, small angle of attack):

- nose: CNα = 2·A_base/A_ref for any shape (Eq. 3.114); CP from the nose's volume,
  x_cp = L − V/A_base (Eq. 3.115), integrated numerically from the actual outline, so it is
  exact for every profile including custom and blunt-tipped ones;
- transition (shoulder or boattail): CNα = 2·(A_aft − A_fore)/A_ref (Eq. 3.113) at Barrowman's
  frustum CP x_f + (L/3)·[1 + 1/(1 + d_f/d_a)], which equals the volume form
  x_f + (L·A_aft − V)/(A_aft − A_fore) (Eq. 3.115 generalised to a frustum);
- body tube: 0 (linear Barrowman carries no cylinder lift; viscous body lift is a later model);
- trapezoidal fin set of N = 3 or 4 fins: Eq. 3.63–3.64 with the aspect ratio of the fin *pair*,
  2s²/A_fin (docs/references.md §0.2: the thesis's printed S²/A_fin is an erratum),
  CNα_1 = 2π·(s²/A_ref)/[1 + √(1 + (β·s²/(A_fin·cos Γ_c))²)] for one fin, CNα_T = (N/2)·CNα_1,
  at the quarter point of the mean aerodynamic chord (Eq. 3.65–3.68), times the fin–body
  interference factor (below).

Compressibility enters through β = √(1 − M²) inside the fin formula (the Prandtl–Glauert /
Diederich form of Eq. 3.63; this is also what OpenRocket's subsonic numbers embed). Above
``TRANSONIC_LIMIT_MACH`` the value is held at its M = 0.8 level: the transonic and supersonic
models are a separate issue and will replace the held value.

Interference (``vehicle.aerodynamics.interference``):

- ``"barrowman"``: K = 1 + r/(s + r) on the fin-alone CNα (Barrowman 1967), r the body radius at
  the mid root chord;
- ``"pitts"``: K = K_W(B)(λ) + K_B(W)(λ) with λ = r/(r + s) (NACA Report 1307, interference.py).
  The carry-over lift K_B(W) is placed at the fin CP (slender-body theory puts it on the body
  under the fin root, within a fraction of a root chord of the fin CP at subsonic speed); one
  ComponentAero per fin set carries both parts.

Roll (per fin set, summed): C_lδ = N·CNα_1·(r + y_MA)/d_ref per radian of cant (Eq. 3.69), and
the roll damping derivative C_lp = ∂C_l/∂(p·d_ref/(2V)) by strip theory with each strip loaded
at the fin's three-dimensional slope per unit area, a = CNα_1·A_ref/A_fin:
C_lp = −2·N·CNα_1·∫ c(y) y² dy / (A_fin·d_ref²), y measured from the axis. This is Eq. 3.70
with the 1/A_fin that the printed equation lacks (it is dimensionally inconsistent without it).
Both carry Barrowman's fin–body interference for roll (thesis Eq. 3.152–3.153; interference.py):
C_lδ × k_T(B)(τ) and C_lp × k_R(B)(τ, λ), τ = (s + r)/r, whichever normal-force interference is
selected (OpenRocket applies none; on the Basic Finner they bring C_lp to Barrowman's printed
value and the wind tunnel's, tests/unit/sim_core/aero/test_roll_damping.py). Roll coefficients
take the moment on A_ref·d_ref.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, TypeVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .geometry import body_radius, fin_planform, nose_radius
from .interference import k_body_wing, k_wing_body, radius_ratio, roll_factors

if TYPE_CHECKING:  # pragma: no cover
    from ..vehicle.schema import FinSet, Nose, Transition, Vehicle

__all__ = [
    "TRANSONIC_LIMIT_MACH",
    "ComponentAero",
    "component_coefficients",
    "compressibility_beta",
    "fin_cn_alpha_single",
    "fin_cp_offset",
    "fin_interference_factor",
    "nose_outline",
    "nose_volume",
    "normal_force",
    "roll_coefficients",
    "roll_forcing",
]

TRANSONIC_LIMIT_MACH = 0.8
"""Mach number above which the subsonic fin compressibility factor is held constant."""

Scalar = float | NDArray[np.float64]
T = TypeVar("T")


@dataclass(frozen=True)
class ComponentAero:
    """Normal-force slope of one component: ``cn_alpha`` [1/rad on A_ref] (a float, or an array
    shaped like the Mach input) acting at ``cp_m`` [m aft of the nose tip]. ``kind`` is the
    component type (nose, body, transition, fins)."""

    name: str
    kind: str
    cn_alpha: Scalar
    cp_m: float


def _out(x: NDArray[np.float64], scalar: bool) -> Scalar:
    return float(x) if scalar else x


def compressibility_beta(mach: ArrayLike) -> NDArray[np.float64]:
    """β = √(1 − M²) with M held at ``TRANSONIC_LIMIT_MACH`` above it [-] (Prandtl–Glauert)."""
    m = np.minimum(np.abs(np.asarray(mach, dtype=float)), TRANSONIC_LIMIT_MACH)
    return np.sqrt(1.0 - m * m)


# --- body of revolution ------------------------------------------------------------------------


def nose_outline(nose: Nose, n: int = 4001) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(x, r) samples of the nose outline [m], x from the tip, for accurate integrals.

    The grid is graded towards the tip (x = L·t²), where blunt caps and √x-like profiles curve
    most, and includes the knots of a custom profile and both sides of the blunt cap's end so
    that corners and steps fall on samples (piecewise-linear pieces are integrated exactly).
    """
    t = np.linspace(0.0, 1.0, n)
    x = nose.length * t * t
    extra = []
    if nose.shape == "custom" and nose.profile:
        extra = [p[0] for p in nose.profile if 0.0 < p[0] < nose.length]
    if 0.0 < nose.tip_radius < nose.length:
        # The cap ends at x = r_n, where the outline may step down to the profile: sample both
        # sides so that no frustum straddles the step.
        extra += [nose.tip_radius * (1.0 - 1e-12), nose.tip_radius]
    if extra:
        x = np.unique(np.concatenate([x, np.asarray(extra, dtype=float)]))
    return x, np.asarray(nose_radius(nose, x), dtype=float)


def nose_volume(nose: Nose) -> float:
    """Volume enclosed by the nose outline [m³] (sum of frusta between outline samples)."""
    x, r = nose_outline(nose)
    return float(np.sum(math.pi * np.diff(x) * (r[1:] ** 2 + r[1:] * r[:-1] + r[:-1] ** 2) / 3))


def _nose_aero(nose: Nose, a_ref: float, x_fore: float) -> tuple[float, float]:
    """Nose CNα = 2·A_base/A_ref (Eq. 3.114) at x_cp = L − V/A_base (Eq. 3.115)."""
    r_base = float(nose_radius(nose, nose.length))
    a_base = math.pi * r_base * r_base
    cn = 2.0 * a_base / a_ref
    cp = x_fore + nose.length - nose_volume(nose) / a_base
    return cn, cp


def _transition_aero(tr: Transition, a_ref: float, x_fore: float) -> tuple[float, float]:
    """Frustum CNα = 2·(A_aft − A_fore)/A_ref (Eq. 3.113) at Barrowman's frustum CP."""
    a_f = math.pi * tr.fore_diameter**2 / 4
    a_a = math.pi * tr.aft_diameter**2 / 4
    cn = 2.0 * (a_a - a_f) / a_ref
    # Barrowman writes (1 − d_f/d_a)/(1 − (d_f/d_a)²); it equals 1/(1 + d_f/d_a), which also
    # covers the cylindrical limit (CP at mid-length, CNα = 0) without 0/0.
    cp = x_fore + tr.length / 3.0 * (1.0 + 1.0 / (1.0 + tr.fore_diameter / tr.aft_diameter))
    return cn, cp


# --- fins ------------------------------------------------------------------------------------


def fin_cn_alpha_single(fins: FinSet, a_ref: float, mach: ArrayLike = 0.0) -> Scalar:
    """CNα of one fin alone [1/rad on A_ref] (Eq. 3.63 with the fin-pair aspect ratio 2s²/A_fin).

    CNα_1 = 2π·(s²/A_ref)/[1 + √(1 + (β·s²/(A_fin·cos Γ_c))²)], Γ_c the mid-chord sweep;
    β from :func:`compressibility_beta` (held above M 0.8).
    """
    scalar = np.ndim(mach) == 0
    pl = fin_planform(fins)
    s = fins.span
    cos_gc = s / pl["lf"]  # L_F is the mid-chord line length, s/L_F = cos Γ_c
    beta = compressibility_beta(mach)
    k = beta * s * s / (pl["area"] * cos_gc)
    cn1 = 2.0 * math.pi * s * s / a_ref / (1.0 + np.sqrt(1.0 + k * k))
    return _out(cn1, scalar)


def fin_cp_offset(fins: FinSet) -> float:
    """Fin CP aft of the root leading edge [m]: x_MA + c_MA/4 (Eq. 3.65–3.68), equal to
    Barrowman's X_R(C_R + 2C_T)/(3(C_R + C_T)) + (C_R + C_T − C_R·C_T/(C_R + C_T))/6."""
    pl = fin_planform(fins)
    return pl["x_mac"] + 0.25 * pl["mac"]


def fin_interference_factor(fins: FinSet, r_body: float, option: str) -> float:
    """Fin–body interference multiplier on the fin-alone CNα [-]: ``"barrowman"`` 1 + r/(s + r),
    ``"pitts"`` K_W(B) + K_B(W) of λ = r/(r + s) (NACA Report 1307)."""
    if option == "barrowman":
        return 1.0 + r_body / (fins.span + r_body)
    if option == "pitts":
        lam = radius_ratio(r_body, fins.span)
        return float(k_wing_body(lam)) + float(k_body_wing(lam))
    raise ValueError(f"unknown interference option {option!r} (expected 'pitts' or 'barrowman')")


def _fin_root_radius(vehicle: Vehicle, fins: FinSet, x_le: float) -> float:
    # Fins usually sit on a tube; on a transition the mid-root radius is the fair average.
    return float(body_radius(vehicle, x_le + 0.5 * fins.root_chord))


def _span_moments(fins: FinSet, r: float) -> tuple[float, float]:
    """∫ c(y)·y dy and ∫ c(y)·y² dy over one fin, y from the body axis [m³, m⁴] (linear chord
    c = c_r·(1 − (1 − λ)(y − r)/s), λ = c_t/c_r)."""
    cr, s = fins.root_chord, fins.span
    lam = fins.tip_chord / cr
    i1 = cr * s / 6.0 * (3.0 * (1.0 + lam) * r + (1.0 + 2.0 * lam) * s)
    i2 = (
        cr
        * s
        / 12.0
        * (6.0 * (1.0 + lam) * r * r + 4.0 * (1.0 + 2.0 * lam) * r * s + (1.0 + 3.0 * lam) * s * s)
    )
    return i1, i2


# --- vehicle ---------------------------------------------------------------------------------


def _reference(vehicle: Vehicle) -> tuple[float, float]:
    d = vehicle.reference_diameter_m
    return d, math.pi * d * d / 4.0


_CACHE: OrderedDict[tuple[int, str], tuple[object, object]] = OrderedDict()
_CACHE_SIZE = 32


def cached_per_vehicle(vehicle: Vehicle, key: str, build: Callable[[Vehicle], T]) -> T:
    """``build(vehicle)``, memoised for the few most recent vehicle objects.

    Vehicles are immutable, and the cache holds a reference to each one it keys, so an ``id``
    can never be reused for another vehicle while its entry lives: the geometry work is then
    done once per vehicle even when a caller loops over Mach numbers one scalar at a time.
    """
    k = (id(vehicle), key)
    hit = _CACHE.get(k)
    if hit is not None and hit[0] is vehicle:
        _CACHE.move_to_end(k)
        return hit[1]  # type: ignore[return-value]
    value = build(vehicle)
    _CACHE[k] = (vehicle, value)
    while len(_CACHE) > _CACHE_SIZE:
        _CACHE.popitem(last=False)
    return value


@dataclass(frozen=True)
class _Part:
    """Mach-independent data of one component. Bodies: ``cn`` is CNα. Fins: ``cn`` is (N/2)·K,
    CNα_1 = cn1_scale/(1 + √(1 + (β·k0)²)) with k0 = s²/(A_fin cos Γ_c), and the roll arms."""

    name: str
    kind: str
    cn: float
    cp: float
    k0: float = 0.0
    cn1_scale: float = 0.0  # 2π s²/A_ref
    cant_rad: float = 0.0
    cld_per_cn1: float = 0.0  # C_lδ / CNα_1
    clp_per_cn1: float = 0.0  # C_lp / CNα_1


def _build_layout(vehicle: Vehicle) -> tuple[_Part, ...]:
    d_ref, a_ref = _reference(vehicle)
    option = vehicle.aerodynamics.interference
    parts: list[_Part] = []
    for c, (x0, x1) in zip(vehicle.components, vehicle.stations(), strict=True):
        if c.type == "nose":
            parts.append(_Part(c.name, c.type, *_nose_aero(c, a_ref, x0)))
        elif c.type == "transition":
            parts.append(_Part(c.name, c.type, *_transition_aero(c, a_ref, x0)))
        elif c.type == "body":
            parts.append(_Part(c.name, c.type, 0.0, 0.5 * (x0 + x1)))
        else:
            r = _fin_root_radius(vehicle, c, x0)
            pl = fin_planform(c)
            s, area = c.span, pl["area"]
            i1, i2 = _span_moments(c, r)
            k = fin_interference_factor(c, r, option)
            k_t, k_r = roll_factors(r, s, c.tip_chord / c.root_chord)
            parts.append(
                _Part(
                    c.name,
                    c.type,
                    0.5 * c.count * k,
                    x0 + fin_cp_offset(c),
                    k0=s * s / (area * (s / pl["lf"])),
                    cn1_scale=2.0 * math.pi * s * s / a_ref,
                    cant_rad=math.radians(c.cant_deg),
                    # Spanwise CP r + y_MA = i1/area: a trapezoid's MAC station is its centroid.
                    cld_per_cn1=k_t * c.count * (i1 / area) / d_ref,
                    clp_per_cn1=-2.0 * k_r * c.count * i2 / (area * d_ref * d_ref),
                )
            )
    return tuple(parts)


def _layout(vehicle: Vehicle) -> tuple[_Part, ...]:
    return cached_per_vehicle(vehicle, "barrowman", _build_layout)


def _cn1(part: _Part, mach: ArrayLike) -> NDArray[np.float64]:
    """Single-fin CNα (Eq. 3.63 with the pair aspect ratio) from the cached planform numbers."""
    k = compressibility_beta(mach) * part.k0
    return part.cn1_scale / (1.0 + np.sqrt(1.0 + k * k))


def component_coefficients(vehicle: Vehicle, mach: ArrayLike = 0.0) -> list[ComponentAero]:
    """CNα [1/rad on A_ref] and CP [m aft of the nose tip] of every component, in file order.

    Also the pitch-damping input: the flight core forms Σ CNα_i·(x_i − x_cg)² from these pairs.
    ``mach`` may be an array; each ``cn_alpha`` then has its shape (only fins depend on Mach).
    """
    scalar = np.ndim(mach) == 0
    zero = np.zeros(np.shape(mach))
    out: list[ComponentAero] = []
    for p in _layout(vehicle):
        cn = p.cn * _cn1(p, mach) if p.kind == "fins" else zero + p.cn
        out.append(ComponentAero(p.name, p.kind, _out(cn, scalar), p.cp))
    return out


def normal_force(vehicle: Vehicle, mach: ArrayLike = 0.0) -> tuple[Scalar, Scalar]:
    """Whole-vehicle (CNα [1/rad on A_ref], CP [m aft of the nose tip]) (Eq. 3.155, 3.158):
    the sum of the component slopes and their moment-weighted station."""
    scalar = np.ndim(mach) == 0
    parts = component_coefficients(vehicle, mach)
    cn = np.asarray(sum(np.asarray(p.cn_alpha) for p in parts), dtype=float)
    moment = np.asarray(sum(np.asarray(p.cn_alpha) * p.cp_m for p in parts), dtype=float)
    safe = np.where(np.abs(cn) > 1e-12, cn, 1.0)
    cp = np.where(np.abs(cn) > 1e-12, moment / safe, np.nan)
    return _out(cn, scalar), _out(cp, scalar)


def roll_coefficients(vehicle: Vehicle, mach: ArrayLike = 0.0) -> tuple[Scalar, Scalar]:
    """(C_lδ [per radian of fin cant], C_lp [per unit p·d_ref/(2V)]), moments on A_ref·d_ref,
    summed over fin sets (Eq. 3.69; Eq. 3.70 corrected, see the module docstring).

    The roll moment is q·A_ref·d_ref·(C_lδ·δ + C_lp·p·d_ref/(2V)); C_lp < 0 opposes the roll.
    """
    scalar = np.ndim(mach) == 0
    cld = np.zeros(np.shape(mach))
    clp = np.zeros(np.shape(mach))
    for p in _layout(vehicle):
        if p.kind == "fins":
            cn1 = _cn1(p, mach)
            cld = cld + p.cld_per_cn1 * cn1
            clp = clp + p.clp_per_cn1 * cn1
    return _out(cld, scalar), _out(clp, scalar)


def roll_forcing(vehicle: Vehicle, mach: ArrayLike = 0.0) -> Scalar:
    """Roll-moment coefficient at zero roll rate from the fin sets' cant, Σ C_lδ,i·δ_i [-]
    (δ_i = ``cant_deg`` in radians; on A_ref·d_ref)."""
    scalar = np.ndim(mach) == 0
    total = np.zeros(np.shape(mach))
    for p in _layout(vehicle):
        if p.kind == "fins":
            total = total + p.cld_per_cn1 * p.cant_rad * _cn1(p, mach)
    return _out(total, scalar)
