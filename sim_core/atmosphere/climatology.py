"""Site climatologies (mean and σ profiles versus altitude) and launch windows.

A climatology is the input of the stochastic weather generator (:mod:`.stochastic`): for one site
and month it gives, on a table of altitudes [m above mean sea level], the mean east and north wind
[m/s], their standard deviations [m/s], and the standard deviations of density and temperature as
fractions of their mean (the mean state is the U.S. Standard Atmosphere 1976 times optional mean
factors). It is the climatological description Earth-GRAM carries internally (Justus & Leslie,
*The NASA MSFC Earth Global Reference Atmospheric Model — 2007 Version*, NASA/TM-2008-215581;
Leslie & Justus, *Earth-GRAM 2010*, NASA/TM-2011-216467), reduced to a small JSON file a user can
write from measured data (radiosondes, reanalysis, Range Reference Atmospheres).

File layout (JSON; ``sim_core/atmosphere/sites/*.json`` ships examples)::

    {"name": "...", "month": 12, "window_local_hours": [8, 16],
     "site": {"latitude_deg": 32.99, "longitude_deg": -106.97, "elevation_m": 1401,
              "utc_offset_hours": -7},
     "source": "...", "notes": "...",
     "altitude_m": [...],                       # strictly increasing, m MSL
     "east_mean_mps": [...], "north_mean_mps": [...],
     "east_sigma_mps": [...], "north_sigma_mps": [...],
     "density_sigma_fraction": [...], "temperature_sigma_fraction": [...],
     "density_mean_factor": [...],              # optional, default 1 (US76)
     "temperature_mean_factor": [...],          # optional, default 1 (US76)
     "perturbation": {"large_scale_fraction": 0.5, "wave_q": 0.0,      # optional, see .stochastic
                      "length_scale": {"altitude_m": [...], "length_m": [...]}},
     "hour_wind_factor": {"hour": [8, 12, 16], "factor": [0.8, 1.0, 1.2],   # optional
                          "depth_m": 2000}}

``hour_wind_factor`` (optional) multiplies the *mean* winds by a factor interpolated at the local
hour of launch (clamped outside the table); with ``depth_m`` the factor applies fully at the ground
and tapers linearly to 1 at ``depth_m`` above it (the diurnal cycle of the boundary layer), without
it the whole profile is scaled. σ profiles are not hour-dependent.

Bad files raise :class:`ClimatologyError` naming the file and the field. Files are read through
:func:`sim_core.files.read_text_bounded` (regular files of at most ``CLIMATOLOGY_MAX_BYTES``).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from datetime import datetime, timedelta, timezone
from pathlib import Path
from typing import Any

import numpy as np

from .. import files

SITES_DIR = Path(__file__).with_name("sites")

_PROFILE_FIELDS = (
    "east_mean_mps",
    "north_mean_mps",
    "east_sigma_mps",
    "north_sigma_mps",
    "density_sigma_fraction",
    "temperature_sigma_fraction",
)
_OPTIONAL_PROFILES = ("density_mean_factor", "temperature_mean_factor")
_SIGMA_FIELDS = _PROFILE_FIELDS[2:]
_KNOWN = {
    "name",
    "month",
    "window_local_hours",
    "site",
    "source",
    "notes",
    "altitude_m",
    "perturbation",
    "hour_wind_factor",
    *_PROFILE_FIELDS,
    *_OPTIONAL_PROFILES,
}


class ClimatologyError(ValueError):
    """A climatology file or dict is invalid; the message names the file and the field."""


@dataclass(frozen=True)
class LaunchWindow:
    """A launch window [start, end]; the launch time is drawn uniformly inside it.

    Naive datetimes are local time at the site; timezone-aware ones are converted to the site's
    local time with the climatology's ``utc_offset_hours``.
    """

    start: datetime
    end: datetime

    def __post_init__(self) -> None:
        if (self.start.tzinfo is None) != (self.end.tzinfo is None):
            raise ValueError("launch window: start and end must both be naive or both be aware")
        if self.end < self.start:
            raise ValueError(f"launch window: end {self.end} is before start {self.start}")

    def draw(self, u: float) -> datetime:
        """Launch time at fraction ``u`` ∈ [0, 1) of the window (uniform u: uniform time)."""
        return self.start + (self.end - self.start) * float(u)

    @classmethod
    def parse(cls, start: str, end: str) -> LaunchWindow:
        """Window from two ISO-8601 strings (``2021-12-01T08:00``, optionally with an offset)."""
        return cls(datetime.fromisoformat(start), datetime.fromisoformat(end))


def local_hour(when: datetime, utc_offset_hours: float) -> float:
    """Local clock hour [0, 24) of ``when``: naive is taken as local, aware is converted."""
    if when.tzinfo is not None:
        when = when.astimezone(timezone(timedelta(hours=utc_offset_hours))).replace(tzinfo=None)
    return when.hour + when.minute / 60.0 + (when.second + when.microsecond * 1e-6) / 3600.0


@dataclass(frozen=True)
class Climatology:
    """Mean and σ profiles of wind, density and temperature for one site and month.

    Arrays are on ``altitude_m`` [m MSL]; winds in m/s, density/temperature σ and mean factors as
    fractions (1 = US76). ``large_scale_fraction`` (per level) is the share of the variance put in
    the large-scale wave, ``wave_q`` the Q of the wavelength formula and ``length_scale_*`` the
    small-scale correlation length table (None: the Earth-GRAM values, see :mod:`.stochastic`).
    """

    name: str
    altitude_m: np.ndarray
    east_mean_mps: np.ndarray
    north_mean_mps: np.ndarray
    east_sigma_mps: np.ndarray
    north_sigma_mps: np.ndarray
    density_sigma_fraction: np.ndarray
    temperature_sigma_fraction: np.ndarray
    density_mean_factor: np.ndarray
    temperature_mean_factor: np.ndarray
    large_scale_fraction: np.ndarray
    wave_q: float = 0.0
    length_scale_altitude_m: np.ndarray | None = None
    length_scale_m: np.ndarray | None = None
    month: int | None = None
    window_local_hours: tuple[float, float] = (0.0, 24.0)
    latitude_deg: float | None = None
    longitude_deg: float | None = None
    elevation_m: float | None = None
    utc_offset_hours: float = 0.0
    hour_factor_hours: np.ndarray | None = None
    hour_factor: np.ndarray | None = None
    hour_factor_depth_m: float | None = None
    source: str = ""
    notes: str = ""

    @property
    def surface_m(self) -> float:
        """Ground elevation [m MSL]: the site's, else the lowest profile altitude."""
        return float(self.altitude_m[0]) if self.elevation_m is None else float(self.elevation_m)

    def mean_wind_factor(self, hour: float | None, altitude_m: np.ndarray) -> np.ndarray:
        """Multiplier of the mean winds at ``altitude_m`` for local ``hour`` (1 without a table)."""
        h = np.asarray(altitude_m, dtype=float)
        if self.hour_factor is None or hour is None:
            return np.ones_like(h)
        f = float(np.interp(hour, self.hour_factor_hours, self.hour_factor))
        if self.hour_factor_depth_m is None:
            return np.full_like(h, f)
        w = np.clip(1.0 - (h - self.surface_m) / self.hour_factor_depth_m, 0.0, 1.0)
        return 1.0 + (f - 1.0) * w

    def draw_hour(self, u: float, window: LaunchWindow | None) -> tuple[float, datetime | None]:
        """Local hour (and launch time, with a window) at fraction ``u`` of the launch window;
        without a window, uniform within the file's ``window_local_hours``."""
        if window is None:
            h0, h1 = self.window_local_hours
            return h0 + (h1 - h0) * float(u), None
        when = window.draw(u)
        return local_hour(when, self.utc_offset_hours), when


