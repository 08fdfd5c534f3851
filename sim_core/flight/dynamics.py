"""6DoF right-hand side (thesis Eq. 3.1–3.6 with quaternion attitude, Eq. 3.26–3.36).

Frames: ENU world frame with its origin on the pad, fixed to the rotating Earth; body frame with
x along the axis toward the nose. Translation: m·a = R·F_body + m·g + m·(Coriolis + change of
centrifugal). Rotation: Euler's equations for an axisymmetric body, I·ω̇ = M − ω × (I·ω).
Attitude: q̇ = ½ q ⊗ (0, ω). Forces: thrust along +x, axial drag, normal force C_Nα·sin α at the
centre of pressure, pitch/yaw damping from the component normal forces (Σ C_Nα,i (x_i − x_cg)²)
plus jet damping ṁ (x_nozzle − x_cg)², roll forcing from fin cant and roll damping. On the rail
the motion is 1DoF along the rail with Coulomb friction; under parachutes it is 3DoF translation.

Everything here is compiled (numba, cache=True) and works on flat arrays laid out by
flight/layout.py; ``aux`` receives the intermediate quantities, and ``diagnose`` re-evaluates them
at recorded states, so the summary reuses exactly the same physics.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..propulsion.engine import (
    EA_CHOKED_FU,
    EA_CHOKED_OX,
    EA_MDOT,
    EA_OF,
    EA_P_FU,
    EA_P_OX,
    EA_P_PR,
    EA_P_REG,
    EA_PC,
    EA_RESIDUAL,
    EA_SEPARATED,
    EA_THRUST,
    engine_rhs,
    liquid_mass_properties,
)
from .layout import (
    A_CLD,
    A_CLP,
    A_CNA,
    A_S1,
    A_S2,
    A_XCP,
    C_CDA,
    C_LAG,
    CF_MACH_STEP,
    DROGUE,
    ENV_A,
    ENV_P,
    ENV_RHO,
    ENV_WE,
    ENV_WN,
    ENV_WU,
    LANDED,
    M_CG,
    M_IXX,
    M_IYY,
    M_MASS,
    M_MDOT,
    M_T,
    M_THRUST,
    MAIN,
    N_AERO,
    N_ATM,
    N_CF_MACH,
    N_MASS,
    P_ALT0_CD,
    P_AREF,
    P_CANT,
    P_CD_SCALE,
    P_CF,
    P_CF_RATIO,
    P_CG_SHIFT,
    P_CNA_SCALE,
    P_CP_SHIFT,
    P_DALT_CD,
    P_DESCENT_CDA,
    P_DH1,
    P_DH2,
    P_DMACH,
    P_DREF,
    P_G0,
    P_GRAV_MODEL,
    P_H0,
    P_HSITE,
    P_HSPLIT,
    P_LIQUID,
    P_MU_RAIL,
    P_N1,
    P_N2,
    P_NALT_CD,
    P_NCHUTE,
    P_NMACH,
    P_NTHRUST,
    P_OMEGA_N,
    P_OMEGA_U,
    P_REARTH,
    P_TBURN,
    P_UX,
    P_UY,
    P_UZ,
    P_XCF,
    P_XNOZ,
    POWERED,
    Q0,
    Q1,
    Q2,
    Q3,
    RAIL,
    VX,
    VY,
    VZ,
    W_AERO,
    W_AERO_N,
    W_CHAMBER,
    W_CHAMBER_N,
    W_ENGINE,
    W_ENGINE_N,
    W_ENV,
    W_ENV_N,
    W_FORCE,
    W_FORCE_N,
    W_GRAV,
    W_GRAV_N,
    W_LIQUID,
    W_LIQUID_N,
    W_MASS,
    W_MASS_N,
    W_ROT,
    W_ROT_N,
    W_VBODY,
    W_VBODY_N,
    WORK_SIZE,
    WX,
    WY,
    WZ,
    X_ACCEL,
    X_ALPHA,
    X_ALT,
    X_CD,
    X_CG,
    X_CHOKED,
    X_CP,
    X_MACH,
    X_MASS,
    X_MDOT,
    X_OF,
    X_P_FU,
    X_P_OX,
    X_P_PR,
    X_P_REG,
    X_PC,
    X_Q,
    X_RESID,
    X_RHO,
    X_SEP,
    X_SPEED,
    X_THRUST,
    FlightModel,
    X,
    Y,
    Z,
)


@njit(cache=True)
def altitude_msl(y: np.ndarray, par: np.ndarray) -> float:
    """Geometric altitude above mean sea level [m] on a spherical Earth of radius P_REARTH."""
    r0 = par[P_REARTH] + par[P_HSITE]
    cz = y[Z] + r0
    return math.sqrt(y[X] * y[X] + y[Y] * y[Y] + cz * cz) - par[P_REARTH]


@njit(cache=True)
def radial_velocity(y: np.ndarray, par: np.ndarray) -> float:
    """Rate of change of altitude [m/s] (velocity along the local vertical)."""
    r0 = par[P_REARTH] + par[P_HSITE]
    cz = y[Z] + r0
    r = math.sqrt(y[X] * y[X] + y[Y] * y[Y] + cz * cz)
    return (y[X] * y[VX] + y[Y] * y[VY] + cz * y[VZ]) / r


@njit(cache=True)
def atmosphere_at(h: float, par: np.ndarray, atm: np.ndarray, out: np.ndarray) -> None:
    """Interpolate the environment table at altitude h [m MSL] into out[ENV_*] (N_ATM floats:
    T [K], p [Pa], ρ [kg/m³], a [m/s], wind e/n/u [m/s]); pressure and density are interpolated
    in log space."""
    n1 = int(par[P_N1])
    n2 = int(par[P_N2])
    if h < par[P_HSPLIT]:
        f = (h - par[P_H0]) / par[P_DH1]
        if f < 0.0:
            f = 0.0
        i = int(f)
        if i > n1 - 2:
            i = n1 - 2
    else:
        f = (n1 - 1) + (h - par[P_HSPLIT]) / par[P_DH2]
        i = int(f)
        if i > n1 + n2 - 2:
            i = n1 + n2 - 2
            f = i + 1.0
    w = f - i
    for k in range(N_ATM):
        out[k] = atm[i, k] + w * (atm[i + 1, k] - atm[i, k])
    out[ENV_P] = math.exp(out[ENV_P])
    out[ENV_RHO] = math.exp(out[ENV_RHO])


@njit(cache=True)
def mass_at(t: float, mtab: np.ndarray, par: np.ndarray, out: np.ndarray) -> None:
    """Interpolate the thrust/mass table at time t into out[M_*] (N_MASS floats: t, thrust,
    mass, cg, Ixx, Iyy, mdot), holding the end rows outside the table. Switching the thrust off
    after burnout is the phase's job (see rhs), so a step ending exactly at burnout — whose last
    stage time may round a hair past it — still sees the burning motor."""
    n = int(par[P_NTHRUST])
    if t >= mtab[n - 1, M_T]:
        for k in range(N_MASS):
            out[k] = mtab[n - 1, k]
        return
    if t <= mtab[0, M_T]:
        for k in range(N_MASS):
            out[k] = mtab[0, k]
        return
    i = np.searchsorted(mtab[:, M_T], t) - 1
    if i > n - 2:
        i = n - 2
    w = (t - mtab[i, M_T]) / (mtab[i + 1, M_T] - mtab[i, M_T])
    for k in range(N_MASS):
        out[k] = mtab[i, k] + w * (mtab[i + 1, k] - mtab[i, k])


@njit(cache=True)
def grid_cell(x: float, x0: float, step: float, n: int) -> tuple[int, float]:
    """Cell index and weight of x on the uniform grid x0 + k·step (k < n), held at the ends."""
    f = (x - x0) / step
    if f < 0.0:
        f = 0.0
    i = int(f)
    if i > n - 2:
        return n - 2, 1.0
    return i, f - i


@njit(cache=True)
def aero_at(mach: float, par: np.ndarray, aero: np.ndarray, out: np.ndarray) -> None:
    """Interpolate the normal-force/damping table (uniform Mach grid) into out[A_*] (N_AERO)."""
    i, w = grid_cell(mach, 0.0, par[P_DMACH], int(par[P_NMACH]))
    for k in range(N_AERO):
        out[k] = aero[i, k] + w * (aero[i + 1, k] - aero[i, k])


@njit(cache=True)
def crossflow_ratio(crossflow_mach: float, par: np.ndarray) -> float:
    """The body lift's coefficient at cross-flow Mach number M·sin α over its value at 0
    (aero/crossflow.py), linear on the uniform grid stored in par from P_CF_RATIO."""
    i, w = grid_cell(crossflow_mach, 0.0, CF_MACH_STEP, N_CF_MACH)
    j = P_CF_RATIO + i
    return par[j] + w * (par[j + 1] - par[j])


@njit(cache=True)
def drag_at(mach: float, h: float, power_on: bool, par: np.ndarray, cdtab: np.ndarray) -> float:
    """Bilinear drag coefficient from the (power, altitude, Mach) table."""
    im, wm = grid_cell(mach, 0.0, par[P_DMACH], int(par[P_NMACH]))
    ia, wa = grid_cell(h, par[P_ALT0_CD], par[P_DALT_CD], int(par[P_NALT_CD]))
    p = 1 if power_on else 0
    c00 = cdtab[p, ia, im]
    c01 = cdtab[p, ia, im + 1]
    c10 = cdtab[p, ia + 1, im]
    c11 = cdtab[p, ia + 1, im + 1]
    return (1 - wa) * ((1 - wm) * c00 + wm * c01) + wa * ((1 - wm) * c10 + wm * c11)


@njit(cache=True)
def rotate(q: np.ndarray, vb0: float, vb1: float, vb2: float, out: np.ndarray) -> None:
    """out = R(q)·v_body: body -> world with the unit quaternion q (scalar first), Eq. 3.33."""
    a, b, c, d = q[0], q[1], q[2], q[3]
    out[0] = (
        (a * a + b * b - c * c - d * d) * vb0
        + 2 * (b * c - a * d) * vb1
        + 2 * (b * d + a * c) * vb2
    )
    out[1] = (
        2 * (b * c + a * d) * vb0
        + (a * a - b * b + c * c - d * d) * vb1
        + 2 * (c * d - a * b) * vb2
    )
    out[2] = (
        2 * (b * d - a * c) * vb0
        + 2 * (c * d + a * b) * vb1
        + (a * a - b * b - c * c + d * d) * vb2
    )


@njit(cache=True)
def rotate_inv(q: np.ndarray, v0: float, v1: float, v2: float, out: np.ndarray) -> None:
    """out = R(q)ᵀ·v_world: world -> body."""
    a, b, c, d = q[0], q[1], q[2], q[3]
    out[0] = (
        (a * a + b * b - c * c - d * d) * v0 + 2 * (b * c + a * d) * v1 + 2 * (b * d - a * c) * v2
    )
    out[1] = (
        2 * (b * c - a * d) * v0 + (a * a - b * b + c * c - d * d) * v1 + 2 * (c * d + a * b) * v2
    )
    out[2] = (
        2 * (b * d + a * c) * v0 + 2 * (c * d - a * b) * v1 + (a * a - b * b - c * c + d * d) * v2
    )


@njit(cache=True)
def gravity_world(y: np.ndarray, par: np.ndarray, h: float, out: np.ndarray) -> None:
    """Gravity vector in ENU [m/s²] toward the Earth's centre: g0·(R/(R+h))² (Eq. 3.37), or
    constant g0 straight down when P_GRAV_MODEL is 1."""
    if par[P_GRAV_MODEL] == 1.0:
        out[0] = 0.0
        out[1] = 0.0
        out[2] = -par[P_G0]
        return
    re = par[P_REARTH]
    r0 = re + par[P_HSITE]
    cx, cy, cz = y[X], y[Y], y[Z] + r0
    r = math.sqrt(cx * cx + cy * cy + cz * cz)
    # Surface value is referred to the pad's radius so that g = P_G0 exactly on the pad.
    g = par[P_G0] * (r0 / r) * (r0 / r)
    out[0] = -g * cx / r
    out[1] = -g * cy / r
    out[2] = -g * cz / r


@njit(cache=True)
def rotation_accel(y: np.ndarray, par: np.ndarray, out: np.ndarray) -> None:
    """Coriolis −2Ω×v plus the change of the centrifugal term −Ω×(Ω×Δr) away from the pad
    [m/s²]; the pad's own centrifugal part is inside normal gravity."""
    on, ou = par[P_OMEGA_N], par[P_OMEGA_U]
    vx, vy, vz = y[VX], y[VY], y[VZ]
    # Ω = (0, on, ou);  Ω × v
    cx = on * vz - ou * vy
    cy = ou * vx
    cz = -on * vx
    # Ω × (Ω × r)
    rx, ry, rz = y[X], y[Y], y[Z]
    ax = on * rz - ou * ry
    ay = ou * rx
    az = -on * rx
    bx = on * az - ou * ay
    by = ou * ax
    bz = -on * ax
    out[0] = -2.0 * cx - bx
    out[1] = -2.0 * cy - by
    out[2] = -2.0 * cz - bz


