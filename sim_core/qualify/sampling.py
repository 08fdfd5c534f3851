"""Seeded sampling of dispersed runs and application of their inputs to a vehicle dict.

Seeds (docs/architecture.md §4.4): run ``i`` of a campaign uses
``SeedSequence(campaign_seed, spawn_key=(i,))``. Its child 0, ``spawn_key=(i, 0)``, draws the run's
point in the unit hypercube (method ``"random"``); its child 1, ``spawn_key=(i, 1)``, gives the
63-bit ``weather_seed`` handed to the weather model.
Run 0 is the nominal flight: every input at its nominal value, multipliers at their defaults,
recovery scenario ``"normal"``, no weather perturbation (``weather_seed=None``).

Designs ``"lhs"`` (Latin hypercube) and ``"sobol"`` (scrambled Sobol', the first ``n_runs`` points
of the next power-of-two sequence) are drawn once for runs 1..n_runs from
``SeedSequence(campaign_seed)`` (the root, which no run uses). The design depends on ``n_runs``, so
every :class:`RunInputs` records ``method`` and ``design_runs``, and a single run is reproduced with
``resolve_run(spec, vehicle, seed, index, method=run.method, n_runs=run.design_runs)``.

Each coordinate of the unit point is turned into a perturbation by the inverse CDF of its
dispersion (:meth:`Dispersion.perturbation`), so all three methods share one code path and
``resolve_run`` gives bit-for-bit the values ``sample_runs`` gave.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.stats import qmc

from sim_core.qualify import units as u
from sim_core.qualify.paths import get_path, last_key, set_path
from sim_core.qualify.spec import (
    MULTIPLIERS,
    RAIL_TILT_TARGET,
    Dispersion,
    DispersionSpec,
    table_3_8_spec,
)

__all__ = [
    "METHODS",
    "Dispersion",
    "DispersionSpec",
    "table_3_8_spec",
    "RunInputs",
    "apply_inputs",
    "feature_matrix",
    "feature_names",
    "resolve_run",
    "resolve_unit_points",
    "sample_runs",
]

METHODS = ("random", "lhs", "sobol")
_EPS = 2.0**-54  # keeps unit coordinates strictly inside (0, 1) so inverse CDFs stay finite


@dataclass(frozen=True)
class RunInputs:
    """The resolved inputs of one run (plain data; ``to_dict`` is JSON-serialisable).

    ``values``: vehicle path -> SI value (a string for categorical fields), for
    :func:`apply_inputs`. ``multipliers``: every entry of :data:`MULTIPLIERS`, dispersed or at its
    default (units by name suffix).
    ``features``: one number per dispersed quantity (SI value, multiplier value, rail tilt split
    into down-range/cross-range components in degrees, category index), for analysis.
    ``seed``: ``{"entropy": campaign_seed, "spawn_key": [index]}``.
    """

    index: int
    seed: dict[str, Any]
    values: dict[str, float | str]
    multipliers: dict[str, float | str]
    weather_seed: int | None
    features: dict[str, float] = field(default_factory=dict)
    method: str = "random"
    design_runs: int | None = None

    @property
    def nominal(self) -> bool:
        """Whether this is the nominal run 0."""
        return self.index == 0

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable form."""
        return {
            "index": self.index,
            "seed": dict(self.seed),
            "values": dict(self.values),
            "multipliers": dict(self.multipliers),
            "weather_seed": self.weather_seed,
            "features": dict(self.features),
            "method": self.method,
            "design_runs": self.design_runs,
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> RunInputs:
        """Inverse of :meth:`to_dict`."""
        return cls(**data)


def _field_unit(vehicle: dict, path: str) -> tuple[float, str | None]:
    """(nominal SI value, unit the file writes the field in; None = SI)."""
    raw = get_path(vehicle, path)
    try:
        value, unit = u.parse_quantity(raw)
    except u.UnitError as exc:
        raise ValueError(f"{path}: {exc}") from None
    if unit is None and isinstance(raw, int | float):
        unit = u.key_unit(last_key(vehicle, path))
        value = u.to_si(raw, unit)
    return value, unit


def _check_dimensions(d: Dispersion, field_unit: str | None) -> None:
    if d.kind != "absolute" or d.units is None or field_unit is None:
        return
    if u.dimension(d.units) != u.dimension(field_unit):
        raise ValueError(
            f"{d.target}: dispersion units {d.units!r} do not match the field's unit {field_unit!r}"
        )


def _numeric(d: Dispersion, nominal_si: float, field_unit: str | None, delta: np.ndarray):
    """Dispersed SI values from perturbations ``delta`` (absolute or relative, see spec.py)."""
    if d.kind == "relative":
        if nominal_si == 0.0:
            raise ValueError(f"{d.target}: a relative dispersion needs a non-zero nominal value")
        fraction = delta * 0.01 if d.units == "%" else delta
        return nominal_si * (1.0 + fraction)
    _check_dimensions(d, field_unit)
    unit = d.units if d.units is not None else field_unit
    return nominal_si + delta * u.to_si(1.0, unit)


def _rail_offsets(theta_deg: np.ndarray, azimuth_deg: np.ndarray, elevation_deg: float):
    """Elevation and heading offsets (deg) of a rail tilted by theta towards azimuth.

    Nominal axis a0 at elevation E, heading 0 (east-north-up); tilt direction
    w = cos(az)·h + sin(az)·r with h the down-range direction perpendicular to a0 and r the
    horizontal right-hand direction; new axis a = cos(theta)·a0 + sin(theta)·w (exact rotation).
    """
    e, th, az = np.radians(elevation_deg), np.radians(theta_deg), np.radians(azimuth_deg)
    a0 = np.array([0.0, np.cos(e), np.sin(e)])
    h = np.array([0.0, np.sin(e), -np.cos(e)])
    r = np.array([1.0, 0.0, 0.0])
    w = np.cos(az)[:, None] * h + np.sin(az)[:, None] * r
    a = np.cos(th)[:, None] * a0 + np.sin(th)[:, None] * w
    new_elevation = np.degrees(np.arcsin(np.clip(a[:, 2], -1.0, 1.0)))
    heading = np.degrees(np.arctan2(a[:, 0], a[:, 1]))
    untilted = th == 0.0  # exact zeros for the nominal run (no round-off from the rotation)
    d_elevation = np.where(untilted, 0.0, new_elevation - elevation_deg)
    d_heading = np.where(untilted, 0.0, (heading + 180.0) % 360.0 - 180.0)
    return d_elevation, d_heading


def feature_names(spec: DispersionSpec) -> list[str]:
    """Column names of :func:`feature_matrix`, in spec order."""
    names: list[str] = []
    for d in spec.dispersions:
        if d.distribution == "rail_tilt":
            names += [f"{d.label}.downrange_deg", f"{d.label}.crossrange_deg"]
        else:
            names.append(d.label)
    return names


def _resolve_block(
    spec: DispersionSpec, vehicle: dict, q: np.ndarray | None, indices: list[int]
) -> tuple[list[dict], list[dict], list[dict]]:
    """values, multipliers and features for a block of runs (``q=None``: nominal)."""
    n = len(indices)
    values = [{} for _ in range(n)]
    mults = [dict(MULTIPLIERS) for _ in range(n)]
    feats = [{} for _ in range(n)]

    def put(rows: list[dict], key: str, column: Any) -> None:
        for row, item in zip(rows, column, strict=True):
            row[key] = item.item() if isinstance(item, np.generic) else item

    col = 0
    for d in spec.dispersions:
        block = None if q is None else q[:, col : col + d.n_dims]
        col += d.n_dims
        if d.distribution == "rail_tilt":
            if block is None:
                theta, azimuth = np.zeros(n), np.zeros(n)
            else:
                tilt = d.perturbation(block)
                theta = tilt[:, 0] * u.from_si(u.to_si(1.0, d.units or "deg"), "deg")
                azimuth = tilt[:, 1]
            elevation = d.nominal_elevation_deg
            if d.elevation_path is not None:
                elevation = u.from_si(_field_unit(vehicle, d.elevation_path)[0], "deg")
            de, dh = _rail_offsets(theta, azimuth, elevation)
            put(mults, "rail.elevation_offset_deg", de)
            put(mults, "rail.heading_offset_deg", dh)
            put(feats, f"{d.label}.downrange_deg", theta * np.cos(np.radians(azimuth)))
            put(feats, f"{d.label}.crossrange_deg", theta * np.sin(np.radians(azimuth)))
            continue
        is_mult = d.target in MULTIPLIERS
        delta = None if block is None else d.perturbation(block[:, 0])
        if d.distribution == "categorical":
            nominal = MULTIPLIERS[d.target] if is_mult else get_path(vehicle, d.target)
            choices = [nominal] + [name for name, _ in d.categories]
            idx = np.zeros(n, dtype=int) if delta is None else delta.astype(int)
            put(mults if is_mult else values, d.target, [choices[i] for i in idx])
            put(feats, d.label, idx.astype(float))
            continue
        if is_mult:
            native = u.key_unit(d.target.rsplit(".", 1)[1])
            nominal_native = float(MULTIPLIERS[d.target])
            _check_dimensions(d, native)
            unit_scale = u.to_si(1.0, native)
            nominal_si = nominal_native * unit_scale
            result = (
                np.full(n, nominal_si) if delta is None else _numeric(d, nominal_si, native, delta)
            )
            result = result / unit_scale
            put(mults, d.target, result)
        else:
            nominal_si, unit = _field_unit(vehicle, d.target)
            result = (
                np.full(n, nominal_si) if delta is None else _numeric(d, nominal_si, unit, delta)
            )
            put(values, d.target, result)
        put(feats, d.label, result)
    return values, mults, feats


def _weather_seed(campaign_seed: int, index: int) -> int:
    state = np.random.SeedSequence(campaign_seed, spawn_key=(index, 1)).generate_state(1, np.uint64)
    return int(state[0] >> np.uint64(1))


def _run_point(campaign_seed: int, index: int, dims: int) -> np.ndarray:
    rng = np.random.default_rng(np.random.SeedSequence(campaign_seed, spawn_key=(index, 0)))
    return rng.random(dims)


def _design(campaign_seed: int, method: str, n_runs: int, dims: int) -> np.ndarray:
    rng = np.random.default_rng(np.random.SeedSequence(campaign_seed))
    if dims == 0:
        return np.zeros((n_runs, 0))
    if method == "lhs":
        return qmc.LatinHypercube(d=dims, rng=rng).random(n_runs)
    m = max(0, int(np.ceil(np.log2(n_runs))))
    return qmc.Sobol(d=dims, scramble=True, rng=rng).random_base2(m)[:n_runs]


def _check_args(campaign_seed: int, method: str) -> None:
    if isinstance(campaign_seed, bool) or not isinstance(campaign_seed, int) or campaign_seed < 0:
        raise ValueError(f"campaign_seed must be a non-negative integer, got {campaign_seed!r}")
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")


def _assemble(spec, vehicle, campaign_seed, indices, q, method, design_runs, nominal=False):
    values, mults, feats = _resolve_block(spec, vehicle, None if nominal else q, indices)
    runs = []
    for j, i in enumerate(indices):
        weather = None if nominal or spec.weather is None else _weather_seed(campaign_seed, i)
        seed = {"entropy": campaign_seed, "spawn_key": [i]}
        runs.append(RunInputs(i, seed, values[j], mults[j], weather, feats[j], method, design_runs))
    return runs


def sample_runs(
    spec: DispersionSpec,
    vehicle_dict: dict,
    campaign_seed: int,
    n_runs: int,
    method: str = "random",
    include_nominal: bool = True,
) -> list[RunInputs]:
    """Resolved inputs of runs 0..n_runs (``n_runs`` dispersed runs plus the nominal run 0).

    A dispersion whose target path is missing from ``vehicle_dict`` raises ``ValueError`` naming it.
    """
    _check_args(campaign_seed, method)
    if n_runs < 0:
        raise ValueError("n_runs must be >= 0")
    indices = list(range(1, n_runs + 1))
    dims = spec.n_dims
    if method == "random":
        q = np.array([_run_point(campaign_seed, i, dims) for i in indices]).reshape(n_runs, dims)
    else:
        q = _design(campaign_seed, method, n_runs, dims) if n_runs else np.zeros((0, dims))
    q = np.clip(q + _EPS, _EPS, 1.0 - 2 * _EPS)
    design_runs = None if method == "random" else n_runs
    runs = _assemble(spec, vehicle_dict, campaign_seed, indices, q, method, design_runs)
    if include_nominal:
        nominal = _assemble(spec, vehicle_dict, campaign_seed, [0], None, method, design_runs, True)
        runs = nominal + runs
    return runs


def resolve_run(
    spec: DispersionSpec,
    vehicle_dict: dict,
    campaign_seed: int,
    index: int,
    method: str = "random",
    n_runs: int | None = None,
) -> RunInputs:
    """The inputs of run ``index`` alone, identical to ``sample_runs(...)[index]``.

    For ``"lhs"``/``"sobol"`` pass ``n_runs`` (the ``design_runs`` the run recorded).
    """
    _check_args(campaign_seed, method)
    if index == 0:
        return _assemble(spec, vehicle_dict, campaign_seed, [0], None, method, n_runs, True)[0]
    if method == "random":
        q = _run_point(campaign_seed, index, spec.n_dims)[None, :]
    else:
        if n_runs is None or not 1 <= index <= n_runs:
            raise ValueError(f"method {method!r} needs n_runs >= index (got n_runs={n_runs})")
        q = _design(campaign_seed, method, n_runs, spec.n_dims)[index - 1 : index]
    q = np.clip(q + _EPS, _EPS, 1.0 - 2 * _EPS)
    design_runs = None if method == "random" else n_runs
    return _assemble(spec, vehicle_dict, campaign_seed, [index], q, method, design_runs)[0]


def resolve_unit_points(
    spec: DispersionSpec,
    vehicle_dict: dict,
    points: np.ndarray,
    campaign_seed: int,
    first_index: int,
) -> list[RunInputs]:
    """Runs at chosen points of the unit hypercube (shape (n, spec.n_dims)), e.g. active learning.

    They are numbered ``first_index, first_index + 1, ...`` and get weather seeds from those
    indices; ``method`` is ``"explicit"``: such a run is re-flown from its stored values, not from
    its seed.
    """
    q = np.clip(np.atleast_2d(np.asarray(points, dtype=float)), _EPS, 1.0 - 2 * _EPS)
    if q.shape[1] != spec.n_dims:
        raise ValueError(f"points need {spec.n_dims} columns, got {q.shape[1]}")
    indices = list(range(first_index, first_index + q.shape[0]))
    return _assemble(spec, vehicle_dict, campaign_seed, indices, q, "explicit", None)


def feature_matrix(runs: list[RunInputs]) -> tuple[list[str], np.ndarray]:
    """(names, array (n_runs, n_features)) of the runs' features, for k-NN and sensitivity."""
    if not runs:
        return [], np.zeros((0, 0))
    names = list(runs[0].features)
    return names, np.array([[r.features[k] for k in names] for r in runs], dtype=float)


def apply_inputs(vehicle_dict: dict, resolved_inputs: RunInputs | dict[str, Any]) -> dict:
    """A deep copy of ``vehicle_dict`` with each dispersed field set to the run's value.

    ``resolved_inputs`` is a :class:`RunInputs` (its ``values``) or a ``path -> SI value`` dict.
    Each value is written the way the file wrote the field: ``"<number> <unit>"`` for a string
    with a unit suffix, a bare number in the key-suffix unit (``_deg``, ``_in``...) or SI
    otherwise; strings (categorical fields) are written as they are. Multipliers are not vehicle
    fields and are ignored here (the flight core reads ``RunInputs.multipliers``).
    """
    values = resolved_inputs.values if isinstance(resolved_inputs, RunInputs) else resolved_inputs
    out = copy.deepcopy(vehicle_dict)
    for path, value in values.items():
        if path in MULTIPLIERS or path == RAIL_TILT_TARGET:
            continue
        raw = get_path(out, path)
        if isinstance(value, str) or isinstance(raw, bool):
            set_path(out, path, value)
        elif isinstance(raw, str):
            set_path(out, path, u.format_quantity(value, u.parse_quantity(raw)[1]))
        else:
            set_path(out, path, u.from_si(value, u.key_unit(last_key(out, path))))
    return out