def _err(where: str, msg: str) -> ClimatologyError:
    return ClimatologyError(f"{where}: {msg}")


def _array(data: dict, key: str, where: str, n: int | None) -> np.ndarray:
    raw = data[key]
    if not isinstance(raw, list) or not raw:
        raise _err(where, f"{key}: must be a non-empty list of numbers")
    try:
        arr = np.array([float(x) for x in raw])
    except (TypeError, ValueError):
        raise _err(where, f"{key}: must be a list of numbers") from None
    bad = ~np.isfinite(arr)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise _err(where, f"{key}[{i}]: must be finite (got {raw[i]!r})")
    if n is not None and arr.size != n:
        raise _err(where, f"{key}: has {arr.size} values but altitude_m has {n}")
    return arr


def _number(data: dict, key: str, where: str, default: float | None = None) -> float | None:
    if key not in data or data[key] is None:
        return default
    v = data[key]
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        raise _err(where, f"{key}: must be a finite number (got {v!r})")
    return float(v)


def _perturbation(data: dict, where: str, n: int) -> tuple[Any, ...]:
    p = data.get("perturbation") or {}
    if not isinstance(p, dict):
        raise _err(where, "perturbation: must be an object")
    unknown = sorted(set(p) - {"large_scale_fraction", "wave_q", "length_scale"})
    if unknown:
        raise _err(where, f"perturbation: unknown field(s) {', '.join(unknown)}")
    pw = f"{where}: perturbation"
    frac = p.get("large_scale_fraction", 0.5)
    if isinstance(frac, list):
        f = _array(p, "large_scale_fraction", pw, n)
    else:
        f = np.full(n, _number(p, "large_scale_fraction", pw, 0.5))
    if np.any((f < 0) | (f > 1)):
        raise _err(pw, "large_scale_fraction: must lie in [0, 1]")
    q = _number(p, "wave_q", pw, 0.0)
    if q < 0:
        raise _err(pw, f"wave_q: must be >= 0 (got {q})")
    ls_h = ls_l = None
    if "length_scale" in p:
        t = p["length_scale"]
        if not isinstance(t, dict) or {"altitude_m", "length_m"} - set(t):
            raise _err(pw, "length_scale: must be an object with altitude_m and length_m lists")
        lw = f"{pw}.length_scale"
        ls_h = _array(t, "altitude_m", lw, None)
        ls_l = _array(t, "length_m", lw, ls_h.size)
        if np.any(np.diff(ls_h) <= 0):
            raise _err(lw, "altitude_m: must increase strictly")
        if np.any(ls_l <= 0):
            raise _err(lw, "length_m: must be > 0")
    return f, q, ls_h, ls_l


