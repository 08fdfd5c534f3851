"""From the integrator's raw buffers to a FlightResult: series, events and the summary dict."""

from __future__ import annotations

import math

import numpy as np

from . import layout as L
from .dynamics import diagnose
from .engine_summary import engine_series, engine_summary
from .result import FlightResult, clean_number, decimate

STABILITY_CEILING_M = 80_000.0  # above this the air is too thin for the margin to matter
LOW_RAIL_SPEED_MPS = 15.0


def _euler(q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pitch (axis elevation above the horizon), heading (axis azimuth, clockwise from north)
    and roll (Eq. 3.34 φ) in degrees from body→ENU quaternions (n, 4)."""
    a, b, c, d = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    # Body x axis in ENU = first column of R(q).
    ax = a * a + b * b - c * c - d * d
    ay = 2 * (b * c + a * d)
    az = 2 * (b * d - a * c)
    pitch = np.degrees(np.arcsin(np.clip(az, -1.0, 1.0)))
    heading = np.degrees(np.arctan2(ax, ay)) % 360.0
    roll = np.degrees(np.arctan2(2 * (a * b + c * d), 1 - 2 * (b * b + c * c)))
    return pitch, heading, roll


def stop_message(raw: dict) -> str | None:
    """None for a flight that landed; else why the integration stopped, with the time [s] of the
    last state for the numerical failures (the integrator's last record is where it stopped)."""
    code = raw["status"]
    name = L.STATUS_NAMES[code]
    if code == L.OK:
        return None
    t_stop = float(raw["rec_t"][-1]) if len(raw["rec_t"]) else 0.0
    if code in (L.ERR_STEP, L.ERR_NONFINITE):
        return f"{name} at t = {t_stop:.3f} s"
    if code == L.ERR_BUDGET:
        attempted = raw["steps"] + raw["rejected"]
        return (
            f"{name} at t = {t_stop:.3f} s after {attempted} steps "
            f"({raw['rejected']} rejected, {raw['rhs_evals']} right-hand-side evaluations)"
        )
    return name


def build_result(vehicle, prep, raw, max_points: int) -> FlightResult:
    """Assemble the FlightResult (series decimated to ``max_points``) from a
    ``simulate.Prepared`` and the raw buffers of ``simulate.run``."""
    t, y, phase = raw["rec_t"], raw["rec_y"], raw["rec_ph"]
    aux = np.empty((t.size, L.N_AUX))
    diagnose(t, y, phase, raw["ph"], prep.model, aux)
    hsite = prep.par[L.P_HSITE]
    dref = prep.par[L.P_DREF]
    alt_msl = aux[:, L.X_ALT]
    free = (phase == L.POWERED) | (phase == L.COAST)
    # The CP used for the margin is the α = 0 table value at the current Mach (shifts included).
    cp = np.where(free, aux[:, L.X_CP], np.nan)
    stability = (cp - aux[:, L.X_CG]) / dref
    pitch, heading, roll = _euler(y[:, L.Q0 : L.Q3 + 1])
    series = {
        "time_s": t,
        "phase": np.array([L.PHASE_NAMES[p] for p in phase]),
        "east_m": y[:, L.X],
        "north_m": y[:, L.Y],
        "up_m": y[:, L.Z],
        "altitude_m": alt_msl - hsite,
        "altitude_msl_m": alt_msl,
        "vel_east_mps": y[:, L.VX],
        "vel_north_mps": y[:, L.VY],
        "vel_up_mps": y[:, L.VZ],
        "speed_mps": np.linalg.norm(y[:, L.VX : L.VZ + 1], axis=1),
        "airspeed_mps": aux[:, L.X_SPEED],
        "pitch_deg": pitch,
        "heading_deg": heading,
        "roll_deg": roll,
        "roll_rate_dps": np.degrees(y[:, L.WX]),
        "alpha_deg": np.degrees(aux[:, L.X_ALPHA]),
        "mach": aux[:, L.X_MACH],
        "dynamic_pressure_pa": aux[:, L.X_Q],
        "thrust_n": aux[:, L.X_THRUST],
        "mass_kg": aux[:, L.X_MASS],
        "cg_m": aux[:, L.X_CG],
        "cp_m": cp,
        "stability_cal": stability,
        "accel_mps2": aux[:, L.X_ACCEL],
        "cd": aux[:, L.X_CD],
    }
    ev_t, ev_y = raw["ev_t"], raw["ev_y"]
    events = {L.EVENT_NAMES[e]: float(ev_t[e]) for e in range(L.N_EVENTS) if ev_t[e] >= 0}
    status = L.STATUS_NAMES[raw["status"]]
    error = stop_message(raw)
    warnings: list[str] = []
    if error is not None:
        warnings.append(f"integration stopped: {error}")

    def alt_at(e: int) -> float | None:
        if ev_t[e] < 0:
            return None
        yy = ev_y[e]
        r0 = prep.par[L.P_REARTH] + hsite
        return math.sqrt(yy[L.X] ** 2 + yy[L.Y] ** 2 + (yy[L.Z] + r0) ** 2) - prep.par[L.P_REARTH]

    apo_msl = alt_at(L.E_APOGEE)
    bo_msl = alt_at(L.E_BURNOUT)
    rail_speed = (
        float(np.linalg.norm(ev_y[L.E_RAIL, L.VX : L.VZ + 1])) if ev_t[L.E_RAIL] >= 0 else None
    )
    t_apo = ev_t[L.E_APOGEE] if ev_t[L.E_APOGEE] >= 0 else np.inf
    ascent = free & (t <= t_apo) & (alt_msl < STABILITY_CEILING_M)
    min_stab = float(np.nanmin(stability[ascent])) if np.any(ascent) else None
    if rail_speed is not None and rail_speed < LOW_RAIL_SPEED_MPS:
        warnings.append(
            f"low rail exit speed {rail_speed:.1f} m/s (< {LOW_RAIL_SPEED_MPS:.0f} m/s)"
        )
    if min_stab is not None and min_stab < 1.0:
        warnings.append(f"stability margin falls to {min_stab:.2f} cal during ascent")
    if float(np.max(aux[:, L.X_MACH], initial=0.0)) > 6.0:
        warnings.append("Mach above 6: aerodynamic tables end there and were held constant")
    impact = ev_t[L.E_IMPACT] >= 0
    summary = {
        "apogee_m": clean_number(apo_msl - hsite) if apo_msl is not None else None,
        "apogee_msl_m": clean_number(apo_msl),
        "time_to_apogee_s": clean_number(ev_t[L.E_APOGEE]) if ev_t[L.E_APOGEE] >= 0 else None,
        "max_mach": clean_number(np.max(aux[:, L.X_MACH], initial=0.0)),
        "max_q_pa": clean_number(np.max(aux[:, L.X_Q], initial=0.0)),
        "max_accel_mps2": clean_number(np.max(aux[:, L.X_ACCEL], initial=0.0)),
        "rail_exit_speed_mps": clean_number(rail_speed),
        "min_stability_cal": clean_number(min_stab),
        "burnout_time_s": clean_number(ev_t[L.E_BURNOUT]) if ev_t[L.E_BURNOUT] >= 0 else None,
        "burnout_altitude_m": clean_number(bo_msl - hsite) if bo_msl is not None else None,
        "flight_time_s": clean_number(ev_t[L.E_IMPACT]) if impact else None,
        "landing_east_m": clean_number(ev_y[L.E_IMPACT, L.X]) if impact else None,
        "landing_north_m": clean_number(ev_y[L.E_IMPACT, L.Y]) if impact else None,
        "landing_speed_mps": (
            clean_number(np.linalg.norm(ev_y[L.E_IMPACT, L.VX : L.VZ + 1])) if impact else None
        ),
        "warnings": warnings,
        "steady_of_ratio": None,
        "max_chamber_pressure_pa": None,
        "cutoff_reason": "burnout" if ev_t[L.E_BURNOUT] >= 0 else None,
        "engine_fault": None,
    }
    if prep.par[L.P_LIQUID] == 1.0:
        eng_summary, eng_warnings = engine_summary(
            t, y, aux, raw["ph"], ev_t, vehicle.engine.startup_time
        )
        summary.update(eng_summary)
        summary["warnings"].extend(eng_warnings)
        series.update(engine_series(y, aux))
    keep = np.zeros(t.size, dtype=bool)
    for e in range(L.N_EVENTS):
        if ev_t[e] >= 0:
            keep |= np.isclose(t, ev_t[e], rtol=0, atol=1e-9)
    stats = {
        "steps": raw["steps"],
        "rejected_steps": raw["rejected"],
        "rhs_evaluations": raw["rhs_evals"],
        "records": int(t.size),
    }
    return FlightResult(
        status=status,
        events=events,
        summary=summary,
        series=decimate(series, keep, max_points),
        stats=stats,
        error=error,
    )
