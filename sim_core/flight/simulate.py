"""``fly(vehicle, environment=None, options=None) -> FlightResult``.

Set-up happens here once per flight (tables for aerodynamics, thrust and mass, atmosphere and
wind, parachutes; the parameter vector), then the compiled integrator flies the whole trajectory,
then the recorded states are turned into the summary and time series.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field, replace

import numpy as np

from ..aero.tables import ALT_STEP_M, MACH_STEP, build_tables, mach_grid
from ..atmosphere import environment as envmod
from ..atmosphere.environment import Environment
from ..atmosphere.gravity import EARTH_RADIUS_M, EARTH_RATE_RADPS, normal_gravity
from ..propulsion.cea import N_PROPS
from ..propulsion.engine import N_ENG, N_TANK_COLS, engine_arrays
from ..propulsion.feed import LINE_N_PARAMS
from ..vehicle import Vehicle
from . import layout as L
from .integrate import REC_CAP, fly_compiled
from .layout import FlightModel
from .mass import dry_mass_properties, mass_properties, motor_mass
from .phases import PH_SIZE
from .result import FlightResult
from .summary import build_result

# A liquid vehicle still on the pad this long after ignition never lifted off.
LIQUID_PAD_LIMIT_S = 600.0
# Placeholder engine arrays (eng, lines, tanks, cea) for thrust-curve motors, in the shapes of
# FlightModel's fields with two rows per table (the liquid branch never reads them).
_NO_ENGINE = (
    np.zeros(N_ENG),
    np.zeros((2, LINE_N_PARAMS)),
    np.zeros((2, 2, N_TANK_COLS)),
    np.ones((N_PROPS, 2, 2)),
)
# What par holds before prepare fills it: a value no input produces, so a slot left unset (or
# filled under the wrong name, which leaves its own slot unset) is caught before the flight.
_PAR_UNSET = -7.0e307

# Derived work budget (FlightOptions.work_budget). Nominal need measured with `python -m sim_core
# fly`-equivalent flights, as attempted (accepted + rejected) steps / right-hand-side evaluations:
#                    default options         no parachutes           tolerances ×1e-3
#   hpr-example      483 / 3 060 (196 s)     636 / 3 972 (55 s)      1 571 / 9 594
#   osu-karman       989 / 6 126 (798 s)     2 613 / 15 828 (374 s)  2 952 / 17 922
# The default 7200 s limit gives 747 200 steps and 5 250 400 evaluations: > 250× the most any of
# these needed, and a few seconds of work (3 µs per step for a motor, 10 µs for the liquid engine)
# for a flight that never ends. The 2·max_time_s/max_step_s term keeps a flight that really runs
# at a small step limit (the integration tests' 0.02 s) within budget.
BUDGET_BASE_STEPS = 20_000
BUDGET_STEPS_PER_S = 100.0
BUDGET_RHS_PER_STEP = 7  # 6 per RKF45 attempt, the rest for event location
BUDGET_BASE_RHS = 20_000

# Bounds of FlightOptions' fields (inclusive unless said otherwise).
RTOL_RANGE = (1e-12, 0.1)
MAX_STEP_LIMIT_S = 60.0
MAX_TIME_LIMIT_S = 1e5  # ~28 h
SCALE_LIMIT = 100.0  # cd_scale, cna_scale in (0, 100]
SHIFT_LIMIT_M = 100.0
DESCENT_CDA_LIMIT_M2 = 1e4
MAX_POINTS_RANGE = (10, 100_000)
GRAVITY_MODELS = ("inverse_square", "constant")


class FlightOptionsError(ValueError):
    """Invalid flight options. ``errors`` lists ``(field, message)`` pairs."""

    def __init__(self, errors: list[tuple[str, str]]):
        self.errors = errors
        lines = "\n".join(f"  {name}: {msg}" for name, msg in errors)
        super().__init__(f"invalid flight options:\n{lines}")


def _is_number(v) -> bool:
    t = type(v)  # the exact-type test first: the ABC check is ~10× slower
    return t is float or t is int or (t is not bool and isinstance(v, numbers.Real))


def _is_int(v) -> bool:
    t = type(v)
    return t is int or (t is not bool and isinstance(v, numbers.Integral))


def _finite(v) -> bool:
    # Integers are finite (and compare exactly with the float bounds even beyond float range).
    return type(v) is int or isinstance(v, numbers.Integral) or math.isfinite(v)


def _shown(v) -> str:
    """repr of a refused value, shortened (a 400-digit JSON integer stays readable)."""
    r = repr(v)
    return r if len(r) <= 40 else r[:37] + "..."


@dataclass(frozen=True)
class FlightOptions:
    """Integration and model options, checked when built (``FlightOptionsError``).

    Tolerances: relative ``rtol`` and absolute per state group (position m, velocity m/s,
    quaternion, body rates rad/s). ``earth_rotation`` adds Coriolis and the change of the
    centrifugal term; ``gravity`` is "inverse_square" (Eq. 3.37) or "constant". Multipliers and
    shifts are the Monte Carlo model dispersions (CP/CG shifts in metres, + aft). ``max_steps``
    (attempted RKF45 steps) and ``max_rhs_evals`` (right-hand-side evaluations) are the flight's
    work budget; None derives them from ``max_time_s`` (see :meth:`work_budget`).
    """

    rtol: float = 1e-7
    atol_pos: float = 1e-3
    atol_vel: float = 1e-4
    atol_att: float = 1e-7
    atol_rate: float = 1e-6
    atol_engine: float = 1e-6
    max_step_s: float = 2.0
    min_step_s: float = 1e-10
    event_tol_s: float = 1e-9
    max_time_s: float = 7200.0
    earth_rotation: bool = True
    gravity: str = "inverse_square"
    cd_scale: float = 1.0
    cna_scale: float = 1.0
    cp_shift_m: float = 0.0
    cg_shift_m: float = 0.0
    rail_elevation_offset_deg: float = 0.0
    rail_heading_offset_deg: float = 0.0
    descent_cda_m2: float = 0.0
    max_points: int = 2000
    parachutes: tuple[str, ...] | None = None  # names to use; None = all in the file
    max_steps: int | None = None
    max_rhs_evals: int | None = None

    def __post_init__(self) -> None:
        errors = _option_errors(self)
        if errors:
            raise FlightOptionsError(errors)
        if isinstance(self.parachutes, list):
            object.__setattr__(self, "parachutes", tuple(self.parachutes))

    def work_budget(self) -> tuple[int, int]:
        """(attempted steps, right-hand-side evaluations) one flight may use before it ends as
        "work budget exhausted": ``max_steps`` / ``max_rhs_evals`` when given, else
        20 000 + 100 per second of ``max_time_s`` + 2·max_time_s/max_step_s steps and
        7 evaluations per step + 20 000, within layout's hard ceilings."""
        if self.max_steps is not None:
            steps = int(self.max_steps)
        else:
            t = self.max_time_s
            steps = BUDGET_BASE_STEPS + math.ceil(
                BUDGET_STEPS_PER_S * t + 2.0 * t / self.max_step_s
            )
            steps = min(steps, L.MAX_STEPS_LIMIT)
        if self.max_rhs_evals is not None:
            rhs = int(self.max_rhs_evals)
        else:
            rhs = min(BUDGET_RHS_PER_STEP * steps + BUDGET_BASE_RHS, L.MAX_RHS_LIMIT)
        return steps, rhs

    def scaled_tolerance(self, factor: float) -> FlightOptions:
        """The same options with every tolerance multiplied by ``factor``."""
        return replace(
            self,
            rtol=self.rtol * factor,
            atol_pos=self.atol_pos * factor,
            atol_vel=self.atol_vel * factor,
            atol_att=self.atol_att * factor,
            atol_rate=self.atol_rate * factor,
        )