@njit(cache=True)
def parachute_cda(t: float, ph: np.ndarray, chutes: np.ndarray, par: np.ndarray) -> float:
    """Total parachute drag area [m²] at time t: every deployed chute (deploy time in ph[k],
    negative if not deployed) grows linearly over its inflation lag."""
    total = 0.0
    for k in range(int(par[P_NCHUTE])):
        td = ph[k]
        if td < 0.0 or t < td:
            continue
        lag = chutes[k, C_LAG]
        frac = 1.0 if lag <= 0.0 else min(1.0, (t - td) / lag)
        total += frac * chutes[k, C_CDA]
    return total


@njit(cache=True)
def rhs(
    t: float,
    y: np.ndarray,
    phase: int,
    ph: np.ndarray,
    model: FlightModel,
    dydt: np.ndarray,
    aux: np.ndarray,
    work: np.ndarray,
) -> None:
    """dy/dt for the current phase into ``dydt`` (N_STATE floats, the state layout of ``y``).

    ``model`` is the flight's FlightModel (simulate.Prepared.model), read by name. ``aux``
    receives the X_* outputs (α, Mach, q, thrust, mass, CG, CP, altitude, …, engine; N_AUX
    floats, zeroed first). ``work`` is scratch space (WORK_SIZE floats, blocks W_* of
    flight/layout.py) so nothing is allocated per call; its chamber-solver block persists across
    calls to warm-start the chamber-pressure solve."""
    # Each array is read out of the model once, here, by name: reading them where they are used,
    # inside the branches, measured 4-8 % slower per call (liquid and thrust-curve flights).
    par = model.par
    aero = model.aero
    cdtab = model.cd
    mtab = model.mtab
    atm = model.atm
    chutes = model.chutes
    eng = model.eng
    lines = model.lines
    tanks = model.tanks
    cea = model.cea
    for k in range(dydt.size):
        dydt[k] = 0.0
    for k in range(aux.size):
        aux[k] = 0.0
    env = work[W_ENV : W_ENV + W_ENV_N]
    mp = work[W_MASS : W_MASS + W_MASS_N]
    ac = work[W_AERO : W_AERO + W_AERO_N]
    g = work[W_GRAV : W_GRAV + W_GRAV_N]
    rot = work[W_ROT : W_ROT + W_ROT_N]
    tmp = work[W_FORCE : W_FORCE + W_FORCE_N]
    vb = work[W_VBODY : W_VBODY + W_VBODY_N]

    h = altitude_msl(y, par)
    atmosphere_at(h, par, atm, env)
    rho = env[ENV_RHO]
    a_snd = env[ENV_A]
    if par[P_LIQUID] == 1.0:
        ea = work[W_ENGINE : W_ENGINE + W_ENGINE_N]
        # The liquid mass properties go straight into the mass row's M_MASS … M_IYY.
        liquid_mass_properties(
            y,
            eng,
            tanks,
            mp[M_MASS : M_IYY + 1],
            work[W_LIQUID : W_LIQUID + W_LIQUID_N],
        )
        engine_rhs(
            t,
            y,
            phase == RAIL or phase == POWERED,
            env[ENV_P],
            eng,
            lines,
            tanks,
            cea,
            dydt,
            ea,
            work[W_CHAMBER : W_CHAMBER + W_CHAMBER_N],
        )
        mp[M_THRUST] = ea[EA_THRUST]
        mp[M_MDOT] = ea[EA_MDOT]
        aux[X_PC] = ea[EA_PC]
        aux[X_OF] = ea[EA_OF]
        aux[X_P_OX] = ea[EA_P_OX]
        aux[X_P_FU] = ea[EA_P_FU]
        aux[X_P_PR] = ea[EA_P_PR]
        aux[X_P_REG] = ea[EA_P_REG]
        aux[X_MDOT] = ea[EA_MDOT]
        aux[X_SEP] = ea[EA_SEPARATED]
        aux[X_RESID] = ea[EA_RESIDUAL]
        aux[X_CHOKED] = 0.5 * (ea[EA_CHOKED_OX] + ea[EA_CHOKED_FU])
    else:
        mass_at(t, mtab, par, mp)
        if (phase != RAIL and phase != POWERED) or t > par[P_TBURN] + 1e-9:
            mp[M_THRUST] = 0.0
            mp[M_MDOT] = 0.0
        aux[X_MDOT] = mp[M_MDOT]
    m = mp[M_MASS]
    thrust = mp[M_THRUST]
    cg = mp[M_CG] + par[P_CG_SHIFT]
    gravity_world(y, par, h, g)

    vax = y[VX] - env[ENV_WE]
    vay = y[VY] - env[ENV_WN]
    vaz = y[VZ] - env[ENV_WU]
    speed = math.sqrt(vax * vax + vay * vay + vaz * vaz)
    mach = speed / a_snd if a_snd > 0 else 0.0
    qdyn = 0.5 * rho * speed * speed
    aref = par[P_AREF]
    dref = par[P_DREF]

    aux[X_ALT] = h
    aux[X_MACH] = mach
    aux[X_Q] = qdyn
    aux[X_THRUST] = thrust
    aux[X_MASS] = m
    aux[X_CG] = cg
    aux[X_SPEED] = speed
    aux[X_RHO] = rho
    aux[X_ALPHA] = 0.0
    aux[X_CP] = 0.0
    aux[X_CD] = 0.0

    if phase == LANDED:
        aux[X_ACCEL] = 0.0
        return

    if phase == RAIL:
        ux, uy, uz = par[P_UX], par[P_UY], par[P_UZ]
        v_s = y[VX] * ux + y[VY] * uy + y[VZ] * uz
        cd = drag_at(mach, h, thrust > 0.0, par, cdtab) * par[P_CD_SCALE]
        va_s = vax * ux + vay * uy + vaz * uz
        drag = qdyn * aref * cd * (1.0 if va_s >= 0.0 else -1.0)
        g_s = g[0] * ux + g[1] * uy + g[2] * uz
        gpx, gpy, gpz = g[0] - g_s * ux, g[1] - g_s * uy, g[2] - g_s * uz
        normal = m * math.sqrt(gpx * gpx + gpy * gpy + gpz * gpz)
        drive = thrust - drag + m * g_s
        fric = par[P_MU_RAIL] * normal
        if v_s > 1e-9 or drive > fric:
            a_s = (drive - fric) / m
        else:
            a_s = 0.0  # held by the rail (static friction) until thrust overcomes weight
        dydt[X] = v_s * ux
        dydt[Y] = v_s * uy
        dydt[Z] = v_s * uz
        dydt[VX] = a_s * ux
        dydt[VY] = a_s * uy
        dydt[VZ] = a_s * uz
        aux[X_CD] = cd
        aux[X_ACCEL] = abs(a_s - g_s)
        return

    dydt[X] = y[VX]
    dydt[Y] = y[VY]
    dydt[Z] = y[VZ]
    rotation_accel(y, par, rot)

    if phase == DROGUE or phase == MAIN:
        cda = parachute_cda(t, ph, chutes, par) + par[P_DESCENT_CDA]
        k = 0.5 * rho * speed * cda / m
        dydt[VX] = -k * vax + g[0] + rot[0]
        dydt[VY] = -k * vay + g[1] + rot[1]
        dydt[VZ] = -k * vaz + g[2] + rot[2]
        aux[X_ACCEL] = k * speed
        return

    # --- 6DoF powered / coasting flight ---
    q = y[Q0 : Q3 + 1]
    rotate_inv(q, vax, vay, vaz, vb)
    lat = math.sqrt(vb[1] * vb[1] + vb[2] * vb[2])
    alpha = math.atan2(lat, vb[0]) if speed > 0.0 else 0.0
    aero_at(mach, par, aero, ac)
    cna = ac[A_CNA] * par[P_CNA_SCALE]
    xcp = ac[A_XCP] + par[P_CP_SHIFT]
    cd = drag_at(mach, h, thrust > 0.0, par, cdtab) * par[P_CD_SCALE]
    fx = thrust - qdyn * aref * cd * (1.0 if vb[0] >= 0.0 else -1.0)
    fy = 0.0
    fz = 0.0
    mx = 0.0
    my = 0.0
    mz = 0.0
    wx, wy, wz = y[WX], y[WY], y[WZ]
    if lat > 1e-12 and qdyn > 0.0:
        sa = math.sin(alpha)
        fn_lin = qdyn * aref * cna * sa
        # viscous body lift, acts at P_XCF; its coefficient depends on the cross-flow Mach
        fn_cf = qdyn * aref * par[P_CF] * crossflow_ratio(mach * sa, par) * sa * sa
        fn = fn_lin + fn_cf
        fy = -fn * vb[1] / lat
        fz = -fn * vb[2] / lat
        # Moment arm of the total: the force-weighted station of the two terms.
        xn = (fn_lin * xcp + fn_cf * par[P_XCF]) / fn if fn > 0.0 else xcp
        arm = cg - xn  # body-x position of the CP relative to the CG (negative when aft)
        my = -arm * fz
        mz = arm * fy
    if speed > 1e-6 and qdyn > 0.0:
        # Pitch/yaw damping: Σ CNα_i (x_i − x_cg)² from the tabulated sums S0, S1, S2.
        s2 = (ac[A_S2] - 2.0 * cg * ac[A_S1] + cg * cg * ac[A_CNA]) * par[P_CNA_SCALE]
        cdamp = qdyn * aref * s2 / speed
        my -= cdamp * wy
        mz -= cdamp * wz
        # Roll: forcing from fin cant, damping with p·d/(2V).
        mx += qdyn * aref * dref * (ac[A_CLD] * par[P_CANT] - ac[A_CLP] * wx * dref / (2.0 * speed))
    mdot = mp[M_MDOT]
    if mdot > 0.0:
        arm_n = par[P_XNOZ] - cg
        jet = mdot * arm_n * arm_n
        my -= jet * wy
        mz -= jet * wz

    rotate(q, fx, fy, fz, tmp)
    dydt[VX] = tmp[0] / m + g[0] + rot[0]
    dydt[VY] = tmp[1] / m + g[1] + rot[1]
    dydt[VZ] = tmp[2] / m + g[2] + rot[2]

    ixx = mp[M_IXX]
    iyy = mp[M_IYY]
    # Euler's equations, axisymmetric body (Iyy = Izz), Eq. 3.4–3.6.
    dydt[WX] = mx / ixx
    dydt[WY] = (my - (ixx - iyy) * wz * wx) / iyy
    dydt[WZ] = (mz - (iyy - ixx) * wx * wy) / iyy
    # q̇ = ½ q ⊗ (0, ω)
    a, b, c, d = q[0], q[1], q[2], q[3]
    dydt[Q0] = 0.5 * (-b * wx - c * wy - d * wz)
    dydt[Q1] = 0.5 * (a * wx + c * wz - d * wy)
    dydt[Q2] = 0.5 * (a * wy - b * wz + d * wx)
    dydt[Q3] = 0.5 * (a * wz + b * wy - c * wx)

    aux[X_ALPHA] = alpha
    aux[X_CP] = xcp
    aux[X_CD] = cd
    aux[X_ACCEL] = math.sqrt(fx * fx + fy * fy + fz * fz) / m


@njit(cache=True)
def diagnose(rec_t, rec_y, rec_ph, ph, model: FlightModel, out):
    """The right-hand side's aux outputs at every recorded state: out[i] (N_AUX floats) at
    (rec_t[i], rec_y[i], phase rec_ph[i]) with the final phase state ``ph`` — the physics the
    flight used, for the summary. Fresh scratch, so the chamber solve starts cold at the first
    record and warm-starts along the records after it."""
    dydt = np.empty(rec_y.shape[1])
    aux = np.empty(out.shape[1])
    work = np.zeros(WORK_SIZE)
    for i in range(rec_t.size):
        rhs(rec_t[i], rec_y[i], rec_ph[i], ph, model, dydt, aux, work)
        for k in range(aux.size):
            out[i, k] = aux[k]
