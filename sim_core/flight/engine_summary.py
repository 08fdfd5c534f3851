"""Liquid-engine part of the flight summary and time series: O/F, chamber and tank pressures,
cut-off reason, engine faults and feed-system warnings."""

from __future__ import annotations

import numpy as np

from . import layout as L
from .phases import PH_CUTOFF

STEADY_START_S = 1.0  # start-up is over this long after the valves are fully open
STEADY_END_MARGIN_S = 0.5  # and the steady part ends this long before cut-off


def engine_series(y: np.ndarray, aux: np.ndarray) -> dict[str, np.ndarray]:
    """Time series of the feed system and chamber (SI units)."""
    return {
        "chamber_pressure_pa": aux[:, L.X_PC],
        "of_ratio": aux[:, L.X_OF],
        "mass_flow_kgps": aux[:, L.X_MDOT],
        "ox_tank_pressure_pa": aux[:, L.X_P_OX],
        "fuel_tank_pressure_pa": aux[:, L.X_P_FU],
        "pressurant_pressure_pa": aux[:, L.X_P_PR],
        "regulator_pressure_pa": aux[:, L.X_P_REG],
        "ox_mass_kg": y[:, L.Y_MOX],
        "fuel_mass_kg": y[:, L.Y_MFU],
        "pressurant_mass_kg": y[:, L.Y_MPR] + y[:, L.Y_MUOX] + y[:, L.Y_MUFU],
    }


def engine_summary(
    t: np.ndarray,
    y: np.ndarray,
    aux: np.ndarray,
    ph: np.ndarray,
    ev_t: np.ndarray,
    startup_time: float,
) -> tuple[dict, list[str]]:
    """(summary entries, warnings) for a liquid-engine flight."""
    warnings: list[str] = []
    burning = aux[:, L.X_PC] > 0.0
    t_cut = ev_t[L.E_BURNOUT] if ev_t[L.E_BURNOUT] >= 0 else None
    t_end = t_cut if t_cut is not None else (t[burning][-1] if burning.any() else 0.0)
    steady = burning & (t >= startup_time + STEADY_START_S) & (t <= t_end - STEADY_END_MARGIN_S)
    steady_of = None
    if np.count_nonzero(steady) >= 2:
        ts, of = t[steady], aux[steady, L.X_OF]
        steady_of = float(np.trapezoid(of, ts) / (ts[-1] - ts[0]))
    elif burning.any():
        steady_of = float(np.mean(aux[burning, L.X_OF]))
    fault = None
    if not burning.any():
        fault = (
            "no ignition: the tank pressures cannot push propellant into the chamber "
            "(tank pressure at or below chamber pressure)"
        )
    if t_cut is not None:
        reason = "oxidizer depleted" if ph[PH_CUTOFF] == 1.0 else "fuel depleted"
    elif burning.any():
        reason = "feed pressure collapsed before a propellant ran out"
        fault = fault or (
            f"{reason} (t = {t_end:.2f} s; oxidizer "
            f"{y[-1, L.Y_MOX]:.2f} kg, fuel {y[-1, L.Y_MFU]:.2f} kg left)"
        )
    else:
        reason = None
    if ev_t[L.E_RAIL] < 0 and burning.any():
        fault = (
            "thrust never exceeded the weight: the vehicle never left the rail "
            f"(peak chamber pressure {float(np.max(aux[:, L.X_PC])) / 1e5:.1f} bar)"
        )
    window = burning & (t <= t_end)
    if np.any(aux[window, L.X_SEP] > 0):
        first = float(t[window][np.argmax(aux[window, L.X_SEP] > 0)])
        warnings.append(
            f"nozzle flow separation (Summerfield: p_exit < 0.4 p_ambient) from "
            f"t = {first:.2f} s; thrust there is an upper estimate"
        )
    if np.any(aux[window, L.X_CHOKED] < 1.0):
        frac = float(np.mean(aux[window, L.X_CHOKED] < 1.0))
        warnings.append(
            f"a pressurant venturi was unchoked for {100 * frac:.0f} % of the burn: "
            "tank pressure no longer independent of the regulator"
        )
    p_reg_set = aux[0, L.X_P_REG] if aux.shape[0] else 0.0
    if window.any() and np.min(aux[window, L.X_P_REG]) < 0.999 * p_reg_set:
        warnings.append("pressurant bottle fell below the regulator set pressure: blowdown")
    resid = np.abs(aux[window, L.X_RESID]) / np.maximum(aux[window, L.X_MDOT], 1e-12)
    if window.any() and float(np.max(resid)) > 1e-6:
        warnings.append(f"chamber-pressure solve residual reached {float(np.max(resid)):.1e}")
    summary = {
        "steady_of_ratio": steady_of,
        "max_chamber_pressure_pa": float(np.max(aux[:, L.X_PC])) if aux.shape[0] else None,
        "cutoff_reason": reason,
        "engine_fault": fault,
        "oxidizer_residual_kg": float(max(y[-1, L.Y_MOX], 0.0)),
        "fuel_residual_kg": float(max(y[-1, L.Y_MFU], 0.0)),
    }
    return summary, warnings