def _hour_factor(data: dict, where: str) -> tuple[Any, ...]:
    t = data.get("hour_wind_factor")
    if t is None:
        return None, None, None
    hw = f"{where}: hour_wind_factor"
    if not isinstance(t, dict) or {"hour", "factor"} - set(t):
        raise _err(where, "hour_wind_factor: must be an object with hour and factor lists")
    hours = _array(t, "hour", hw, None)
    fac = _array(t, "factor", hw, hours.size)
    if np.any(np.diff(hours) <= 0) or hours[0] < 0 or hours[-1] > 24:
        raise _err(hw, "hour: must increase strictly within [0, 24]")
    if np.any(fac < 0):
        raise _err(hw, "factor: must be >= 0")
    depth = _number(t, "depth_m", hw, None)
    if depth is not None and depth <= 0:
        raise _err(hw, f"depth_m: must be > 0 (got {depth})")
    return hours, fac, depth


def climatology_from_dict(data: dict, where: str = "climatology") -> Climatology:
    """Validate a climatology dict (the JSON layout of this module's docstring) and build it."""
    if not isinstance(data, dict):
        raise _err(where, "must be a JSON object")
    missing = [k for k in ("altitude_m", *_PROFILE_FIELDS) if k not in data]
    if missing:
        raise _err(where, f"missing required field(s): {', '.join(missing)}")
    unknown = sorted(set(data) - _KNOWN)
    if unknown:
        raise _err(where, f"unknown field(s): {', '.join(unknown)}")
    h = _array(data, "altitude_m", where, None)
    if np.any(np.diff(h) <= 0):
        i = int(np.flatnonzero(np.diff(h) <= 0)[0]) + 1
        raise _err(where, f"altitude_m[{i}]: altitudes must increase strictly (got {h[i]:g})")
    if h[0] < -5000.0 or h[-1] > 1_000_000.0:
        raise _err(where, "altitude_m: must lie within [-5000, 1000000] m (US76 range)")
    prof = {k: _array(data, k, where, h.size) for k in _PROFILE_FIELDS}
    for k in _SIGMA_FIELDS:
        neg = prof[k] < 0
        if neg.any():
            i = int(np.flatnonzero(neg)[0])
            raise _err(where, f"{k}[{i}]: must be >= 0 (got {prof[k][i]:g})")
    for k in ("density_sigma_fraction", "temperature_sigma_fraction"):
        if np.any(prof[k] > 0.5):
            raise _err(where, f"{k}: a fraction, must be <= 0.5 (percent given as fraction?)")
    for k in _OPTIONAL_PROFILES:
        prof[k] = _array(data, k, where, h.size) if k in data else np.ones(h.size)
        if np.any(prof[k] <= 0):
            raise _err(where, f"{k}: must be > 0")
    frac, q, ls_h, ls_l = _perturbation(data, where, h.size)
    hf_h, hf, hf_d = _hour_factor(data, where)
    site = data.get("site") or {}
    if not isinstance(site, dict):
        raise _err(where, "site: must be an object")
    sw = f"{where}: site"
    month = data.get("month")
    if month is not None and (isinstance(month, bool) or month not in range(1, 13)):
        raise _err(where, f"month: must be an integer 1..12 (got {month!r})")
    win = data.get("window_local_hours", [0, 24])
    if (
        not isinstance(win, list)
        or len(win) != 2
        or not all(isinstance(x, int | float) and not isinstance(x, bool) for x in win)
        or not 0 <= win[0] <= win[1] <= 24
    ):
        raise _err(
            where,
            f"window_local_hours: must be [start, end] with 0 <= start <= end <= 24 (got {win!r})",
        )
    elev = _number(site, "elevation_m", sw, None)
    if elev is not None and not h[0] - 1.0 <= elev <= h[-1]:
        raise _err(sw, f"elevation_m: {elev:g} m lies outside the profile's altitudes")
    return Climatology(
        name=str(data.get("name", where)),
        altitude_m=h,
        **prof,
        large_scale_fraction=frac,
        wave_q=q,
        length_scale_altitude_m=ls_h,
        length_scale_m=ls_l,
        month=month,
        window_local_hours=(float(win[0]), float(win[1])),
        latitude_deg=_number(site, "latitude_deg", sw, None),
        longitude_deg=_number(site, "longitude_deg", sw, None),
        elevation_m=elev,
        utc_offset_hours=_number(site, "utc_offset_hours", sw, 0.0),
        hour_factor_hours=hf_h,
        hour_factor=hf,
        hour_factor_depth_m=hf_d,
        source=str(data.get("source", "")),
        notes=str(data.get("notes", "")),
    )


