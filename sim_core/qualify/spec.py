"""Dispersion specification: which inputs are uncertain and how (JSON-able plain data).

A spec is a list of :class:`Dispersion` entries plus optional weather settings. As JSON::

    {"dispersions": [
        {"target": "engine.regulator.pressure", "sigma": 50, "units": "psi"},
        {"target": "aero.cd_scale", "distribution": "normal", "kind": "relative",
         "sigma": 5.1, "units": "%"},
        {"target": "rail.tilt", "distribution": "rail_tilt", "sigma": 1.5, "units": "deg"},
        {"target": "recovery.scenario", "distribution": "categorical",
         "categories": {"drogue_only": 0.01, "ballistic": 0.002}}
     ],
     "weather": {}}

Each entry draws a *perturbation* δ and applies it to the nominal value of its target:

* ``kind="absolute"``: value = nominal + δ, δ in ``units`` (default: the field's own unit — the unit
  suffix of a string value such as ``"350 psi"``, the ``_<unit>`` suffix of the key, SI otherwise).
* ``kind="relative"``: value = nominal · (1 + δ), δ a fraction (``units="%"`` gives percent).

Distributions of δ (parameters in the entry's units): ``normal`` (the default; ``mean`` default
0, ``sigma``), ``truncnorm`` (normal cut to ``[low, high]``, default mean ± 3 sigma), ``uniform``
(``low``, ``high``), ``triangular`` (``low``, ``peak`` default mid-range, ``high``). Two special
ones:

* ``rail_tilt`` (target ``rail.tilt``): the rail axis is tilted by an angle whose magnitude is
  half-normal with scale ``sigma`` (the thesis's "1.5° from vertical in a random direction")
  towards an azimuth uniform on [0°, 360°); returned as the multipliers
  ``rail.elevation_offset_deg`` and ``rail.heading_offset_deg`` relative to the nominal rail
  (elevation read from ``elevation_path`` in the vehicle, else ``nominal_elevation_deg``,
  default 90° = vertical).
* ``categorical``: ``categories`` maps value -> probability; the remaining probability keeps the
  nominal value (for ``recovery.scenario``: ``"normal"``). Scenarios of the thesis §4.3.1:
  ``drogue_only`` (main fails) and ``ballistic`` (no parachute).

Targets are vehicle-file paths (see :mod:`sim_core.qualify.paths`) or the model multipliers of
:data:`MULTIPLIERS`, which the flight core reads from ``RunInputs.multipliers``.

Every entry is checked when it is built: numbers finite (NaN and ±Infinity would make every run
NaN, and a verdict of such runs means nothing), ``sigma`` > 0 (and a relative one at most 100 %),
``low`` < ``high``, category probabilities in [0, 1] summing to at most 1, names, targets and
category labels strings of at most :data:`MAX_NAME_CHARS` characters, unknown keys refused. The
weather options are checked too (``sim_core.atmosphere.weather_source.check_weather_options``), so
a spec that no run could fly is refused when a campaign is created, not in each of its runs.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np
from scipy import stats

from sim_core.atmosphere.weather_source import check_weather_options
from sim_core.qualify import units as u

__all__ = [
    "DISTRIBUTIONS",
    "MULTIPLIERS",
    "RECOVERY_SCENARIOS",
    "TABLE_3_8_PATHS",
    "Dispersion",
    "DispersionSpec",
    "airframe_dispersions",
    "table_3_8_spec",
]

DISTRIBUTIONS = ("normal", "truncnorm", "uniform", "triangular", "rail_tilt", "categorical")
KINDS = ("absolute", "relative")
RECOVERY_SCENARIOS = ("normal", "drogue_only", "ballistic")

#: Model multipliers the flight core reads, with their nominal values. Units follow the name suffix
#: (``_deg`` degrees, ``_cal`` calibers, ``_m`` metres; ``_scale`` is a dimensionless factor).
MULTIPLIERS: dict[str, float | str] = {
    "aero.cd_scale": 1.0,
    "aero.cna_scale": 1.0,
    "aero.cp_shift_cal": 0.0,
    "mass.cg_shift_m": 0.0,
    "rail.elevation_offset_deg": 0.0,
    "rail.heading_offset_deg": 0.0,
    "recovery.scenario": "normal",
}
RAIL_TILT_TARGET = "rail.tilt"

#: Vehicle-file paths assumed by :func:`table_3_8_spec` (override any of them by key).
TABLE_3_8_PATHS: dict[str, str] = {
    "regulator_pressure": "engine.regulator.pressure",
    "fuel_venturi_throat": "engine.fuel.venturi_throat_diameter",
    "oxidizer_venturi_throat": "engine.oxidizer.venturi_throat_diameter",
    "fuel_tank_pressure": "engine.fuel.tank_pressure",
    "oxidizer_tank_pressure": "engine.oxidizer.tank_pressure",
    "nozzle_efficiency": "engine.nozzle.efficiency",
    "throat_diameter": "engine.nozzle.throat_diameter",
    "exit_diameter": "engine.nozzle.exit_diameter",
}

_FIELDS = (
    "target",
    "distribution",
    "kind",
    "sigma",
    "mean",
    "low",
    "high",
    "peak",
    "units",
    "categories",
    "nominal_elevation_deg",
    "elevation_path",
    "name",
)


MAX_NAME_CHARS = 200  # targets, names, elevation paths, category labels
MAX_DISPERSIONS = 200
MAX_CATEGORIES = 100
_NUMBERS = ("sigma", "mean", "low", "high", "peak", "nominal_elevation_deg")


def _err(target: str, message: str) -> ValueError:
    return ValueError(f"dispersion {target!r}: {message}")


def _is_number(value: Any) -> bool:
    # numbers.Real: Python and NumPy numbers alike; a bool is not a number here
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def _check_text(target: Any, key: str, value: Any, optional: bool = True) -> None:
    if value is None and optional:
        return
    if not isinstance(value, str) or not value or len(value) > MAX_NAME_CHARS:
        raise _err(target, f"{key} must be a string of 1 to {MAX_NAME_CHARS} characters")


@dataclass(frozen=True)
class Dispersion:
    """One uncertain input (see the module docstring for the meaning of each field)."""

    target: str
    distribution: str = "normal"
    kind: str = "absolute"
    sigma: float | None = None
    mean: float = 0.0
    low: float | None = None
    high: float | None = None
    peak: float | None = None
    units: str | None = None
    categories: tuple[tuple[str, float], ...] = ()
    nominal_elevation_deg: float = 90.0
    elevation_path: str | None = None
    name: str | None = None

    def __post_init__(self) -> None:
        t, d = self.target, self.distribution
        if not isinstance(t, str) or not t or len(t) > MAX_NAME_CHARS:
            shown = t if not isinstance(t, str) else t[:40] + ("…" if len(t) > 40 else "")
            raise ValueError(
                f"dispersion target must be a string of 1 to {MAX_NAME_CHARS} characters, "
                f"got {shown!r}"
            )
        for key in ("name", "units", "elevation_path"):
            _check_text(t, key, getattr(self, key))
        for key in _NUMBERS:
            v = getattr(self, key)
            if v is None and key not in ("mean", "nominal_elevation_deg"):
                continue
            if not _is_number(v) or not math.isfinite(v):
                raise _err(t, f"{key} must be a finite number (got {v!r})")
        if not 0 < self.nominal_elevation_deg <= 90:
            raise _err(t, "nominal_elevation_deg must lie in (0, 90]")
        if not isinstance(d, str) or d not in DISTRIBUTIONS:
            raise _err(t, f"unknown distribution {d!r} (one of {', '.join(DISTRIBUTIONS)})")
        if self.kind not in KINDS:
            raise _err(t, f"kind must be 'absolute' or 'relative', got {self.kind!r}")
        if self.units is not None:
            try:
                u.dimension(self.units)
            except u.UnitError as exc:
                raise _err(t, str(exc)) from None
        if self.kind == "relative" and self.units not in (None, "%"):
            raise _err(t, "a relative dispersion takes no units other than '%'")
        if d in ("normal", "truncnorm", "rail_tilt") and not (self.sigma and self.sigma > 0):
            raise _err(t, f"{d} needs sigma > 0")
        if self.sigma is not None and self.sigma <= 0:
            raise _err(t, "sigma must be > 0")
        # value = nominal·(1 + δ): beyond 100 % the draws flip the value's sign routinely
        fraction = (self.sigma or 0.0) * (0.01 if self.units == "%" else 1.0)
        if self.kind == "relative" and fraction > 1.0:
            raise _err(t, "a relative sigma must be at most 100 % (1 as a fraction)")
        if d in ("uniform", "triangular"):
            if self.low is None or self.high is None or not self.low < self.high:
                raise _err(t, f"{d} needs low < high")
            if self.sigma is not None:
                raise _err(t, f"{d} takes low/high, not sigma")
        if d == "truncnorm" and not self.bounds[0] < self.bounds[1]:
            raise _err(t, "truncnorm needs low < high")
        if d == "triangular" and not self.low <= self.triangle_peak <= self.high:
            raise _err(t, "triangular needs low <= peak <= high")
        if d == "rail_tilt" and (t != RAIL_TILT_TARGET or self.kind != "absolute"):
            raise _err(t, f"rail_tilt must target {RAIL_TILT_TARGET!r} with kind 'absolute'")
        if d == "rail_tilt" and self.units is not None and u.dimension(self.units) != "angle":
            raise _err(t, "rail_tilt sigma must be an angle")
        if t == RAIL_TILT_TARGET and d != "rail_tilt":
            raise _err(t, "rail.tilt takes the rail_tilt distribution")
        if d == "categorical":
            if len(self.categories) > MAX_CATEGORIES:
                raise _err(t, f"categorical takes at most {MAX_CATEGORIES} categories")
            for label, _ in self.categories:
                _check_text(t, "a category label", label, optional=False)
            probs = [p for _, p in self.categories]
            if (
                not probs
                or any(not _is_number(p) or not 0.0 <= p <= 1.0 for p in probs)
                or sum(probs) > 1.0 + 1e-12
            ):
                raise _err(t, "categorical needs categories with probabilities in [0, 1], sum <= 1")
            if t == "recovery.scenario":
                bad = [c for c, _ in self.categories if c not in RECOVERY_SCENARIOS]
                if bad:
                    raise _err(t, f"unknown recovery scenario(s) {bad} ({RECOVERY_SCENARIOS})")
        elif self.categories:
            raise _err(t, "categories are only for the categorical distribution")

    @property
    def label(self) -> str:
        """Name used in tables and feature matrices (``name`` or the target path)."""
        return self.name or self.target

    @property
    def n_dims(self) -> int:
        """Number of uniform variates this entry consumes per run (2 for rail_tilt, else 1)."""
        return 2 if self.distribution == "rail_tilt" else 1

    @property
    def bounds(self) -> tuple[float, float]:
        """Truncation bounds of δ for truncnorm (default mean ± 3 sigma)."""
        sigma = self.sigma or 0.0
        low = self.mean - 3.0 * sigma if self.low is None else self.low
        high = self.mean + 3.0 * sigma if self.high is None else self.high
        return float(low), float(high)

    @property
    def triangle_peak(self) -> float:
        """Mode of the triangular distribution (default mid-range)."""
        if self.peak is not None:
            return float(self.peak)
        return 0.5 * (float(self.low) + float(self.high))

    def perturbation(self, q: np.ndarray) -> np.ndarray:
        """δ at probability levels ``q`` in (0, 1) (inverse CDF, in the entry's own units).

        For rail_tilt ``q`` has shape (..., 2) and the result stacks the tilt magnitude (in
        ``units``, default degrees) and the tilt azimuth (degrees from the nominal rail heading,
        clockwise seen from above); categorical returns category indices (0 = keep the nominal,
        i = the i-th category).
        """
        q = np.asarray(q, dtype=float)
        d = self.distribution
        if d == "normal":
            return stats.norm.ppf(q, loc=self.mean, scale=self.sigma)
        if d == "truncnorm":
            low, high = self.bounds
            a, b = (low - self.mean) / self.sigma, (high - self.mean) / self.sigma
            return stats.truncnorm.ppf(q, a, b, loc=self.mean, scale=self.sigma)
        if d == "uniform":
            return self.low + q * (self.high - self.low)
        if d == "triangular":
            width = self.high - self.low
            c = (self.triangle_peak - self.low) / width
            return stats.triang.ppf(q, c, loc=self.low, scale=width)
        if d == "rail_tilt":
            magnitude = stats.halfnorm.ppf(q[..., 0], scale=self.sigma)
            return np.stack([magnitude, 360.0 * q[..., 1]], axis=-1)
        edges = np.cumsum([p for _, p in self.categories])
        # q below the summed category probabilities picks a category; above it keeps the nominal.
        index = np.searchsorted(edges, q, side="right") + 1
        return np.where(q < edges[-1], index, 0)

    def to_dict(self) -> dict[str, Any]:
        """Plain-data form: target, distribution and every field that differs from its default."""
        out: dict[str, Any] = {"target": self.target, "distribution": self.distribution}
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name in out or value == f.default:
                continue
            out[f.name] = dict(value) if f.name == "categories" else value
        return out

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Dispersion:
        """Build from plain data; unknown keys raise ``ValueError``."""
        if not isinstance(data, dict):
            raise ValueError(f"a dispersion must be an object, got {type(data).__name__}")
        unknown = sorted(set(data) - set(_FIELDS))
        if unknown:
            raise ValueError(f"dispersion {data.get('target')!r}: unknown key(s) {unknown}")
        kwargs = dict(data)
        target = data.get("target")
        categories = kwargs.get("categories")
        if categories is not None:
            pairs = categories.items() if isinstance(categories, dict) else categories
            try:
                pairs = [(k, v) for k, v in pairs]
            except (TypeError, ValueError):
                raise _err(target, "categories must map labels to probabilities") from None
            if any(not _is_number(v) for _, v in pairs):
                raise _err(target, "categorical needs categories with numeric probabilities")
            kwargs["categories"] = tuple((k, float(v)) for k, v in pairs)
        for key in _NUMBERS:
            if kwargs.get(key) is not None:
                # numbers only: a string such as "0.1" is a mistake to report, not to convert
                if not _is_number(kwargs[key]):
                    raise _err(target, f"{key} must be a finite number (got {kwargs[key]!r})")
                kwargs[key] = float(kwargs[key])
        return cls(**kwargs)


@dataclass(frozen=True)
class DispersionSpec:
    """A campaign's uncertain inputs.

    ``weather``: None for no weather dispersion; otherwise a dict of options passed unchanged to the
    weather model, and every dispersed run gets its own ``weather_seed``.
    """

    dispersions: tuple[Dispersion, ...] = ()
    weather: dict[str, Any] | None = field(default=None, compare=True)

    def __post_init__(self) -> None:
        object.__setattr__(self, "dispersions", tuple(self.dispersions))
        if len(self.dispersions) > MAX_DISPERSIONS:
            raise ValueError(f"dispersion spec: at most {MAX_DISPERSIONS} dispersions")
        if self.weather is not None:
            # WeatherOptionError (a ValueError naming the option) passes through unchanged

            check_weather_options(self.weather)
        targets = [d.target for d in self.dispersions]
        dupes = sorted({t for t in targets if targets.count(t) > 1})
        if dupes:
            raise ValueError(f"several dispersions target {dupes}")
        labels = [d.label for d in self.dispersions]
        if len(set(labels)) != len(labels):
            raise ValueError("dispersion names must be unique")

    @property
    def n_dims(self) -> int:
        """Dimension of the unit hypercube one run is drawn from."""
        return sum(d.n_dims for d in self.dispersions)

    def to_dict(self) -> dict[str, Any]:
        """Plain-data (JSON) form; :meth:`from_dict` reads it back."""
        return {
            "dispersions": [d.to_dict() for d in self.dispersions],
            "weather": None if self.weather is None else dict(self.weather),
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any] | list[dict[str, Any]]) -> DispersionSpec:
        """Build from ``{"dispersions": [...], "weather": ...}`` or from a bare list of entries."""
        if isinstance(data, list):
            data = {"dispersions": data}
        if not isinstance(data, dict):
            raise ValueError("dispersion spec: must be an object or a list of dispersions")
        unknown = sorted(str(k) for k in set(data) - {"dispersions", "weather"})
        if unknown:
            raise ValueError(f"dispersion spec: unknown key(s) {unknown}")
        weather = data.get("weather")
        if weather is not None and not isinstance(weather, dict):
            raise ValueError("dispersion spec: weather must be an object or null")
        raw = data.get("dispersions", ())
        if not isinstance(raw, list | tuple):
            raise ValueError("dispersion spec: dispersions must be a list")
        if len(raw) > MAX_DISPERSIONS:
            raise ValueError(f"dispersion spec: at most {MAX_DISPERSIONS} dispersions")
        entries = tuple(Dispersion.from_dict(d) for d in raw)
        return cls(dispersions=entries, weather=weather)


def airframe_dispersions(rail_elevation_path: str | None = None) -> list[Dispersion]:
    """Table 3.8's vehicle-independent part: Cd and CNα ×5.1 % (relative), CP 0.5 cal, CG 0.5 in
    and a 1.5° rail tilt in a random direction (``rail_elevation_path``: see
    :func:`table_3_8_spec`)."""
    return [
        Dispersion(target="aero.cd_scale", sigma=5.1, units="%", name="cd_scale", kind="relative"),
        Dispersion(
            target="aero.cna_scale", sigma=5.1, units="%", name="cna_scale", kind="relative"
        ),
        Dispersion(target="aero.cp_shift_cal", sigma=0.5, units="cal", name="cp_shift"),
        Dispersion(target="mass.cg_shift_m", sigma=0.5, units="in", name="cg_shift"),
        Dispersion(
            target=RAIL_TILT_TARGET,
            distribution="rail_tilt",
            sigma=1.5,
            units="deg",
            name="rail_tilt",
            elevation_path=rail_elevation_path,
        ),
    ]


def table_3_8_spec(
    paths: dict[str, str] | None = None,
    *,
    include_weather: bool = True,
    weather_options: dict[str, Any] | None = None,
    recovery_failures: dict[str, float] | None = None,
    rail_elevation_path: str | None = None,
) -> DispersionSpec:
    """The thesis's Table 3.8 epistemic uncertainties (all normal, one standard deviation each).

    Regulator pressure 50 psi; fuel and oxidiser venturi throats 0.0005 in; initial tank pressures
    10 psi; nozzle efficiency 1 % (taken as one percentage point, absolute); nozzle throat and exit
    diameters 0.001 in; Cd and CNα multipliers 5.1 % (relative); CP 0.5 cal; CG 0.5 in; rail tilt
    1.5° in a random direction. ``paths`` overrides :data:`TABLE_3_8_PATHS` by key. Weather (the
    thesis's aleatoric uncertainty) is on by default with ``weather_options`` (default ``{}``: the
    weather model's defaults) and a seed per run. ``recovery_failures``: optional
    ``{"drogue_only": p, "ballistic": p}`` (thesis §4.3.1; the rest of the probability is
    ``"normal"``). ``rail_elevation_path``: where the vehicle file gives the nominal rail elevation
    (default: vertical rail).
    """
    p = dict(TABLE_3_8_PATHS)
    if paths:
        unknown = sorted(set(paths) - set(p))
        if unknown:
            raise ValueError(f"table_3_8_spec: unknown path key(s) {unknown} (have {sorted(p)})")
        p.update(paths)

    def normal(target: str, sigma: float, units: str, name: str, kind: str = "absolute"):
        return Dispersion(target=target, sigma=sigma, units=units, name=name, kind=kind)

    entries = [
        normal(p["regulator_pressure"], 50.0, "psi", "regulator_pressure"),
        normal(p["fuel_venturi_throat"], 0.0005, "in", "fuel_venturi_throat"),
        normal(p["oxidizer_venturi_throat"], 0.0005, "in", "oxidizer_venturi_throat"),
        normal(p["fuel_tank_pressure"], 10.0, "psi", "fuel_tank_pressure"),
        normal(p["oxidizer_tank_pressure"], 10.0, "psi", "oxidizer_tank_pressure"),
        normal(p["nozzle_efficiency"], 1.0, "%", "nozzle_efficiency"),
        normal(p["throat_diameter"], 0.001, "in", "throat_diameter"),
        normal(p["exit_diameter"], 0.001, "in", "exit_diameter"),
        *airframe_dispersions(rail_elevation_path),
    ]
    if recovery_failures:
        entries.append(
            Dispersion(
                target="recovery.scenario",
                distribution="categorical",
                categories=tuple(recovery_failures.items()),
                name="recovery_scenario",
            )
        )
    weather = dict(weather_options or {}) if include_weather else None
    return DispersionSpec(dispersions=tuple(entries), weather=weather)
