"""Index constants of the flat arrays that cross into the compiled flight core.

Numba folds module-level integers into the compiled code, so named indices cost nothing and keep
the hot path free of Python objects and dicts.
"""

from ..aero.crossflow import CROSSFLOW_MACH_STEP, N_CROSSFLOW_MACH

# --- state vector y ---------------------------------------------------------------------------
# position ENU [m] relative to the pad, velocity [m/s] in the same (Earth-fixed) frame,
# attitude quaternion body -> ENU (scalar first), body angular rates [rad/s].
X, Y, Z, VX, VY, VZ, Q0, Q1, Q2, Q3, WX, WY, WZ = range(13)
# Liquid engines add 7 states (propulsion/engine.py: liquid masses, bottle gas, ullage gas mass
# and temperature per tank); every flight carries them so one compiled loop serves both kinds.
N_RIGID = 13
N_STATE = 20
# Scratch floats the right-hand side needs (see dynamics.rhs for the slots).
WORK_SIZE = 72

# --- phases -----------------------------------------------------------------------------------
RAIL, POWERED, COAST, DROGUE, MAIN, LANDED = range(6)
PHASE_NAMES = ("rail", "powered", "coast", "drogue", "main", "landed")

# --- scalar parameters par[] ------------------------------------------------------------------
(
    P_AREF,  # reference area [m²]
    P_DREF,  # reference diameter [m]
    P_LRAIL,  # rail travel [m]
    P_MU_RAIL,  # rail friction coefficient
    P_UX,  # rail direction unit vector (ENU)
    P_UY,
    P_UZ,
    P_HSITE,  # pad elevation above MSL [m]
    P_OMEGA_N,  # Earth rotation vector in ENU [rad/s] (0 when switched off)
    P_OMEGA_U,
    P_G0,  # surface gravity [m/s²]
    P_REARTH,  # Earth radius [m]
    P_GRAV_MODEL,  # 0 inverse square, 1 constant
    P_DMACH,  # aero table Mach spacing
    P_NMACH,  # aero table rows
    P_H0,  # atmosphere grid
    P_DH1,
    P_N1,
    P_HSPLIT,
    P_DH2,
    P_N2,
    P_ALT0_CD,  # drag table altitude grid (MSL) start, spacing, count
    P_DALT_CD,
    P_NALT_CD,
    P_TBURN,  # end of thrust [s]
    P_XNOZ,  # nozzle exit station from the nose tip [m]
    P_CANT,  # fin cant [rad]
    P_CD_SCALE,  # drag multiplier
    P_CNA_SCALE,  # normal-force multiplier
    P_CP_SHIFT,  # CP shift [m], + aft
    P_CG_SHIFT,  # CG shift [m], + aft
    P_NCHUTE,  # number of parachutes
    P_TMAX,  # flight time limit [s]
    P_RTOL,
    P_ATOL_POS,
    P_ATOL_VEL,
    P_ATOL_ATT,
    P_ATOL_RATE,
    P_HMAX,  # largest step [s]
    P_HMIN,  # smallest step before the flight is declared failed [s]
    P_EVENT_TOL,  # event time tolerance [s]
    P_NTHRUST,  # rows of the thrust/mass table
    P_DESCENT_CDA,  # body drag area used in parachute descent [m²]
    P_LIQUID,  # 1 for a pressure-fed liquid engine, 0 for a thrust-curve motor
    P_ATOL_ENGINE,  # absolute tolerance of the engine states (kg, K)
    P_CF,  # body cross-flow lift C_N,cf / sin²α on A_ref at M·sin α = 0 (aero/crossflow.py)
    P_XCF,  # where it acts [m aft of the nose tip]
    P_MAX_STEPS,  # work budget: attempted (accepted + rejected) steps per flight
    P_MAX_RHS,  # work budget: right-hand-side evaluations per flight
) = range(49)
# Then the cross-flow coefficient's ratio to its M·sin α = 0 value on aero/crossflow.py's uniform
# grid of the cross-flow Mach number M·sin α (step CF_MACH_STEP, N_CF_MACH points, held past it).
P_CF_RATIO = P_MAX_RHS + 1
N_CF_MACH = N_CROSSFLOW_MACH
CF_MACH_STEP = CROSSFLOW_MACH_STEP
N_PAR = P_CF_RATIO + N_CF_MACH

# --- aero table columns (uniform Mach grid) ----------------------------------------------------
A_CNA, A_XCP, A_S1, A_S2, A_CLD, A_CLP = range(6)
N_AERO = 6

# --- thrust / mass table columns (time grid) ----------------------------------------------------
M_T, M_THRUST, M_MASS, M_CG, M_IXX, M_IYY, M_MDOT = range(7)
N_MASS = 7

# --- parachute table columns ------------------------------------------------------------------
C_CDA, C_TRIGGER, C_ALT, C_LAG = range(4)
TRIG_APOGEE, TRIG_ALTITUDE = 0, 1

# --- auxiliary outputs written by the right-hand side ----------------------------------------
(
    X_ALPHA,
    X_MACH,
    X_Q,
    X_THRUST,
    X_MASS,
    X_CG,
    X_CP,
    X_ALT,  # MSL
    X_ACCEL,  # magnitude of the non-gravitational (sensed) acceleration [m/s²]
    X_SPEED,  # airspeed [m/s]
    X_RHO,
    X_CD,
    X_PC,  # chamber pressure [Pa]
    X_OF,  # mixture ratio
    X_P_OX,  # oxidiser tank (ullage) pressure [Pa]
    X_P_FU,
    X_P_PR,  # pressurant bottle pressure [Pa]
    X_P_REG,  # regulator outlet pressure [Pa]
    X_MDOT,  # propellant mass flow [kg/s]
    X_SEP,  # 1 when the nozzle flow separates (Summerfield)
    X_RESID,  # chamber-pressure solve residual [kg/s]
    X_CHOKED,  # venturis choked: 1 both, 0.5 one, 0 none
) = range(22)
N_AUX = 22

# --- event records ----------------------------------------------------------------------------
# For liquid engines "burnout" is the cut-off when a propellant runs out.
E_RAIL, E_BURNOUT, E_APOGEE, E_DROGUE, E_MAIN, E_IMPACT = range(6)
EVENT_NAMES = ("rail_exit", "burnout", "apogee", "drogue_deploy", "main_deploy", "impact")
N_EVENTS = 6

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

# --- work budget ------------------------------------------------------------------------------
# Hard ceilings of P_MAX_STEPS / P_MAX_RHS: the compiled loop falls back to them when handed a
# budget that is not a finite positive number, and FlightOptions never derives or accepts more.
# 2e7 steps are ~60 s of a thrust-curve flight and ~200 s of a liquid one (3 and 10 µs per step
# measured), inside the worker's 900 s task limit.
MAX_STEPS_LIMIT = 20_000_000
MAX_RHS_LIMIT = 7 * MAX_STEPS_LIMIT + 20_000
