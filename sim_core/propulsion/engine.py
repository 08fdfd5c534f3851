"""Pressure-fed liquid engine on the flight's hot path (thesis §3.1.6–3.1.7).

Each right-hand-side call:
1. pressurant bottle: isentropic expansion of a fixed volume, T = T₀ (m/m₀)^(γ−1) (Eq. 3.57),
   p = m R T / V (Eq. 3.56); the regulator passes min(set pressure, bottle pressure);
2. each propellant tank: ullage volume = tank volume − liquid volume (Eq. 3.55), ullage pressure by
   the ideal gas law; venturi inflow (Eq. 3.59, unchoked relation past the critical ratio);
   the ullage temperature follows the adiabatic mixing of Eq. 3.58 in rate form,
   dT_u/dt = ṁ_in (T_bottle − T_u)/m_u;
3. chamber pressure by mass conservation (§3.1.7): the line flows from tank − chamber pressure
   through the losses (feed.py) must equal the nozzle flow P_c·A_t/c*(P_c, O/F) from the CEA
   table; a bracketed Illinois root-find on P_c, warm-started from the previous call, to a
   relative 1e-10;
4. thrust from the isentropic nozzle with each run's own throat and exit (nozzle.py, Eq. 3.47).

The state carries both liquid masses, the bottle gas mass and each ullage's gas mass and
temperature. A main-valve opening ramp (``startup_time``) scales the line flows as a valve whose
effective area grows linearly from 5 % to 100 %: ΔP_line(ṁ) = s²·(p_tank − p_c).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from ..flight.layout import (
    N_ENGINE_STATES,
    N_RIGID,
    W_CHAMBER_N,
    W_ENGINE_N,
    W_LIQUID_N,
    Y_MFU,
    Y_MOX,
    Y_MPR,
    Y_MUFU,
    Y_MUOX,
    Y_TUFU,
    Y_TUOX,
)
from .cea import PROP_CSTAR, PROP_GAMMA, PROP_R, PROP_T, _bilinear, _cell, cea_table
from .engine_file import GASES
from .feed import (
    LINE_INJ_COEF,
    LINE_MINOR_COEF,
    LINE_PIPE_D,
    LINE_PIPE_L,
    LINE_PIPE_ROUGHNESS,
    LINE_VALVE_COEF,
    RE_TURBULENT,
    LineParams,
    darcy_friction_factor,
    haaland_friction_factor,
)
from .nozzle import divergence_efficiency, nozzle_thrust
from .tanks import (
    T_CG,
    T_IXX,
    T_IYY,
    T_SURFACE,
    liquid_props_at,
    liquid_table,
    tank_volume,
    venturi_mass_flow,
)

# --- engine states ---------------------------------------------------------------------------
# The engine's states Y_MOX … Y_TUFU (N_ENGINE_STATES of them, after the N_RIGID rigid-body
# states) are indices into the flight's state vector and live with it in flight/layout.py; they
# are imported from here too. The engine's own initial states (EngineArrays.y0) are
# y[N_RIGID:], so Y_* - N_RIGID indexes them.

# Rows of ``lines`` and ``tanks``: one per propellant.
PROP_OX, PROP_FU = 0, 1

# --- engine parameter vector eng (N_ENG floats, filled by engine_arrays) -----------------------
(
    E_AT,  # nozzle throat area [m²]
    E_AE,  # nozzle exit area [m²]
    E_ETA_M,  # divergence (momentum) efficiency of the nozzle's half angle [-]
    E_ETA_K,  # nozzle (kinetic) efficiency [-]
    E_RHO_OX,  # liquid densities [kg/m³], oxidiser and fuel
    E_RHO_FU,
    E_MU_OX,  # liquid viscosities [Pa·s]
    E_MU_FU,
    E_VT_OX,  # tank volumes [m³]
    E_VT_FU,
    E_CDA_V_OX,  # pressurant venturis' Cd·A [m²]
    E_CDA_V_FU,
    E_R_GAS,  # pressurant gas constant [J/(kg·K)]
    E_GAMMA_GAS,  # pressurant ratio of specific heats [-]
    E_V_PR,  # bottle volume [m³]
    E_M_PR0,  # bottle gas mass at ignition [kg]
    E_T_PR0,  # bottle gas temperature at ignition [K]
    E_P_REG,  # regulator set pressure [Pa]
    E_T_OPEN,  # main-valve opening time [s] (0: open at once)
    E_LNPC0,  # CEA table grid: ln P_c first and last [ln Pa], count,
    E_LNPC1,
    E_NPC,
    E_MR0,  # then O/F first and last [-], count
    E_MR1,
    E_NMR,
    E_M_DRY,  # dry vehicle mass [kg], CG [m from the tip], Ixx, Iyy about its CG [kg·m²]
    E_X_DRY,
    E_IXX_DRY,
    E_IYY_DRY,
    E_X_PR,  # bottle station [m from the tip]
    E_X_TOP_OX,  # tank top (fore end) stations [m from the tip]
    E_X_TOP_FU,
) = range(32)
N_ENG = E_X_TOP_FU + 1

PC_MIN = 1.0e3  # Pa: below this the chamber is considered unlit
_PC_RTOL = 1e-9  # relative; the flows then balance to ~1e-9 of the total

# --- engine outputs ea (N_EA floats: work[W_ENGINE : W_ENGINE + W_ENGINE_N]) ------------------
(
    EA_THRUST,  # thrust [N]
    EA_MDOT,  # propellant mass flow into the chamber [kg/s]
    EA_PC,  # chamber pressure [Pa] (0 unlit)
    EA_OF,  # mixture ratio [-]
    EA_P_OX,  # oxidiser and fuel tank (ullage) pressures [Pa]
    EA_P_FU,
    EA_P_PR,  # bottle pressure [Pa]
    EA_P_REG,  # regulator outlet pressure [Pa]
    EA_MDOT_OX,  # oxidiser and fuel mass flows [kg/s]
    EA_MDOT_FU,
    EA_PE,  # nozzle exit pressure [Pa]
    EA_SEPARATED,  # 1 when the nozzle flow separates (Summerfield), else 0
    EA_RESIDUAL,  # chamber-pressure solve residual [kg/s]
    EA_CHOKED_OX,  # 1 when that tank's pressurant venturi is choked, else 0
    EA_CHOKED_FU,
    EA_MV_OX,  # pressurant mass flows into the oxidiser and fuel tanks [kg/s]
    EA_MV_FU,
) = range(17)
N_EA = EA_MV_FU + 1

# --- chamber-pressure solver state (``wk``: work[W_CHAMBER : W_CHAMBER + W_CHAMBER_N]) --------
# Kept between right-hand-side calls: each call warm-starts from the previous one's solution.
(
    SW_PC,  # previous chamber pressure [Pa] (warm start of the solve; 0 before the first)
    SW_MDOT_OX,  # line mass flows [kg/s] at the last residual evaluated
    SW_MDOT_FU,
    SW_MACH_E,  # exit-Mach guess handed to the nozzle [-]; nothing writes it: 0, no guess
    SW_N_OX,  # the lines' local loss exponents n = d ln ΔP / d ln ṁ [-]
    SW_N_FU,
    SW_X_OX,  # the lines' Colebrook roots 1/√f [-] (warm start of the friction solve)
    SW_X_FU,
) = range(8)
N_SOLVER_WORK = SW_X_FU + 1

# --- liquid_mass_properties output ---------------------------------------------------------------
# Mass [kg], CG [m from the tip], Ixx, Iyy about the CG [kg·m²]: the order of the flight's
# thrust/mass row M_MASS … M_IYY, which dynamics.rhs hands it as ``out`` (test_layout checks).
LMP_MASS, LMP_CG, LMP_IXX, LMP_IYY = range(4)
N_LMP = LMP_IYY + 1
N_TANK_COLS = T_SURFACE + 1  # one row of a tank table (its scratch needs this many floats)

# The flight's work array reserves a block for each of these layouts (flight/layout.py, which
# cannot import this module: it is imported by it). A layout that outgrew its block would write
# into the next block without any error, so it fails here, at import, instead.
if N_SOLVER_WORK != W_CHAMBER_N or N_EA != W_ENGINE_N or N_TANK_COLS != W_LIQUID_N:
    raise ImportError(
        "flight/layout.py's engine work blocks do not match propulsion/engine.py's layouts: "
        f"W_CHAMBER_N {W_CHAMBER_N} vs N_SOLVER_WORK {N_SOLVER_WORK}, W_ENGINE_N {W_ENGINE_N} "
        f"vs N_EA {N_EA}, W_LIQUID_N {W_LIQUID_N} vs N_TANK_COLS {N_TANK_COLS}"
    )


@dataclass(frozen=True)
class EngineArrays:
    """Flat arrays for the compiled engine: parameters (N_ENG, the E_* slots), packed lines
    (2, LINE_N_PARAMS) and tank tables (2, rows, N_TANK_COLS), rows PROP_OX and PROP_FU, the CEA
    chamber table (N_PROPS, n_pc, n_mr), and the initial engine states (N_ENGINE_STATES, the
    flight's y[N_RIGID:], indexed Y_* - N_RIGID)."""

    eng: np.ndarray
    lines: np.ndarray
    tanks: np.ndarray
    cea: np.ndarray
    y0: np.ndarray


def _line(line) -> np.ndarray:
    return LineParams(
        pipe_diameter_m=line.pipe_diameter,
        pipe_length_m=line.pipe_length,
        roughness_m=line.roughness,
        n_bends=line.bends,
        k_bend=line.k_bend,
        k_fittings=line.k_fittings,
        valve_cvs=tuple(line.valve_cv),
        injector_cda_m2=line.injector_cda,
        injector_dp_ref_pa=line.injector_dp_ref,
        injector_mdot_ref_kgps=line.injector_mdot_ref,
        injector_rho_ref_kgpm3=line.injector_rho_ref,
    ).pack()


def loaded_masses(engine) -> tuple[float, float]:
    """Liquid oxidiser and fuel masses at ignition [kg]: fill fraction × tank volume × density."""
    ox, fu = engine.oxidizer, engine.fuel
    return (
        ox.fill_fraction * tank_volume(ox.tank) * ox.density,
        fu.fill_fraction * tank_volume(fu.tank) * fu.density,
    )


def pressurant_gas(engine) -> tuple[float, float]:
    """(R [J/(kg·K)], γ) of the pressurant gas."""

    return GASES[engine.pressurant.gas]


def engine_arrays(
    engine, dry_mass: float, dry_cg: float, dry_ixx: float, dry_iyy: float
) -> EngineArrays:
    """Set-up for one flight: everything the compiled engine needs, built once."""
    ox, fu, pr = engine.oxidizer, engine.fuel, engine.pressurant
    r_gas, gamma = pressurant_gas(engine)
    m_ox, m_fu = loaded_masses(engine)
    table = cea_table(engine.propellants.oxidizer, engine.propellants.fuel)
    e = np.zeros(N_ENG)
    e[E_AT] = math.pi * engine.nozzle.throat_diameter**2 / 4
    e[E_AE] = math.pi * engine.nozzle.exit_diameter**2 / 4
    e[E_ETA_M] = divergence_efficiency(math.radians(engine.nozzle.half_angle_deg))
    e[E_ETA_K] = engine.nozzle.efficiency
    e[E_RHO_OX], e[E_RHO_FU] = ox.density, fu.density
    e[E_MU_OX], e[E_MU_FU] = ox.viscosity, fu.viscosity
    e[E_VT_OX], e[E_VT_FU] = tank_volume(ox.tank), tank_volume(fu.tank)
    e[E_CDA_V_OX] = ox.venturi_cd * math.pi * ox.venturi_throat_diameter**2 / 4
    e[E_CDA_V_FU] = fu.venturi_cd * math.pi * fu.venturi_throat_diameter**2 / 4
    e[E_R_GAS], e[E_GAMMA_GAS] = r_gas, gamma
    e[E_V_PR] = pr.volume
    e[E_M_PR0] = pr.pressure * pr.volume / (r_gas * pr.temperature)
    e[E_T_PR0] = pr.temperature
    e[E_P_REG] = engine.regulator.pressure
    e[E_T_OPEN] = engine.startup_time
    e[E_LNPC0] = math.log(table.pc_grid_pa[0])
    e[E_LNPC1] = math.log(table.pc_grid_pa[-1])
    e[E_NPC] = table.pc_grid_pa.size
    e[E_MR0], e[E_MR1], e[E_NMR] = table.mr_grid[0], table.mr_grid[-1], table.mr_grid.size
    e[E_M_DRY], e[E_X_DRY], e[E_IXX_DRY], e[E_IYY_DRY] = dry_mass, dry_cg, dry_ixx, dry_iyy
    e[E_X_PR] = pr.station
    e[E_X_TOP_OX] = ox.tank.fore_station
    e[E_X_TOP_FU] = fu.tank.fore_station
    # Rows PROP_OX, PROP_FU.
    tanks = np.stack(
        [liquid_table(ox.tank, ox.density, m_ox), liquid_table(fu.tank, fu.density, m_fu)]
    )
    lines = np.stack([_line(ox.line), _line(fu.line)])
    y0 = np.zeros(N_ENGINE_STATES)  # the flight's y[N_RIGID:]
    y0[Y_MOX - N_RIGID], y0[Y_MFU - N_RIGID], y0[Y_MPR - N_RIGID] = m_ox, m_fu, e[E_M_PR0]
    for prop, m_liq, i_mass, i_temp in ((ox, m_ox, Y_MUOX, Y_TUOX), (fu, m_fu, Y_MUFU, Y_TUFU)):
        t_u = prop.ullage_temperature or pr.temperature
        v_u = tank_volume(prop.tank) - m_liq / prop.density
        y0[i_mass - N_RIGID] = prop.tank_pressure * v_u / (r_gas * t_u)
        y0[i_temp - N_RIGID] = t_u
    return EngineArrays(e, lines, tanks, np.ascontiguousarray(table.props), y0)


# ------------------------------------------------------------------------------ compiled part


@njit(cache=True)
def chamber_properties(eng, cea, pc, mr):
    """(T_c, γ, R, c*) from the CEA table at (P_c, O/F), bilinear in (ln P_c, O/F), clamped."""
    lp = math.log(pc) if pc > 0.0 else -1.0e300
    i, a = _cell(lp, eng[E_LNPC0], eng[E_LNPC1], int(eng[E_NPC]))
    j, b = _cell(mr, eng[E_MR0], eng[E_MR1], int(eng[E_NMR]))
    return (
        _bilinear(cea, PROP_T, i, j, a, b),
        _bilinear(cea, PROP_GAMMA, i, j, a, b),
        _bilinear(cea, PROP_R, i, j, a, b),
        _bilinear(cea, PROP_CSTAR, i, j, a, b),
    )


@njit(cache=True)
def _pipe_dp(m, rho, mu, diameter, length, roughness, x0):
    """Pipe friction loss [Pa] (Eq. 3.53), x = 1/√f, the Colebrook–White root (Eq. 3.54)
    found by Newton from ``x0`` (the previous call's root: one iteration along a trajectory),
    and the loss's exponent n = d ln ΔP/d ln ṁ = 2 + d ln f/d ln Re, from the implicit-function
    derivative of Colebrook. The laminar and transitional range goes through
    feed.darcy_friction_factor (exponent 1 laminar, about 1.75 across the blend)."""
    if m <= 0.0 or length <= 0.0:
        return 0.0, x0, 2.0
    area = 0.25 * math.pi * diameter * diameter
    v = m / (rho * area)
    re = rho * v * diameter / mu
    q = (length / diameter) * 0.5 * rho * v * v
    if re <= RE_TURBULENT:
        n_lam = 1.0 if re < 2300.0 else 1.75
        return darcy_friction_factor(re, roughness / diameter) * q, x0, n_lam
    a = roughness / diameter / 3.7
    b = 2.51 / re
    x = x0
    if not x > 0.0:
        x = 1.0 / math.sqrt(haaland_friction_factor(re, roughness / diameter))
    ln10 = math.log(10.0)
    for _ in range(30):
        arg = a + b * x
        dx = (x + 2.0 * math.log10(arg)) / (1.0 + 2.0 * b / (ln10 * arg))
        x -= dx
        if abs(dx) <= 1e-14 * x:
            break
    # F(x, Re) = x + 2 log10(a + b x) = 0 with b = 2.51/Re: d ln x/d ln Re = (2bx/(ln10·arg))
    # / (x (1 + 2b/(ln10·arg))), and f = 1/x² gives d ln f/d ln Re = −2 d ln x/d ln Re.
    arg = a + b * x
    c = 2.0 * b / (ln10 * arg)
    dlnx = c / (1.0 + c)
    return q / (x * x), x, 2.0 - 2.0 * dlnx


@njit(cache=True)
def _cstar(eng, cea, pc, mr):
    """c* alone from the CEA table (the solve needs nothing else)."""
    lp = math.log(pc) if pc > 0.0 else -1.0e300
    i, a = _cell(lp, eng[E_LNPC0], eng[E_LNPC1], int(eng[E_NPC]))
    j, b = _cell(mr, eng[E_MR0], eng[E_MR1], int(eng[E_NMR]))
    return _bilinear(cea, PROP_CSTAR, i, j, a, b)


@njit(cache=True)
def _cstar_grad(eng, cea, pc, mr):
    """c* [m/s] and its partial derivatives ∂c*/∂P_c [m/s/Pa], ∂c*/∂(O/F) from the bilinear
    (ln P_c, O/F) cell of the CEA table."""
    npc, nmr = int(eng[E_NPC]), int(eng[E_NMR])
    lp = math.log(pc)
    i, a = _cell(lp, eng[E_LNPC0], eng[E_LNPC1], npc)
    j, b = _cell(mr, eng[E_MR0], eng[E_MR1], nmr)
    c00, c10 = cea[PROP_CSTAR, i, j], cea[PROP_CSTAR, i + 1, j]
    c01, c11 = cea[PROP_CSTAR, i, j + 1], cea[PROP_CSTAR, i + 1, j + 1]
    c = (1.0 - b) * ((1.0 - a) * c00 + a * c10) + b * ((1.0 - a) * c01 + a * c11)
    dc_da = (1.0 - b) * (c10 - c00) + b * (c11 - c01)
    dc_db = (1.0 - a) * (c01 - c00) + a * (c11 - c10)
    da_dlnp = (npc - 1) / (eng[E_LNPC1] - eng[E_LNPC0])
    db_dmr = (nmr - 1) / (eng[E_MR1] - eng[E_MR0])
    return c, dc_da * da_dlnp / pc, dc_db * db_dmr


@njit(cache=True)
def line_flow(
    dp: float, rho: float, mu: float, params: np.ndarray, guess: float, x_guess: float
) -> tuple[float, float, float]:
    """Mass flow [kg/s] through a line for pressure drop ``dp`` [Pa] (inverse of the loss model
    of feed.line_pressure_drop_kernel), the line's local exponent n = d ln ΔP / d ln ṁ, and the
    friction root 1/√f (for the next call's warm start).

    Newton in log space, ṁ ← ṁ·(dp/ΔP(ṁ))^(1/n), with n the exact local exponent: 2 for the
    quadratic losses (injector, valves, fittings) and 2 + d ln f/d ln Re for pipe friction;
    one or two evaluations from a warm start (``guess``)."""
    if dp <= 0.0:
        return 0.0, 2.0, x_guess
    quad = params[LINE_INJ_COEF] + params[LINE_VALVE_COEF] + params[LINE_MINOR_COEF]
    m = guess
    if not m > 0.0:
        m = math.sqrt(dp * rho / quad) if quad > 0.0 else 1e-3
    n = 2.0
    x = x_guess
    for _ in range(60):
        d_quad = quad * m * m / rho
        d_pipe, x, n_pipe = _pipe_dp(
            m, rho, mu, params[LINE_PIPE_D], params[LINE_PIPE_L], params[LINE_PIPE_ROUGHNESS], x
        )
        d = d_quad + d_pipe
        n = (2.0 * d_quad + n_pipe * d_pipe) / d
        # Newton on ln ΔP(ln ṁ) = ln dp with the exact local exponent: quadratic, so once the
        # step is below 1e-7 the updated flow is exact to ~1e-14 and needs no further check.
        m_new = m * (dp / d) ** (1.0 / n)
        if abs(m_new - m) <= 1e-7 * m_new:
            return m_new, n, x
        m = m_new
    return m, n, x


@njit(cache=True)
def _residual(pc, p_ox, p_fu, s2, eng, lines, cea, wk):
    """Line flows minus nozzle flow at chamber pressure pc [kg/s]; the line flows, exponents and
    Colebrook roots go to wk's SW_* slots."""
    m_ox, n_ox, wk[SW_X_OX] = line_flow(
        s2 * (p_ox - pc), eng[E_RHO_OX], eng[E_MU_OX], lines[PROP_OX], wk[SW_MDOT_OX], wk[SW_X_OX]
    )
    m_fu, n_fu, wk[SW_X_FU] = line_flow(
        s2 * (p_fu - pc), eng[E_RHO_FU], eng[E_MU_FU], lines[PROP_FU], wk[SW_MDOT_FU], wk[SW_X_FU]
    )
    if m_ox > 0.0:
        wk[SW_MDOT_OX] = m_ox
    if m_fu > 0.0:
        wk[SW_MDOT_FU] = m_fu
    wk[SW_N_OX] = n_ox
    wk[SW_N_FU] = n_fu
    mr = m_ox / m_fu if m_fu > 0.0 else eng[E_MR1]
    return m_ox + m_fu - pc * eng[E_AT] / _cstar(eng, cea, pc, mr)


@njit(cache=True)
def solve_chamber(p_ox, p_fu, s2, eng, lines, cea, wk):
    """Chamber pressure [Pa] balancing feed and nozzle flows. ``wk`` is the solver state
    (N_SOLVER_WORK floats, SW_* slots): wk[SW_PC] the previous solution (warm start), then the
    line flows, the lines' local exponents and their Colebrook roots. Returns
    (pc, residual [kg/s]); pc = 0 when the tanks cannot push any flow into a lit chamber."""
    hi = min(p_ox, p_fu)
    if hi <= PC_MIN:
        wk[SW_MDOT_OX] = 0.0
        wk[SW_MDOT_FU] = 0.0
        return 0.0, 0.0
    lo = PC_MIN
    g = wk[SW_PC]
    # Fast path: Newton from the previous solution. Locally ΔP ∝ ṁⁿ on each line, so
    # dṁ/dP_c = −ṁ/(n (p_tank − P_c)); the nozzle adds −A_t/c*. Two or three iterations reach
    # the tolerance along a trajectory; anything unusual falls back to the bracketed search.
    if lo < g < hi:
        pc = g
        for _ in range(6):
            f = _residual(pc, p_ox, p_fu, s2, eng, lines, cea, wk)
            m_ox, m_fu = wk[SW_MDOT_OX], wk[SW_MDOT_FU]
            if not (m_ox > 0.0 and m_fu > 0.0):
                break
            # Exact slope: line flows fall as ṁ/(n Δp); the nozzle flow P_c·A_t/c* changes with
            # P_c directly and through c*(P_c, O/F), O/F moving as the two lines respond
            # differently. Newton is then quadratic: two evaluations along a trajectory.
            dox = -m_ox / (wk[SW_N_OX] * (p_ox - pc))
            dfu = -m_fu / (wk[SW_N_FU] * (p_fu - pc))
            mr = m_ox / m_fu
            cs, dc_dp, dc_dmr = _cstar_grad(eng, cea, pc, mr)
            dmr = mr * (dox / m_ox - dfu / m_fu)
            dnoz = eng[E_AT] / cs - pc * eng[E_AT] / (cs * cs) * (dc_dp + dc_dmr * dmr)
            slope = dox + dfu - dnoz
            step = -f / slope
            if abs(step) <= _PC_RTOL * pc:
                # pc already meets the tolerance; the line flows in wk belong to it.
                wk[SW_PC] = pc
                return pc, f
            pc_new = pc + step
            if not (lo < pc_new < hi) or not math.isfinite(pc_new):
                break
            pc = pc_new
    flo = math.nan
    fhi = math.nan
    if lo < g < hi:
        a, b = g * (1.0 - 1e-3), min(g * (1.0 + 1e-3), hi)
        fa = _residual(a, p_ox, p_fu, s2, eng, lines, cea, wk)
        fb = _residual(b, p_ox, p_fu, s2, eng, lines, cea, wk)
        if fa > 0.0 and fb <= 0.0:
            lo, hi, flo, fhi = a, b, fa, fb
    if math.isnan(flo):
        flo = _residual(lo, p_ox, p_fu, s2, eng, lines, cea, wk)
        fhi = _residual(hi, p_ox, p_fu, s2, eng, lines, cea, wk)
        if flo <= 0.0:
            return 0.0, 0.0
        if fhi >= 0.0:
            wk[SW_PC] = hi
            return hi, fhi
    side = 0
    pc = 0.5 * (lo + hi)
    fpc = 0.0
    for _ in range(200):
        pc = (lo * fhi - hi * flo) / (fhi - flo)
        if not (lo < pc < hi):
            pc = 0.5 * (lo + hi)
        fpc = _residual(pc, p_ox, p_fu, s2, eng, lines, cea, wk)
        if fpc > 0.0:
            lo, flo = pc, fpc
            if side == -1:
                fhi *= 0.5
            side = -1
        else:
            hi, fhi = pc, fpc
            if side == 1:
                flo *= 0.5
            side = 1
        if hi - lo <= _PC_RTOL * hi:
            break
    wk[SW_PC] = pc
    return pc, fpc


@njit(cache=True)
def engine_rhs(t, y, running, p_amb, eng, lines, tanks, cea, dydt, ea, wk):
    """Engine state derivatives into dydt[Y_MOX … Y_TUFU] and engine outputs into ``ea``
    (N_EA floats, EA_* slots); ``wk`` is the chamber solver's state (SW_* slots), kept between
    calls. ``y`` and ``dydt`` are the flight's whole state vector and its derivative.

    ``running``: the main valves are open (rail and powered phases)."""
    r_gas = eng[E_R_GAS]
    gam = eng[E_GAMMA_GAS]
    m_pr = max(y[Y_MPR], 0.0)
    t_pr = eng[E_T_PR0] * (m_pr / eng[E_M_PR0]) ** (gam - 1.0) if m_pr > 0.0 else eng[E_T_PR0]
    p_pr = m_pr * r_gas * t_pr / eng[E_V_PR]
    p_reg = min(eng[E_P_REG], p_pr)
    m_ox = max(y[Y_MOX], 0.0)
    m_fu = max(y[Y_MFU], 0.0)
    v_ox = max(eng[E_VT_OX] - m_ox / eng[E_RHO_OX], 1e-9)
    v_fu = max(eng[E_VT_FU] - m_fu / eng[E_RHO_FU], 1e-9)
    p_ox = y[Y_MUOX] * r_gas * y[Y_TUOX] / v_ox
    p_fu = y[Y_MUFU] * r_gas * y[Y_TUFU] / v_fu
    mv_ox = venturi_mass_flow(p_reg, t_pr, p_ox, eng[E_CDA_V_OX], gam, r_gas)
    mv_fu = venturi_mass_flow(p_reg, t_pr, p_fu, eng[E_CDA_V_FU], gam, r_gas)
    pc = 0.0
    resid = 0.0
    md_ox = 0.0
    md_fu = 0.0
    thrust = 0.0
    pe = 0.0
    sep = False
    if running and m_ox > 0.0 and m_fu > 0.0:
        s = 1.0
        if eng[E_T_OPEN] > 0.0 and t < eng[E_T_OPEN]:
            s = 0.05 + 0.95 * t / eng[E_T_OPEN]
        pc, resid = solve_chamber(p_ox, p_fu, s * s, eng, lines, cea, wk)
        if pc > 0.0:
            md_ox = wk[SW_MDOT_OX]
            md_fu = wk[SW_MDOT_FU]
            mr = md_ox / md_fu
            tc, g, rc, cstar = chamber_properties(eng, cea, pc, mr)
            thrust, _md, pe, sep = nozzle_thrust(
                pc,
                g,
                rc,
                tc,
                cstar,
                eng[E_AT],
                eng[E_AE],
                eng[E_ETA_M],
                eng[E_ETA_K],
                p_amb,
                wk[SW_MACH_E],
            )
            if thrust < 0.0:
                thrust = 0.0
    dydt[Y_MOX] = -md_ox
    dydt[Y_MFU] = -md_fu
    dydt[Y_MPR] = -(mv_ox + mv_fu)
    dydt[Y_MUOX] = mv_ox
    dydt[Y_MUFU] = mv_fu
    dydt[Y_TUOX] = mv_ox * (t_pr - y[Y_TUOX]) / y[Y_MUOX] if y[Y_MUOX] > 0.0 else 0.0
    dydt[Y_TUFU] = mv_fu * (t_pr - y[Y_TUFU]) / y[Y_MUFU] if y[Y_MUFU] > 0.0 else 0.0
    crit = (2.0 / (gam + 1.0)) ** (gam / (gam - 1.0))
    ea[EA_THRUST] = thrust
    ea[EA_MDOT] = md_ox + md_fu
    ea[EA_PC] = pc
    ea[EA_OF] = md_ox / md_fu if md_fu > 0.0 else 0.0
    ea[EA_P_OX] = p_ox
    ea[EA_P_FU] = p_fu
    ea[EA_P_PR] = p_pr
    ea[EA_P_REG] = p_reg
    ea[EA_MDOT_OX] = md_ox
    ea[EA_MDOT_FU] = md_fu
    ea[EA_PE] = pe
    ea[EA_SEPARATED] = 1.0 if sep else 0.0
    ea[EA_RESIDUAL] = resid
    ea[EA_CHOKED_OX] = 1.0 if p_reg > 0.0 and p_ox / p_reg <= crit else 0.0
    ea[EA_CHOKED_FU] = 1.0 if p_reg > 0.0 and p_fu / p_reg <= crit else 0.0
    ea[EA_MV_OX] = mv_ox
    ea[EA_MV_FU] = mv_fu


@njit(cache=True)
def _liquid_column(tanks, prop, mass, tmp):
    """(mass, CG [m from the tip], Iyy, Ixx about its own CG, liquid surface [m]) of the liquid
    column of ``mass`` [kg] of propellant ``prop`` (``tmp``: scratch, as
    :func:`liquid_mass_properties`)."""
    liquid_props_at(tanks, prop, mass, tmp)
    return mass, tmp[T_CG], tmp[T_IYY], tmp[T_IXX], tmp[T_SURFACE]


@njit(cache=True)
def liquid_mass_properties(y, eng, tanks, out, tmp):
    """Mass [kg], CG [m from the tip], Ixx, Iyy about the CG [kg·m²] of the dry vehicle plus the
    two liquid columns, the bottle gas (at the bottle) and the ullage gas (midway between the
    tank top and the liquid surface), Eq. 3.159, into out[LMP_*] (N_LMP floats). ``y`` is the
    flight's whole state vector; ``tmp`` is scratch for one tank row (≥ N_TANK_COLS floats)."""
    m = eng[E_M_DRY]
    mx = m * eng[E_X_DRY]
    parts_m = 0.0
    # First pass: mass and first moment.
    m_ox, x_ox, iyy_ox, ixx_ox, s_ox = _liquid_column(tanks, PROP_OX, max(y[Y_MOX], 0.0), tmp)
    m_fu, x_fu, iyy_fu, ixx_fu, s_fu = _liquid_column(tanks, PROP_FU, max(y[Y_MFU], 0.0), tmp)
    m_pr = max(y[Y_MPR], 0.0)
    x_pr = eng[E_X_PR]
    m_uo = max(y[Y_MUOX], 0.0)
    x_uo = 0.5 * (eng[E_X_TOP_OX] + s_ox)
    m_uf = max(y[Y_MUFU], 0.0)
    x_uf = 0.5 * (eng[E_X_TOP_FU] + s_fu)
    parts_m = m_ox + m_fu + m_pr + m_uo + m_uf
    m += parts_m
    mx += m_ox * x_ox + m_fu * x_fu + m_pr * x_pr + m_uo * x_uo + m_uf * x_uf
    cg = mx / m
    iyy = (
        eng[E_IYY_DRY]
        + eng[E_M_DRY] * (eng[E_X_DRY] - cg) ** 2
        + iyy_ox
        + m_ox * (x_ox - cg) ** 2
        + iyy_fu
        + m_fu * (x_fu - cg) ** 2
        + m_pr * (x_pr - cg) ** 2
        + m_uo * (x_uo - cg) ** 2
        + m_uf * (x_uf - cg) ** 2
    )
    out[LMP_MASS] = m
    out[LMP_CG] = cg
    out[LMP_IXX] = eng[E_IXX_DRY] + ixx_ox + ixx_fu
    out[LMP_IYY] = iyy