def available_sites() -> list[str]:
    """Names of the climatologies shipped in ``sim_core/atmosphere/sites``."""
    return sorted(p.stem for p in SITES_DIR.glob("*.json"))


def load_climatology(path_or_name: str | Path) -> Climatology:
    """Load a climatology JSON file, or a shipped one by name (``"spaceport_america_december"``).

    This reads the path it is given (the local CLI's mode); the service resolves a user's name
    with :func:`sim_core.atmosphere.weather_source.weather_source` and ``confine_to`` first."""
    p = Path(path_or_name)
    if not p.exists() and p.suffix == "" and (SITES_DIR / f"{p.name}.json").exists():
        p = SITES_DIR / f"{p.name}.json"
    if not p.exists():
        raise ClimatologyError(
            f"{path_or_name}: no such file or shipped site "
            f"(shipped: {', '.join(available_sites())})"
        )
    try:
        data = json.loads(files.read_text_bounded(p, files.CLIMATOLOGY_MAX_BYTES, "climatology"))
    except files.FileReadError as exc:
        raise ClimatologyError(str(exc)) from None
    except json.JSONDecodeError as exc:
        raise ClimatologyError(f"{p.name}: not valid JSON ({exc})") from None
    except RecursionError:
        raise ClimatologyError(f"{p.name}: not valid JSON (nested too deeply)") from None
    return climatology_from_dict(data, where=p.name)
