"""Runge–Kutta–Fehlberg 4(5) with error control and in-step event location (thesis Alg. 3.1).

Step control (thesis Eq. 3.16–3.17): the embedded 4th/5th-order difference ε estimates the local
error; with the mixed tolerance scale sᵢ = atolᵢ + rtol·max(|yᵢ|, |yᵢ_new|) the step is accepted
when max |εᵢ|/sᵢ ≤ 1, and the next step is Δt·0.9·err^(−1/5) (growth at most ×5). A rejected step
shrinks by 0.9·err^(−1/4): the 1/4 exponent is Press et al.'s, so one reduction is normally
enough. The 5th-order solution is the one kept (local extrapolation), as in the thesis.

Events (rail exit, apogee, parachute deploys, impact) are found as sign changes of event
functions over an accepted step, then located inside it by the Illinois variant of regula falsi
on the step length, each trial being a fresh RKF step from the step's start; the located time is
accurate to ``P_EVENT_TOL``. Known-time events (burnout, thrust-curve breakpoints) are hit exactly
by clipping the step.

Every flight ends in bounded work whatever numbers it is handed: a step the error control wants
shorter than ``P_HMIN`` — rejected, or accepted (a step limit ``P_HMAX`` of 0 or below ``P_HMIN``,
a start step below it, steps shrinking while still accepted) — ends it as a step-size underflow,
and the work budget (``P_MAX_STEPS`` attempted steps, ``P_MAX_RHS`` right-hand-side evaluations)
ends one that still makes no progress (a NaN time limit, a step limit of 0 with ``P_HMIN`` 0).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .dynamics import rhs
from .layout import (
    ATT1,
    COAST,
    E_BURNOUT,
    E_IMPACT,
    ERR_BUDGET,
    ERR_NONFINITE,
    ERR_RAIL,
    ERR_STEP,
    ERR_TIMEOUT,
    LANDED,
    MAX_RHS_LIMIT,
    MAX_STEPS_LIMIT,
    N_AUX,
    N_EVENTS,
    OK,
    P_ATOL_ATT,
    P_ATOL_ENGINE,
    P_ATOL_POS,
    P_ATOL_RATE,
    P_ATOL_VEL,
    P_EVENT_TOL,
    P_HMAX,
    P_HMIN,
    P_MAX_RHS,
    P_MAX_STEPS,
    P_RTOL,
    P_TBURN,
    P_TMAX,
    POS1,
    POWERED,
    Q0,
    Q1,
    Q2,
    Q3,
    RAIL,
    RATE1,
    VEL1,
    VX,
    VY,
    VZ,
    WORK_SIZE,
    FlightModel,
)
from .phases import N_EVENT_SLOTS, apply_event, event_values

# Fehlberg's coefficients (thesis Table 3.3).
_A21 = 1.0 / 4.0
_A31, _A32 = 3.0 / 32.0, 9.0 / 32.0
_A41, _A42, _A43 = 1932.0 / 2197.0, -7200.0 / 2197.0, 7296.0 / 2197.0
_A51, _A52, _A53, _A54 = 439.0 / 216.0, -8.0, 3680.0 / 513.0, -845.0 / 4104.0
_A61, _A62, _A63, _A64, _A65 = -8.0 / 27.0, 2.0, -3544.0 / 2565.0, 1859.0 / 4104.0, -11.0 / 40.0
_B1, _B3, _B4, _B5, _B6 = 16.0 / 135.0, 6656.0 / 12825.0, 28561.0 / 56430.0, -9.0 / 50.0, 2.0 / 55.0
_E1 = 16.0 / 135.0 - 25.0 / 216.0
_E3 = 6656.0 / 12825.0 - 1408.0 / 2565.0
_E4 = 28561.0 / 56430.0 - 2197.0 / 4104.0
_E5 = -9.0 / 50.0 + 1.0 / 5.0
_E6 = 2.0 / 55.0

# Capacity of the recorded trajectory; when full, every other record is dropped and the
# recording stride doubles, so memory stays fixed however long the flight.
REC_CAP = 4096


@njit(cache=True)
def rkf45_step(t, y, h, phase, ph, model: FlightModel, k, ytmp, ynew, aux, work):
    """One Fehlberg step of size h from (t, y): writes the 5th-order solution into ``ynew`` and
    returns the scaled error norm (≤ 1 means the step meets the tolerance). The absolute
    tolerance is the state group's (layout.py's POS/VEL/ATT/RATE/ENG bounds)."""
    par = model.par
    n = y.size
    rhs(t, y, phase, ph, model, k[0], aux, work)
    for i in range(n):
        ytmp[i] = y[i] + h * _A21 * k[0, i]
    rhs(t + 0.25 * h, ytmp, phase, ph, model, k[1], aux, work)
    for i in range(n):
        ytmp[i] = y[i] + h * (_A31 * k[0, i] + _A32 * k[1, i])
    rhs(t + 0.375 * h, ytmp, phase, ph, model, k[2], aux, work)
    for i in range(n):
        ytmp[i] = y[i] + h * (_A41 * k[0, i] + _A42 * k[1, i] + _A43 * k[2, i])
    rhs(t + 12.0 / 13.0 * h, ytmp, phase, ph, model, k[3], aux, work)
    for i in range(n):
        ytmp[i] = y[i] + h * (_A51 * k[0, i] + _A52 * k[1, i] + _A53 * k[2, i] + _A54 * k[3, i])
    rhs(t + h, ytmp, phase, ph, model, k[4], aux, work)
    for i in range(n):
        ytmp[i] = y[i] + h * (
            _A61 * k[0, i] + _A62 * k[1, i] + _A63 * k[2, i] + _A64 * k[3, i] + _A65 * k[4, i]
        )
    rhs(t + 0.5 * h, ytmp, phase, ph, model, k[5], aux, work)
    rtol = par[P_RTOL]
    err = 0.0
    for i in range(n):
        ynew[i] = y[i] + h * (
            _B1 * k[0, i] + _B3 * k[2, i] + _B4 * k[3, i] + _B5 * k[4, i] + _B6 * k[5, i]
        )
        e = h * (_E1 * k[0, i] + _E3 * k[2, i] + _E4 * k[3, i] + _E5 * k[4, i] + _E6 * k[5, i])
        # The groups are contiguous from 0 (POS0 = 0, each ends where the next starts).
        if i < POS1:
            atol = par[P_ATOL_POS]
        elif i < VEL1:
            atol = par[P_ATOL_VEL]
        elif i < ATT1:
            atol = par[P_ATOL_ATT]
        elif i < RATE1:
            atol = par[P_ATOL_RATE]
        else:
            atol = par[P_ATOL_ENGINE]
        sc = atol + rtol * max(abs(y[i]), abs(ynew[i]))
        r = abs(e) / sc
        if r > err:
            err = r
        if not math.isfinite(ynew[i]):
            err = math.inf
    return err


@njit(cache=True)
def _normalize(y):
    """Rescale the attitude quaternion to unit length."""
    s = math.sqrt(y[Q0] ** 2 + y[Q1] ** 2 + y[Q2] ** 2 + y[Q3] ** 2)
    for i in range(Q0, Q3 + 1):
        y[i] /= s


@njit(cache=True)
def _record(n, stride, counter, t, y, phase, rec_t, rec_y, rec_ph, force):
    """Store (t, y, phase) every ``stride`` accepted steps (always when ``force``); compact the
    buffer by half when it is full. Returns updated (n, stride, counter)."""
    counter += 1
    if not force and counter < stride:
        return n, stride, counter
    counter = 0
    if n == rec_t.size:
        half = 0
        for j in range(0, n, 2):
            rec_t[half] = rec_t[j]
            rec_ph[half] = rec_ph[j]
            for i in range(rec_y.shape[1]):
                rec_y[half, i] = rec_y[j, i]
            half += 1
        n = half
        stride *= 2
    rec_t[n] = t
    rec_ph[n] = phase
    for i in range(y.size):
        rec_y[n, i] = y[i]
    return n + 1, stride, counter


@njit(cache=True, nogil=True)
def fly_compiled(y0, model: FlightModel, tbreak, ph, rec_t, rec_y, rec_ph, ev_t, ev_y):
    """Integrate a whole flight from the pad to impact (or failure).

    Returns (status, n_records, n_steps, n_rejected, n_rhs). Event times go to ``ev_t`` (−1 if
    the event did not happen) with the state at each event in ``ev_y``; ``ph`` (size PH_SIZE)
    receives the final phase state (parachute deploy times, apogee time). ``model`` is the
    flight's FlightModel (simulate.Prepared.model). The last record is the state where the
    integration stopped (impact or failure).

    Releases the GIL (``nogil``): the flight touches no Python object, so a worker's heartbeat
    thread keeps running while it flies.
    """
    par = model.par
    chutes = model.chutes
    n = y0.size
    y = y0.copy()
    k = np.empty((6, n))
    ytmp = np.empty(n)
    ynew = np.empty(n)
    yev = np.empty(n)
    aux = np.empty(N_AUX)
    work = np.zeros(WORK_SIZE)
    for j in range(ph.size):
        ph[j] = -1.0
    g_old = np.empty(N_EVENT_SLOTS)
    g_new = np.empty(N_EVENT_SLOTS)
    active = np.zeros(N_EVENT_SLOTS, dtype=np.bool_)
    for e in range(N_EVENTS):
        ev_t[e] = -1.0
    t = 0.0
    phase = RAIL
    h = 1e-3
    hmax = par[P_HMAX]
    hmin = par[P_HMIN]
    tburn = par[P_TBURN]
    tmax = par[P_TMAX]
    # A budget that is not a finite positive number (NaN, 0 from a hand-built par) gets the hard
    # ceiling, so the loop ends even then.
    max_steps = par[P_MAX_STEPS]
    if not (0.0 < max_steps <= MAX_STEPS_LIMIT):
        max_steps = float(MAX_STEPS_LIMIT)
    max_rhs = par[P_MAX_RHS]
    if not (0.0 < max_rhs <= MAX_RHS_LIMIT):
        max_rhs = float(MAX_RHS_LIMIT)
    # True while the step is short only because the last one was clipped to a thrust-curve
    # breakpoint (by as little as 1e-12 s) and is growing back: not an underflow.
    after_break = False
    n_steps = 0
    n_rej = 0
    n_rhs = 0
    nrec, stride, counter = 0, 1, 0
    nrec, stride, counter = _record(nrec, stride, counter, t, y, phase, rec_t, rec_y, rec_ph, True)
    nb = tbreak.size
    ib = 0
    status = OK
    if not (hmax > 0.0) or hmax < hmin:
        # No step can be long enough: the flight could never leave t = 0.
        status = ERR_STEP
    event_values(t, y, phase, ph, par, chutes, g_old, active)
    while status == OK:
        # Checked before every right-hand-side call that would pass it (here and in the event
        # location), so neither count ever exceeds its budget.
        if n_steps + n_rej >= max_steps or n_rhs + 6 > max_rhs:
            status = ERR_BUDGET
            break
        if t >= tmax:
            status = ERR_TIMEOUT
            break
        if phase == RAIL and t > tburn and y[VX] ** 2 + y[VY] ** 2 + y[VZ] ** 2 < 1e-12:
            status = ERR_RAIL
            break
        if h > hmax:
            h = hmax
        while ib < nb and tbreak[ib] <= t + 1e-12:
            ib += 1
        hit_break = False
        if ib < nb and t + h >= tbreak[ib] - 1e-12:
            h = tbreak[ib] - t
            hit_break = True
        err = rkf45_step(t, y, h, phase, ph, model, k, ytmp, ynew, aux, work)
        n_rhs += 6
        if not (err <= 1.0):
            n_rej += 1
            if not math.isfinite(err):
                h *= 0.1
            else:
                h *= max(0.1, 0.9 * err**-0.25)
            if h < hmin:
                status = ERR_STEP if math.isfinite(err) else ERR_NONFINITE
                break
            continue
        if h < hmin and not (hit_break or after_break):
            # Accepted but shorter than the minimum: the flight would creep (or, at h = 0, stand
            # still) instead of failing. The step is not taken; t stays where it stopped.
            status = ERR_STEP
            break
        # Accepted: look for events inside the step.
        event_values(t + h, ynew, phase, ph, par, chutes, g_new, active)
        first = -1
        for j in range(N_EVENT_SLOTS):
            if active[j] and g_old[j] < 0.0 <= g_new[j]:
                first = j
                break
        if first >= 0:
            # Illinois regula falsi on the step length for the first slot that fired; slots are
            # ordered so that an earlier-listed event never happens later inside one step
            # than a later-listed one in practice; re-checking after the transition catches
            # anything that remains.
            lo, hi = 0.0, h
            glo, ghi = g_old[first], g_new[first]
            side = 0
            tol = par[P_EVENT_TOL]
            # The final step to the event needs 6 evaluations, each trial 6 more.
            if n_rhs + 6 > max_rhs:
                status = ERR_BUDGET
                break
            for _it in range(100):
                if hi - lo <= tol:
                    break
                if n_rhs + 12 > max_rhs:
                    status = ERR_BUDGET
                    break
                tau = (lo * ghi - hi * glo) / (ghi - glo)
                if not (lo < tau < hi):
                    tau = 0.5 * (lo + hi)
                rkf45_step(t, y, tau, phase, ph, model, k, ytmp, yev, aux, work)
                n_rhs += 6
                event_values(t + tau, yev, phase, ph, par, chutes, g_new, active)
                gt = g_new[first]
                if gt >= 0.0:
                    hi, ghi = tau, gt
                    if side == 1:
                        glo *= 0.5
                    side = 1
                else:
                    lo, glo = tau, gt
                    if side == -1:
                        ghi *= 0.5
                    side = -1
            if status != OK:
                break  # the budget ran out inside the event location: the step is not taken
            rkf45_step(t, y, hi, phase, ph, model, k, ytmp, yev, aux, work)
            n_rhs += 6
            t = t + hi
            for i in range(n):
                y[i] = yev[i]
            if phase != RAIL:
                _normalize(y)
            n_steps += 1
            phase = apply_event(first, t, y, phase, ph, par, chutes, ev_t, ev_y)
            nrec, stride, counter = _record(
                nrec, stride, counter, t, y, phase, rec_t, rec_y, rec_ph, True
            )
            if phase == LANDED:
                break
            event_values(t, y, phase, ph, par, chutes, g_old, active)
            h = max(hi, 1e-3)
            after_break = False
            continue
        t = tbreak[ib] if hit_break else t + h
        for i in range(n):
            y[i] = ynew[i]
        if phase != RAIL:
            _normalize(y)
        n_steps += 1
        if hit_break and abs(t - tburn) < 1e-12 and ev_t[E_BURNOUT] < 0.0:
            ev_t[E_BURNOUT] = t
            for i in range(n):
                ev_y[E_BURNOUT, i] = y[i]
            if phase == POWERED:
                phase = COAST
            nrec, stride, counter = _record(
                nrec, stride, counter, t, y, phase, rec_t, rec_y, rec_ph, True
            )
        else:
            nrec, stride, counter = _record(
                nrec, stride, counter, t, y, phase, rec_t, rec_y, rec_ph, False
            )
        for j in range(N_EVENT_SLOTS):
            g_old[j] = g_new[j]
        event_values(t, y, phase, ph, par, chutes, g_old, active)
        fac = 5.0 if err == 0.0 else min(5.0, 0.9 * err**-0.2)
        h *= max(fac, 0.2)
        after_break = (hit_break or after_break) and h < hmin
    if status == OK and ev_t[E_IMPACT] < 0.0:
        status = ERR_TIMEOUT
    # The last state is always kept.
    if nrec == 0 or rec_t[nrec - 1] != t:
        nrec, stride, counter = _record(
            nrec, stride, counter, t, y, phase, rec_t, rec_y, rec_ph, True
        )
    return status, nrec, n_steps, n_rej, n_rhs
