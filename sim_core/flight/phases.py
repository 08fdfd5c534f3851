"""Flight phases as a state machine (thesis §3.1.2) and the event functions that drive it.

rail ──(travel = rail length)──▶ powered ──(burnout, a known time)──▶ coast
coast ──(apogee)──▶ drogue if a chute opens at apogee, else coast continues (ballistic)
drogue/coast ──(descending through a chute's altitude)──▶ main ──(altitude = pad)──▶ landed

Each event is a function g(t, y) that is negative before the event and crosses zero upward at
it, so the integrator can locate it inside a step. Event slots (N_EVENT_SLOTS): SLOT_RAIL rail
exit, SLOT_CUTOFF liquid cut-off, SLOT_APOGEE, SLOT_CHUTE0 … SLOT_CHUTE0 + MAX_CHUTES − 1
altitude-triggered parachutes, SLOT_IMPACT last. The mutable phase state ``ph`` (PH_SIZE floats)
holds each parachute's deploy time ph[k] [s] (−1 before), the apogee time ph[PH_APOGEE] [s] and
the cut-off reason ph[PH_CUTOFF]. These layouts live here, beside the functions that use them;
everything else the compiled flight indexes is in flight/layout.py.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .dynamics import altitude_msl, radial_velocity
from .layout import (
    C_ALT,
    C_TRIGGER,
    COAST,
    DROGUE,
    E_APOGEE,
    E_BURNOUT,
    E_DROGUE,
    E_IMPACT,
    E_MAIN,
    E_RAIL,
    LANDED,
    MAIN,
    P_HSITE,
    P_LIQUID,
    P_LRAIL,
    P_NCHUTE,
    P_TBURN,
    P_UX,
    P_UY,
    P_UZ,
    POWERED,
    RAIL,
    TRIG_ALTITUDE,
    TRIG_APOGEE,
    WX,
    WY,
    WZ,
    Y_MFU,
    Y_MOX,
    X,
    Y,
    Z,
)

# --- phase state ph (PH_SIZE floats, −1 before each happens) -----------------------------------
MAX_CHUTES = 8  # ph[0 … MAX_CHUTES − 1]: deploy time of parachute k (row k of the chute table) [s]
PH_APOGEE = MAX_CHUTES  # time of apogee [s]
PH_CUTOFF = MAX_CHUTES + 1  # liquid cut-off: 1 oxidiser ran out, 2 fuel ran out
PH_SIZE = PH_CUTOFF + 1
# --- event slots (N_EVENT_SLOTS event functions; the first that fires in a step wins) ----------
SLOT_RAIL = 0  # rail travel reaches the rail length
SLOT_CUTOFF = 1  # a liquid propellant runs out
SLOT_APOGEE = 2  # radial velocity turns negative
SLOT_CHUTE0 = 3  # SLOT_CHUTE0 + k: descending through parachute k's deploy altitude
SLOT_IMPACT = SLOT_CHUTE0 + MAX_CHUTES  # altitude reaches the pad's
N_EVENT_SLOTS = SLOT_IMPACT + 1
# Cut-off fires when the smaller liquid mass reaches this residual [kg] (lines run dry).
CUTOFF_RESIDUAL_KG = 1e-6


@njit(cache=True)
def initial_phase_state(par: np.ndarray) -> np.ndarray:
    """Fresh phase state: nothing deployed, no apogee yet."""
    ph = np.full(PH_SIZE, -1.0)
    return ph


@njit(cache=True)
def event_values(t, y, phase, ph, par, chutes, g, active) -> None:
    """Evaluate every event function into ``g`` and mark which apply in this phase."""
    for j in range(g.size):
        g[j] = -1.0
        active[j] = False
    if phase == LANDED:
        return
    if par[P_LIQUID] == 1.0 and ph[PH_CUTOFF] < 0.0 and (phase == RAIL or phase == POWERED):
        g[SLOT_CUTOFF] = CUTOFF_RESIDUAL_KG - min(y[Y_MOX], y[Y_MFU])
        active[SLOT_CUTOFF] = True
    if phase == RAIL:
        s = y[X] * par[P_UX] + y[Y] * par[P_UY] + y[Z] * par[P_UZ]
        g[SLOT_RAIL] = s - par[P_LRAIL]
        active[SLOT_RAIL] = True
        return
    agl = altitude_msl(y, par) - par[P_HSITE]
    if ph[PH_APOGEE] < 0.0:
        g[SLOT_APOGEE] = -radial_velocity(y, par)
        active[SLOT_APOGEE] = True
        return
    for k in range(int(par[P_NCHUTE])):
        if chutes[k, C_TRIGGER] == TRIG_ALTITUDE and ph[k] < 0.0:
            g[SLOT_CHUTE0 + k] = chutes[k, C_ALT] - agl
            active[SLOT_CHUTE0 + k] = True
    g[SLOT_IMPACT] = -agl
    active[SLOT_IMPACT] = True


@njit(cache=True)
def _store(e, t, y, ev_t, ev_y):
    if ev_t[e] < 0.0:
        ev_t[e] = t
        for i in range(y.size):
            ev_y[e, i] = y[i]


@njit(cache=True)
def _deploy(k, t, y, ph, chutes, ev_t, ev_y, phase):
    ph[k] = t
    if chutes[k, C_TRIGGER] == TRIG_APOGEE:
        _store(E_DROGUE, t, y, ev_t, ev_y)
        return DROGUE if phase != MAIN else MAIN
    _store(E_MAIN, t, y, ev_t, ev_y)
    return MAIN


@njit(cache=True)
def apply_event(slot, t, y, phase, ph, par, chutes, ev_t, ev_y) -> int:
    """Carry out the transition of event ``slot`` at (t, y); return the new phase."""
    if slot == SLOT_RAIL:
        _store(E_RAIL, t, y, ev_t, ev_y)
        if par[P_LIQUID] == 1.0:
            return POWERED if ph[PH_CUTOFF] < 0.0 else COAST
        return POWERED if t < par[P_TBURN] else COAST
    if slot == SLOT_CUTOFF:
        ph[PH_CUTOFF] = 1.0 if y[Y_MOX] <= y[Y_MFU] else 2.0
        _store(E_BURNOUT, t, y, ev_t, ev_y)
        return COAST if phase == POWERED else phase
    if slot == SLOT_APOGEE:
        ph[PH_APOGEE] = t
        _store(E_APOGEE, t, y, ev_t, ev_y)
        new_phase = phase if phase != POWERED else POWERED
        agl = altitude_msl(y, par) - par[P_HSITE]
        for k in range(int(par[P_NCHUTE])):
            if chutes[k, C_TRIGGER] == TRIG_APOGEE:
                new_phase = _deploy(k, t, y, ph, chutes, ev_t, ev_y, new_phase)
        for k in range(int(par[P_NCHUTE])):
            # An apogee below a chute's altitude opens that chute at once.
            if chutes[k, C_TRIGGER] == TRIG_ALTITUDE and agl <= chutes[k, C_ALT]:
                new_phase = _deploy(k, t, y, ph, chutes, ev_t, ev_y, new_phase)
        if new_phase == DROGUE or new_phase == MAIN:
            y[WX] = 0.0
            y[WY] = 0.0
            y[WZ] = 0.0
        return new_phase
    if slot == SLOT_IMPACT:
        _store(E_IMPACT, t, y, ev_t, ev_y)
        return LANDED
    k = slot - SLOT_CHUTE0
    y[WX] = 0.0
    y[WY] = 0.0
    y[WZ] = 0.0
    return _deploy(k, t, y, ph, chutes, ev_t, ev_y, phase)
