"""The one home of the flat arrays' layouts that cross into the compiled flight core.

Every index the hot path uses is a name here (or, for the engine's own arrays, in
propulsion/engine.py, and for the phase state and event slots in flight/phases.py): the state
vector ``y``, the parameter vector ``par``, the table columns, the scratch array ``work``, the
aux outputs, phases, events and status codes, and ``FlightModel``, the named tuple of arrays the
compiled code reads. Numba folds module-level integers into the compiled code, so named indices
cost nothing and keep the hot path free of Python objects and dicts, and it compiles a named
tuple like a plain one. tests/unit/sim_core/flight/test_layout.py checks that every array's
names cover its slots once each and that the blocks neither overlap nor leave gaps.

Numba does not take slices as globals, so a block of an array is a start and a size
(``W_ENV``, ``W_ENV_N``) and is read as ``work[W_ENV : W_ENV + W_ENV_N]``.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..aero.crossflow import CROSSFLOW_MACH_STEP, N_CROSSFLOW_MACH
from ..atmosphere import environment as _env

# --- state vector y (N_STATE floats) ----------------------------------------------------------
# Rigid body: position ENU [m] relative to the pad, velocity [m/s] in the same (Earth-fixed)
# frame, attitude quaternion body -> ENU (scalar first), body angular rates [rad/s].
X, Y, Z, VX, VY, VZ, Q0, Q1, Q2, Q3, WX, WY, WZ = range(13)
N_RIGID = WZ + 1  # where the engine states start
# Liquid-engine states after the rigid body (propulsion/engine.py integrates them). Every flight
# carries them, so one compiled loop serves both motor kinds; a thrust-curve motor leaves them 0.
(
    Y_MOX,  # liquid oxidiser mass [kg]
    Y_MFU,  # liquid fuel mass [kg]
    Y_MPR,  # pressurant gas mass in the bottle [kg]
    Y_MUOX,  # ullage gas mass, oxidiser tank [kg]
    Y_TUOX,  # ullage gas temperature, oxidiser tank [K]
    Y_MUFU,  # ullage gas mass, fuel tank [kg]
    Y_TUFU,  # ullage gas temperature, fuel tank [K]
) = range(N_RIGID, N_RIGID + 7)
N_ENGINE_STATES = Y_TUFU + 1 - N_RIGID
N_STATE = N_RIGID + N_ENGINE_STATES

# State groups, [start, end): each has its own absolute tolerance (integrate.rkf45_step).
POS0, POS1 = X, Z + 1  # position, P_ATOL_POS
VEL0, VEL1 = VX, VZ + 1  # velocity, P_ATOL_VEL
ATT0, ATT1 = Q0, Q3 + 1  # quaternion, P_ATOL_ATT
RATE0, RATE1 = WX, WZ + 1  # body rates, P_ATOL_RATE
ENG0, ENG1 = N_RIGID, N_STATE  # engine states, P_ATOL_ENGINE

# --- phases -----------------------------------------------------------------------------------
RAIL, POWERED, COAST, DROGUE, MAIN, LANDED = range(6)
PHASE_NAMES = ("rail", "powered", "coast", "drogue", "main", "landed")
N_PHASES = LANDED + 1

# --- scalar parameters par[] (N_PAR floats, filled by simulate.prepare) ------------------------
(
    P_AREF,  # reference area [m²]
    P_DREF,  # reference diameter [m]
    P_LRAIL,  # rail travel [m]
    P_MU_RAIL,  # rail friction coefficient [-]
    P_UX,  # rail direction unit vector (ENU) [-]
    P_UY,
    P_UZ,
    P_HSITE,  # pad elevation above MSL [m]
    P_OMEGA_N,  # Earth rotation vector in ENU, north and up [rad/s] (0 when switched off)
    P_OMEGA_U,
    P_G0,  # surface gravity [m/s²]
    P_REARTH,  # Earth radius [m]
    P_GRAV_MODEL,  # 0 inverse square, 1 constant
    P_DMACH,  # aero and drag table Mach spacing [-]
    P_NMACH,  # aero table rows
    P_H0,  # atmosphere grid: first altitude [m MSL], spacing up to P_HSPLIT [m], its rows,
    P_DH1,
    P_N1,
    P_HSPLIT,  # the altitude where the coarse part starts [m MSL], its spacing [m], its rows
    P_DH2,
    P_N2,
    P_ALT0_CD,  # drag table altitude grid: start [m MSL], spacing [m], count
    P_DALT_CD,
    P_NALT_CD,
    P_TBURN,  # end of thrust [s] (liquids: the pad limit simulate.LIQUID_PAD_LIMIT_S)
    P_XNOZ,  # nozzle exit station from the nose tip [m]
    P_CANT,  # fin cant [rad]
    P_CD_SCALE,  # drag multiplier [-]
    P_CNA_SCALE,  # normal-force multiplier [-]
    P_CP_SHIFT,  # CP shift [m], + aft
    P_CG_SHIFT,  # CG shift [m], + aft
    P_NCHUTE,  # number of parachutes in use (rows of the chute table that count)
    P_TMAX,  # flight time limit [s]
    P_RTOL,  # relative tolerance [-]
    P_ATOL_POS,  # absolute tolerances per state group: position [m], velocity [m/s],
    P_ATOL_VEL,
    P_ATOL_ATT,  # quaternion [-], body rates [rad/s]
    P_ATOL_RATE,
    P_HMAX,  # largest step [s]
    P_HMIN,  # smallest step before the flight is declared failed [s]
    P_EVENT_TOL,  # event time tolerance [s]
    P_NTHRUST,  # rows of the thrust/mass table
    P_DESCENT_CDA,  # body drag area used in parachute descent [m²]
    P_LIQUID,  # 1 for a pressure-fed liquid engine, 0 for a thrust-curve motor
    P_ATOL_ENGINE,  # absolute tolerance of the engine states [kg, K]
    P_CF,  # body cross-flow lift C_N,cf / sin²α on A_ref at M·sin α = 0 (aero/crossflow.py)
    P_XCF,  # where it acts [m aft of the nose tip]
    P_MAX_STEPS,  # work budget: attempted (accepted + rejected) steps per flight
    P_MAX_RHS,  # work budget: right-hand-side evaluations per flight
) = range(49)
# Then, last, the cross-flow coefficient's ratio to its M·sin α = 0 value on aero/crossflow.py's
# uniform grid of the cross-flow Mach number M·sin α (step CF_MACH_STEP, N_CF_MACH points, held
# past it): par[P_CF_RATIO : P_CF_RATIO + N_CF_MACH].
P_CF_RATIO = P_MAX_RHS + 1
N_CF_MACH = N_CROSSFLOW_MACH
CF_MACH_STEP = CROSSFLOW_MACH_STEP
N_PAR = P_CF_RATIO + N_CF_MACH

# --- aero table columns (uniform Mach grid) ----------------------------------------------------
# CNα [1/rad], CP [m from the tip], Σ CNα,i·x_i [m/rad] and Σ CNα,i·x_i² [m²/rad] (pitch damping),
# roll forcing per rad of cant [-] and roll damping [-].
A_CNA, A_XCP, A_S1, A_S2, A_CLD, A_CLP = range(6)
N_AERO = A_CLP + 1

# --- thrust / mass table columns (time grid) ----------------------------------------------------
# time [s], thrust [N], mass [kg], CG [m from the tip], Ixx, Iyy about the CG [kg·m²], mass flow
# [kg/s]. M_MASS..M_IYY is the order of propulsion/engine.py's liquid_mass_properties output.
M_T, M_THRUST, M_MASS, M_CG, M_IXX, M_IYY, M_MDOT = range(7)
N_MASS = M_MDOT + 1

# --- parachute table columns ------------------------------------------------------------------
# drag area [m²], trigger (TRIG_*), deploy altitude above the pad [m], inflation lag [s].
C_CDA, C_TRIGGER, C_ALT, C_LAG = range(4)
N_CHUTE_COLS = C_LAG + 1
TRIG_APOGEE, TRIG_ALTITUDE = 0, 1

# --- environment row ------------------------------------------------------------------------
# dynamics.atmosphere_at interpolates the atm table (atmosphere/environment.py's columns) at the
# current altitude into work[W_ENV : W_ENV + N_ATM], pressure and density out of log space.
N_ATM = _env.N_COLS
ENV_T = _env.T_COL  # temperature [K]
ENV_P = _env.LNP_COL  # pressure [Pa] (the table holds ln p)
ENV_RHO = _env.LNRHO_COL  # density [kg/m³] (the table holds ln ρ)
ENV_A = _env.A_COL  # speed of sound [m/s]
ENV_WE, ENV_WN, ENV_WU = _env.WE_COL, _env.WN_COL, _env.WU_COL  # wind east, north, up [m/s]

# --- scratch array work[] (WORK_SIZE floats) ----------------------------------------------------
# Allocated once per flight by integrate.fly_compiled (and dynamics.diagnose) so the right-hand
# side allocates nothing per call. Each block starts where the previous one ends, so they cannot
# overlap. The chamber-solver block persists between calls (warm start); the others are
# rewritten by every call before they are read.
W_ENV, W_ENV_N = 0, N_ATM  # environment row, ENV_* order
W_MASS, W_MASS_N = W_ENV + W_ENV_N, N_MASS  # thrust/mass row, M_* order (liquids: see rhs)
W_AERO, W_AERO_N = W_MASS + W_MASS_N, N_AERO  # aero row, A_* order
W_GRAV, W_GRAV_N = W_AERO + W_AERO_N, 3  # gravity vector, ENU [m/s²]
W_ROT, W_ROT_N = W_GRAV + W_GRAV_N, 3  # Coriolis + change of centrifugal, ENU [m/s²]
W_FORCE, W_FORCE_N = W_ROT + W_ROT_N, 3  # body force rotated to ENU [N]
W_VBODY, W_VBODY_N = W_FORCE + W_FORCE_N, 3  # air-relative velocity, body frame [m/s]
# The engine's blocks hold layouts of propulsion/engine.py (which imports this module, so the
# sizes are stated here; the engine refuses to import if its layouts outgrow them):
W_CHAMBER, W_CHAMBER_N = W_VBODY + W_VBODY_N, 8  # chamber-pressure solver state, SW_* order
W_LIQUID, W_LIQUID_N = W_CHAMBER + W_CHAMBER_N, 5  # liquid_mass_properties scratch, tank row
W_ENGINE, W_ENGINE_N = W_LIQUID + W_LIQUID_N, 17  # engine outputs, EA_* order
WORK_SIZE = W_ENGINE + W_ENGINE_N

# --- auxiliary outputs written by the right-hand side (N_AUX floats) --------------------------
(
    X_ALPHA,  # angle of attack [rad]
    X_MACH,  # Mach number [-]
    X_Q,  # dynamic pressure [Pa]
    X_THRUST,  # thrust [N]
    X_MASS,  # mass [kg]
    X_CG,  # CG [m from the tip], shift included
    X_CP,  # CP at α = 0 [m from the tip], shift included (0 off the 6DoF phases)
    X_ALT,  # altitude MSL [m]
    X_ACCEL,  # magnitude of the non-gravitational (sensed) acceleration [m/s²]
    X_SPEED,  # airspeed [m/s]
    X_RHO,  # air density [kg/m³]
    X_CD,  # drag coefficient, scale included [-]
    X_PC,  # chamber pressure [Pa]
    X_OF,  # mixture ratio [-]
    X_P_OX,  # oxidiser tank (ullage) pressure [Pa]
    X_P_FU,  # fuel tank (ullage) pressure [Pa]
    X_P_PR,  # pressurant bottle pressure [Pa]
    X_P_REG,  # regulator outlet pressure [Pa]
    X_MDOT,  # propellant mass flow [kg/s]
    X_SEP,  # 1 when the nozzle flow separates (Summerfield)
    X_RESID,  # chamber-pressure solve residual [kg/s]
    X_CHOKED,  # venturis choked: 1 both, 0.5 one, 0 none
) = range(22)
N_AUX = X_CHOKED + 1

# --- event records ----------------------------------------------------------------------------
# For liquid engines "burnout" is the cut-off when a propellant runs out.
E_RAIL, E_BURNOUT, E_APOGEE, E_DROGUE, E_MAIN, E_IMPACT = range(6)
EVENT_NAMES = ("rail_exit", "burnout", "apogee", "drogue_deploy", "main_deploy", "impact")
N_EVENTS = E_IMPACT + 1

# --- integrator status ------------------------------------------------------------------------
OK, ERR_STEP, ERR_NONFINITE, ERR_TIMEOUT, ERR_RAIL, ERR_BUDGET = range(6)
STATUS_NAMES = (
    "ok",
    "step size underflow",
    "non-finite state",
    "time limit",
    "never left the rail",
    "work budget exhausted",
)
N_STATUS = ERR_BUDGET + 1

# --- work budget ------------------------------------------------------------------------------
# Hard ceilings of P_MAX_STEPS / P_MAX_RHS: the compiled loop falls back to them when handed a
# budget that is not a finite positive number, and FlightOptions never derives or accepts more.
# 2e7 steps are ~60 s of a thrust-curve flight and ~200 s of a liquid one (3 and 10 µs per step
# measured), inside the worker's 900 s task limit.
MAX_STEPS_LIMIT = 20_000_000
MAX_RHS_LIMIT = 7 * MAX_STEPS_LIMIT + 20_000


# --- the model ----------------------------------------------------------------------------------
class FlightModel(NamedTuple):
    """The arrays the compiled flight reads (``simulate.Prepared.model``), by name.

    Numba compiles a named tuple of arrays like a plain tuple (cached as well), and the compiled
    code reads it by attribute, so a plain tuple in the wrong order fails to compile instead of
    flying with the wrong table.
    """

    par: np.ndarray  # (N_PAR,) the P_* slots
    aero: np.ndarray  # (Mach rows, N_AERO) A_* columns on the uniform Mach grid (P_DMACH)
    cd: np.ndarray  # (2, altitude rows, Mach rows) drag coefficient, [0] power off, [1] on
    mtab: np.ndarray  # (P_NTHRUST, N_MASS) M_* columns versus time; two dry rows for liquids
    atm: np.ndarray  # (P_N1 + P_N2, N_ATM) environment table, atmosphere/environment.py columns
    chutes: np.ndarray  # (max(P_NCHUTE, 1), N_CHUTE_COLS) C_* columns
    eng: np.ndarray  # (N_ENG,) the E_* slots of propulsion/engine.py
    lines: np.ndarray  # (2, LINE_N_PARAMS) oxidiser and fuel lines, LINE_* of propulsion/feed.py
    tanks: np.ndarray  # (2, rows, 5) per tank versus liquid mass, T_* of propulsion/tanks.py
    cea: np.ndarray  # (N_PROPS, P_c rows, O/F rows) PROP_* layers of propulsion/cea.py


def slot_names(prefix: str, size: int) -> tuple[str, ...]:
    """Names of this module's integer constants ``prefix…`` with values in [0, size), in value
    order (the slot names of one array, e.g. ``slot_names("P_", N_PAR)``); for messages and
    the layout test."""
    found = [(v, k) for k, v in globals().items() if k.startswith(prefix) and type(v) is int]
    return tuple(k for v, k in sorted(found) if 0 <= v < size)