def _option_errors(o: FlightOptions) -> list[tuple[str, str]]:
    """Every (field, message) FlightOptions refuses; plain comparisons (runs once per flight)."""
    errors: list[tuple[str, str]] = []

    def number(name: str, lo: float, hi: float | None = None, lo_open: bool = True) -> bool:
        """Check lo < v (lo ≤ v when not ``lo_open``) and v ≤ hi; True when the value is good."""
        v = getattr(o, name)
        if not _is_number(v):
            msg = f"must be a number (got {_shown(v)})"
        elif not _finite(v):
            msg = f"must be finite (got {_shown(v)})"
        elif ((lo < v) if lo_open else (lo <= v)) and (hi is None or v <= hi):
            return True
        elif hi is None or (lo_open and lo == 0.0 and v <= 0.0):
            msg = f"must be {'>' if lo_open else '>='} {lo:g} (got {_shown(v)})"
        else:
            msg = f"must be in {'(' if lo_open else '['}{lo:g}, {hi:g}] (got {_shown(v)})"
        errors.append((name, msg))
        return False

    number("rtol", RTOL_RANGE[0], RTOL_RANGE[1], lo_open=False)
    for name in ("atol_pos", "atol_vel", "atol_att", "atol_rate", "atol_engine", "event_tol_s"):
        number(name, 0.0)
    hmax_ok = number("max_step_s", 0.0, MAX_STEP_LIMIT_S)
    if number("min_step_s", 0.0) and hmax_ok and not o.min_step_s < o.max_step_s:
        errors.append(
            ("min_step_s", f"must be < max_step_s = {o.max_step_s!r} (got {o.min_step_s!r})")
        )
    number("max_time_s", 0.0, MAX_TIME_LIMIT_S)
    number("cd_scale", 0.0, SCALE_LIMIT)
    number("cna_scale", 0.0, SCALE_LIMIT)
    number("cp_shift_m", -SHIFT_LIMIT_M, SHIFT_LIMIT_M, lo_open=False)
    number("cg_shift_m", -SHIFT_LIMIT_M, SHIFT_LIMIT_M, lo_open=False)
    number("rail_elevation_offset_deg", -90.0, 90.0, lo_open=False)
    number("rail_heading_offset_deg", -360.0, 360.0, lo_open=False)
    number("descent_cda_m2", 0.0, DESCENT_CDA_LIMIT_M2, lo_open=False)
    lo, hi = MAX_POINTS_RANGE
    if not _is_int(o.max_points) or not lo <= o.max_points <= hi:
        errors.append(
            ("max_points", f"must be an integer in [{lo}, {hi}] (got {_shown(o.max_points)})")
        )
    for name, hi in (("max_steps", L.MAX_STEPS_LIMIT), ("max_rhs_evals", L.MAX_RHS_LIMIT)):
        v = getattr(o, name)
        if v is not None and (not _is_int(v) or not 1 <= v <= hi):
            errors.append((name, f"must be null or an integer in [1, {hi}] (got {_shown(v)})"))
    if o.gravity not in GRAVITY_MODELS:
        errors.append(
            ("gravity", f"must be 'inverse_square' or 'constant' (got {_shown(o.gravity)})")
        )
    p = o.parachutes
    if p is not None and not (isinstance(p, tuple | list) and all(isinstance(n, str) for n in p)):
        errors.append(
            ("parachutes", f"must be null or a list of parachute names (got {_shown(p)})")
        )
    if not isinstance(o.earth_rotation, bool | np.bool_):
        errors.append(("earth_rotation", f"must be true or false (got {_shown(o.earth_rotation)})"))
    return errors


