"""FlightResult: event times, the public summary (docs/architecture.md §3.1), decimated series."""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

# Public contract: these keys may be added to, never renamed or removed.
SUMMARY_KEYS = (
    "apogee_m",
    "apogee_msl_m",
    "time_to_apogee_s",
    "max_mach",
    "max_q_pa",
    "max_accel_mps2",
    "rail_exit_speed_mps",
    "min_stability_cal",
    "burnout_time_s",
    "burnout_altitude_m",
    "flight_time_s",
    "landing_east_m",
    "landing_north_m",
    "warnings",
    "steady_of_ratio",
    "max_chamber_pressure_pa",
    "cutoff_reason",
    "engine_fault",
)
#: The summary keys whose values are strings (or None); ``warnings`` is a list of strings.
TEXT_SUMMARY_KEYS = ("cutoff_reason", "engine_fault")
#: The summary keys whose values are numbers (or None), in :data:`SUMMARY_KEYS` order.
FLOAT_SUMMARY_KEYS = tuple(k for k in SUMMARY_KEYS if k not in (*TEXT_SUMMARY_KEYS, "warnings"))


@dataclass(frozen=True)
class FlightResult:
    """One flight. ``events`` maps event name → time [s] (absent if it did not happen);
    ``summary`` is the public dict; ``series`` maps a column name → array over the recorded
    (decimated) steps; ``status`` is "ok" or the reason the integration stopped; ``error`` is
    None for "ok", else that reason with where it stopped (e.g. "step size underflow at
    t = 12.345 s"); ``stats`` counts integrator work."""

    status: str
    events: dict[str, float]
    summary: dict
    series: dict[str, np.ndarray] = field(repr=False)
    stats: dict[str, int] = field(default_factory=dict)
    error: str | None = None

    @property
    def ok(self) -> bool:
        """True when the flight ran from the pad to impact without an integration failure."""
        return self.status == "ok"

    def to_csv(self, path: str | Path) -> None:
        """Write the time series as CSV, one row per recorded step, SI units in the header."""
        cols = list(self.series)
        with open(path, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(cols)
            arrays = [self.series[c] for c in cols]
            for i in range(len(arrays[0])):
                w.writerow([_fmt(a[i]) for a in arrays])


def _fmt(v) -> str:
    if isinstance(v, str):
        return v
    f = float(v)
    return repr(round(f, 6)) if math.isfinite(f) else ""


def clean_number(v: float | None) -> float | None:
    """A JSON-friendly float: None for missing or non-finite values."""
    if v is None:
        return None
    f = float(v)
    return f if math.isfinite(f) else None


def decimate(series: dict[str, np.ndarray], keep: np.ndarray, max_points: int) -> dict:
    """Keep at most ``max_points`` rows, always keeping the rows flagged in ``keep`` (events)."""
    n = len(next(iter(series.values())))
    if n <= max_points:
        return series
    idx = np.unique(
        np.concatenate([np.linspace(0, n - 1, max_points).astype(int), np.flatnonzero(keep)])
    )
    return {k: v[idx] for k, v in series.items()}