@dataclass(frozen=True)
class Prepared:
    """Everything the compiled integrator needs for one flight (flat arrays, laid out as
    flight/layout.py says): the initial state ``y0`` (N_STATE), the arrays of ``model``,
    thrust-curve breakpoints ``tbreak`` [s] the integrator hits exactly, and the names of the
    parachutes in use (rows of ``chutes``)."""

    y0: np.ndarray
    par: np.ndarray
    aero: np.ndarray
    cd: np.ndarray
    mtab: np.ndarray
    atm: np.ndarray
    chutes: np.ndarray
    tbreak: np.ndarray
    eng: np.ndarray
    lines: np.ndarray
    tanks: np.ndarray
    cea: np.ndarray
    chute_names: tuple[str, ...] = field(default=())

    @property
    def model(self) -> FlightModel:
        """The arrays the compiled flight reads, as the named tuple it reads them from."""
        return FlightModel(
            par=self.par,
            aero=self.aero,
            cd=self.cd,
            mtab=self.mtab,
            atm=self.atm,
            chutes=self.chutes,
            eng=self.eng,
            lines=self.lines,
            tanks=self.tanks,
            cea=self.cea,
        )


def _rail_quaternion(elev_deg: float, heading_deg: float) -> tuple[np.ndarray, np.ndarray]:
    """Unit rail direction (ENU) and the attitude quaternion (body → ENU) pointing along it."""
    th, ps = math.radians(elev_deg), math.radians(heading_deg)
    xb = np.array([math.cos(th) * math.sin(ps), math.cos(th) * math.cos(ps), math.sin(th)])
    yb = np.array([math.cos(ps), -math.sin(ps), 0.0])
    zb = np.cross(xb, yb)
    r = np.column_stack([xb, yb, zb])
    # Shepperd's method: pick the largest of the four squared components for stability.
    tr = np.trace(r)
    cand = [tr, r[0, 0], r[1, 1], r[2, 2]]
    i = int(np.argmax(cand))
    if i == 0:
        s = math.sqrt(1.0 + tr) * 2
        q = [0.25 * s, (r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s]
    elif i == 1:
        s = math.sqrt(1.0 + r[0, 0] - r[1, 1] - r[2, 2]) * 2
        q = [(r[2, 1] - r[1, 2]) / s, 0.25 * s, (r[0, 1] + r[1, 0]) / s, (r[0, 2] + r[2, 0]) / s]
    elif i == 2:
        s = math.sqrt(1.0 + r[1, 1] - r[0, 0] - r[2, 2]) * 2
        q = [(r[0, 2] - r[2, 0]) / s, (r[0, 1] + r[1, 0]) / s, 0.25 * s, (r[1, 2] + r[2, 1]) / s]
    else:
        s = math.sqrt(1.0 + r[2, 2] - r[0, 0] - r[1, 1]) * 2
        q = [(r[1, 0] - r[0, 1]) / s, (r[0, 2] + r[2, 0]) / s, (r[1, 2] + r[2, 1]) / s, 0.25 * s]
    q = np.array(q)
    return xb, q / np.linalg.norm(q)


def thrust_mass_table(vehicle: Vehicle) -> tuple[np.ndarray, np.ndarray]:
    """(table, breakpoints): thrust, mass properties and mass flow versus time over the burn,
    on the curve's own points refined to ≥ 400 rows; breakpoints are the curve's points."""
    curve = vehicle.thrust_curve
    mm = motor_mass(vehicle)
    t = np.union1d(curve.time_s, np.linspace(0.0, curve.burn_time_s, 400))
    thrust = np.interp(t, curve.time_s, curve.thrust_n)
    impulse = curve.cumulative_impulse(t)
    itot = curve.total_impulse_ns
    prop = mm.propellant_mass * np.clip(1.0 - impulse / itot, 0.0, 1.0)
    props = mass_properties(vehicle, prop)
    tab = np.empty((t.size, L.N_MASS))
    tab[:, L.M_T] = t
    tab[:, L.M_THRUST] = thrust
    tab[:, L.M_MASS : L.M_IYY + 1] = props
    tab[:, L.M_MDOT] = thrust * mm.propellant_mass / itot
    return tab, curve.time_s[1:].copy()


def prepare(
    vehicle: Vehicle, environment: Environment | None = None, options: FlightOptions | None = None
) -> Prepared:
    """Build the tables and parameter vector for one flight (the per-flight set-up)."""
    env = environment or Environment()
    opt = options or FlightOptions()
    if opt.gravity not in ("inverse_square", "constant"):
        raise ValueError(
            f"options.gravity must be 'inverse_square' or 'constant' (got {opt.gravity!r})"
        )
    par = np.full(L.N_PAR, _PAR_UNSET)
    d = vehicle.reference_diameter_m
    par[L.P_AREF] = math.pi * d * d / 4
    par[L.P_DREF] = d
    rail = vehicle.rail
    u, q0 = _rail_quaternion(
        rail.elevation_deg + opt.rail_elevation_offset_deg,
        rail.heading_deg + opt.rail_heading_offset_deg,
    )
    par[L.P_LRAIL] = rail.length
    par[L.P_MU_RAIL] = rail.friction
    par[L.P_UX : L.P_UZ + 1] = u
    site = vehicle.site
    par[L.P_HSITE] = site.elevation
    lat = math.radians(site.latitude_deg)
    if opt.earth_rotation:
        par[L.P_OMEGA_N] = EARTH_RATE_RADPS * math.cos(lat)
        par[L.P_OMEGA_U] = EARTH_RATE_RADPS * math.sin(lat)
    else:
        par[L.P_OMEGA_N] = par[L.P_OMEGA_U] = 0.0
    par[L.P_G0] = normal_gravity(site.latitude_deg)
    par[L.P_REARTH] = EARTH_RADIUS_M
    par[L.P_GRAV_MODEL] = 0.0 if opt.gravity == "inverse_square" else 1.0

    if env.density_scale == 0.0:
        # No air: the coefficients never matter, skip building them.
        n = mach_grid().size
        aero = np.zeros((n, L.N_AERO))
        cd = np.zeros((2, 2, n))
        mach_step, alt0, alt_step = MACH_STEP, 0.0, ALT_STEP_M
        cross_k = cross_x = 0.0
        cross_ratio = (1.0,) * L.N_CF_MACH
    else:
        tabs = build_tables(vehicle)
        aero, cd = tabs.aero, tabs.cd
        mach_step, alt0, alt_step = tabs.mach_step, tabs.alt0_m, tabs.alt_step_m
        cross_k, cross_x = tabs.crossflow_k, tabs.crossflow_x_m
        cross_ratio = tabs.crossflow_ratio or (1.0,) * L.N_CF_MACH
    par[L.P_DMACH] = mach_step
    par[L.P_NMACH] = aero.shape[0]
    par[L.P_ALT0_CD] = alt0 + 0.0
    par[L.P_DALT_CD] = alt_step
    par[L.P_NALT_CD] = cd.shape[1]
    par[L.P_H0] = envmod.H0
    par[L.P_DH1] = envmod.DH1
    par[L.P_N1] = envmod.N1
    par[L.P_HSPLIT] = envmod.H_SPLIT
    par[L.P_DH2] = envmod.DH2
    par[L.P_N2] = envmod.N2

    y0 = np.zeros(L.N_STATE)
    y0[L.Q0 : L.Q3 + 1] = q0
    if vehicle.engine is not None:
        dry = dry_mass_properties(vehicle)
        ea = engine_arrays(vehicle.engine, dry.mass_kg, dry.cg_m, dry.ixx, dry.iyy)
        eng, lines, tanks, cea = ea.eng, ea.lines, ea.tanks, ea.cea
        y0[L.N_RIGID :] = ea.y0
        # The motor table only carries the dry properties (unused by the liquid branch).
        mtab = np.zeros((2, L.N_MASS))
        mtab[:, L.M_T] = (0.0, 1.0)
        mtab[:, L.M_MASS : L.M_IYY + 1] = (dry.mass_kg, dry.cg_m, dry.ixx, dry.iyy)
        tbreak = np.zeros(0)
        par[L.P_LIQUID] = 1.0
        par[L.P_TBURN] = LIQUID_PAD_LIMIT_S
    else:
        mtab, tbreak = thrust_mass_table(vehicle)
        par[L.P_LIQUID] = 0.0
        par[L.P_TBURN] = vehicle.thrust_curve.burn_time_s
        eng, lines, tanks, cea = _NO_ENGINE
    par[L.P_NTHRUST] = mtab.shape[0]
    par[L.P_XNOZ] = vehicle.nozzle_station_m
    par[L.P_CANT] = math.radians(_cant(vehicle))
    par[L.P_CD_SCALE] = vehicle.aerodynamics.cd_scale * opt.cd_scale
    par[L.P_CNA_SCALE] = vehicle.aerodynamics.cna_scale * opt.cna_scale
    par[L.P_CP_SHIFT] = opt.cp_shift_m
    par[L.P_CF], par[L.P_XCF] = cross_k, cross_x
    par[L.P_CF_RATIO : L.P_CF_RATIO + L.N_CF_MACH] = cross_ratio
    par[L.P_CG_SHIFT] = opt.cg_shift_m
    par[L.P_TMAX] = opt.max_time_s
    par[L.P_RTOL] = opt.rtol
    par[L.P_ATOL_POS] = opt.atol_pos
    par[L.P_ATOL_VEL] = opt.atol_vel
    par[L.P_ATOL_ATT] = opt.atol_att
    par[L.P_ATOL_RATE] = opt.atol_rate
    par[L.P_ATOL_ENGINE] = opt.atol_engine
    par[L.P_HMAX] = opt.max_step_s
    par[L.P_HMIN] = opt.min_step_s
    par[L.P_EVENT_TOL] = opt.event_tol_s
    par[L.P_DESCENT_CDA] = opt.descent_cda_m2
    par[L.P_MAX_STEPS], par[L.P_MAX_RHS] = opt.work_budget()

    chutes_used = [
        c for c in vehicle.parachutes if opt.parachutes is None or c.name in opt.parachutes
    ]
    chutes = np.zeros((max(len(chutes_used), 1), L.N_CHUTE_COLS))
    for k, c in enumerate(chutes_used):
        chutes[k, L.C_CDA] = c.cd_area
        chutes[k, L.C_TRIGGER] = L.TRIG_APOGEE if c.trigger == "apogee" else L.TRIG_ALTITUDE
        chutes[k, L.C_ALT] = c.altitude or 0.0
        chutes[k, L.C_LAG] = c.lag
    par[L.P_NCHUTE] = len(chutes_used)
    check_par_filled(par)

    return Prepared(
        y0,
        par,
        np.ascontiguousarray(aero),
        np.ascontiguousarray(cd),
        np.ascontiguousarray(mtab),
        env.table(),
        chutes,
        tbreak,
        eng,
        lines,
        tanks,
        cea,
        tuple(c.name for c in chutes_used),
    )


def check_par_filled(par: np.ndarray) -> None:
    """Raise RuntimeError naming every slot of ``par`` that prepare left unset (a bug there, not
    bad input: every slot is written on every path)."""
    unset = np.flatnonzero(par == _PAR_UNSET)
    if unset.size:
        names = L.slot_names("P_", L.N_PAR)
        shown = [
            names[i] if i < L.P_CF_RATIO else f"P_CF_RATIO + {i - L.P_CF_RATIO}" for i in unset
        ]
        raise RuntimeError(f"prepare left par slots unset: {', '.join(shown)}")


def _cant(vehicle: Vehicle) -> float:
    for c in vehicle.components:
        if c.type == "fins":
            return c.cant_deg
    return 0.0


def run(prep: Prepared):
    """Run the compiled integrator on prepared arrays; returns the raw buffers."""
    rec_t = np.empty(REC_CAP)
    rec_y = np.empty((REC_CAP, prep.y0.size))
    rec_ph = np.empty(REC_CAP, dtype=np.int64)
    ev_t = np.empty(L.N_EVENTS)
    ev_y = np.zeros((L.N_EVENTS, prep.y0.size))
    ph = np.empty(PH_SIZE)
    status, nrec, nsteps, nrej, nrhs = fly_compiled(
        prep.y0, prep.model, prep.tbreak, ph, rec_t, rec_y, rec_ph, ev_t, ev_y
    )
    return dict(
        status=int(status),
        rec_t=rec_t[:nrec],
        rec_y=rec_y[:nrec],
        rec_ph=rec_ph[:nrec],
        ev_t=ev_t,
        ev_y=ev_y,
        ph=ph,
        steps=int(nsteps),
        rejected=int(nrej),
        rhs_evals=int(nrhs),
    )


def fly(
    vehicle: Vehicle, environment: Environment | None = None, options: FlightOptions | None = None
) -> FlightResult:
    """Fly ``vehicle`` from the pad to impact in ``environment`` (US76, no wind by default)."""
    opt = options or FlightOptions()
    prep = prepare(vehicle, environment, opt)
    raw = run(prep)
    return build_result(vehicle, prep, raw, opt.max_points)
