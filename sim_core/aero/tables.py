"""Aerodynamic coefficient tables for the flight's hot path, built once per vehicle.

Normal force, centre of pressure, pitch-damping sums and roll coefficients are tabulated on a
uniform Mach grid 0–6 (step 0.05) from the full-range model (transonic.py: Barrowman, the C¹
transonic bridge, the supersonic methods); drag on the same Mach grid × a uniform altitude grid
(skin friction depends on the Reynolds number, hence on altitude) for power off and power on.

Imports override coefficient by coefficient (``Aerodynamics.source``): ``Mach,Cd`` CSVs for drag
(power-on falls back to power-off when only that is given), a RASAero II Aero Plots CSV for any
of CNα, CP and drag. With an imported CNα or CP, the per-component lift that the pitch-damping
sums need is the computed one scaled to the imported CNα and shifted to the imported CP:
S1 = CNα·x_cp exactly and S2 = k(S2 + 2Δx·S1 + Δx²·CNα) with k = CNα_imp/CNα, Δx = x_cp,imp − x_cp.
"""

from __future__ import annotations

import csv
import hashlib
import json
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .. import files
from ..atmosphere import us1976
from ..files import TABLE_FILE_MAX_BYTES, read_bytes_bounded
from .crossflow import body_crossflow
from .drag import base_area_m2, base_fill, drag_breakdown
from .rasaero import read_rasaero_csv
from .transonic import normal_force_parts

if TYPE_CHECKING:  # pragma: no cover
    from ..vehicle.schema import Vehicle

MACH_STEP = 0.05
MACH_MAX = 6.0
ALT_STEP_M = 10_000.0
ALT_MAX_M = 110_000.0


@dataclass(frozen=True)
class AeroTables:
    """Tables in the flight core's layout (see flight/layout.py A_* columns)."""

    mach_step: float
    aero: np.ndarray  # (n_mach, 6): CNα, x_cp, S1 = ΣCNαᵢxᵢ, S2 = ΣCNαᵢxᵢ², C_lδ, C_lp
    alt0_m: float
    alt_step_m: float
    cd: np.ndarray  # (2, n_alt, n_mach): power off, power on
    crossflow_k: float = 0.0  # body lift C_N,cf / sin²α on A_ref at M·sin α = 0 (crossflow.py)
    crossflow_x_m: float = 0.0  # where it acts [m aft of the nose tip]
    crossflow_ratio: tuple[float, ...] = ()  # its ratio on crossflow.py's M·sin α grid


def mach_grid() -> np.ndarray:
    """Uniform Mach grid of the tables, 0 to MACH_MAX."""
    return np.round(np.arange(0.0, MACH_MAX + 1e-9, MACH_STEP), 10)


def read_cd_csv(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Read a ``Mach,Cd`` CSV (an optional header row); returns (mach, cd) sorted by Mach.
    Regular files of at most ``TABLE_FILE_MAX_BYTES`` only (``sim_core.files``)."""
    path = Path(path)
    text = files.read_text_bounded(path, files.TABLE_FILE_MAX_BYTES, "drag table")
    ms: list[float] = []
    cds: list[float] = []
    for n, row in enumerate(csv.reader(text.splitlines()), start=1):
        if not row or not "".join(row).strip():
            continue
        try:
            m, c = float(row[0]), float(row[1])
        except (ValueError, IndexError) as exc:
            if n == 1:
                continue
            raise ValueError(
                f"{path.name} line {n}: expected 'Mach,Cd' numbers, got {row!r}"
            ) from exc
        if m < 0 or c < 0 or not np.isfinite(m + c):
            raise ValueError(f"{path.name} line {n}: Mach and Cd must be finite and >= 0")
        ms.append(m)
        cds.append(c)
    if len(ms) < 2:
        raise ValueError(f"{path.name}: a drag table needs at least two rows")
    order = np.argsort(ms)
    mach = np.asarray(ms)[order]
    if np.any(np.diff(mach) <= 0):
        raise ValueError(f"{path.name}: repeated Mach numbers")
    return mach, np.asarray(cds)[order]


def _reynolds_per_m(mach: np.ndarray, alt_msl: float) -> np.ndarray:
    """Reynolds number per metre ρ·V/μ at the standard atmosphere, Sutherland viscosity."""
    atm = us1976(min(alt_msl, 999_000.0))
    t = float(atm.temperature_k)
    mu = 1.458e-6 * t**1.5 / (t + 110.4)
    return float(atm.density_kgm3) * mach * float(atm.speed_of_sound_mps) / mu


def _geometry_key(vehicle: Vehicle) -> str:
    """What the coefficients depend on: the outer shape, the aerodynamics block without the
    dispersion multipliers (applied in flight) and any imported tables. The nozzle exit (a
    dispersed input of liquid engines) only scales the power-on base drag, applied after the
    cached build (:func:`build_tables`)."""
    aero = vehicle.aerodynamics.model_dump(exclude={"cd_scale", "cna_scale"})
    blob = {
        "components": [c.model_dump(exclude={"mass", "cg", "name"}) for c in vehicle.components],
        "aero": aero,
    }
    h = hashlib.sha1(json.dumps(blob, sort_keys=True, default=str).encode())
    for name in ("cd_power_off", "cd_power_on", "rasaero_csv"):
        f = getattr(vehicle.aerodynamics, name)
        if f:
            h.update(read_bytes_bounded(Path(vehicle.base_dir, f), TABLE_FILE_MAX_BYTES, name))
    return h.hexdigest()


@dataclass(frozen=True)
class _Build:
    """The nozzle-independent part of a vehicle's tables: power-on drag still without the
    nozzle's fill, and the base-drag term it scales (None for imported drag)."""

    tables: AeroTables
    base_cd: np.ndarray | None  # (n_alt, n_mach) power-off base drag on A_ref
    base_area_m2: float


_CACHE: dict[str, _Build] = {}
_CACHE_MAX = 64


def build_tables(vehicle: Vehicle) -> AeroTables:
    """Tabulate the vehicle's coefficients for the flight core. The build is cached by geometry,
    so the dispersed runs of a Monte Carlo campaign share one; only the power-on base drag,
    which depends on the (dispersed) nozzle exit, is redone per vehicle (:func:`_with_nozzle`)."""
    key = _geometry_key(vehicle)
    hit = _CACHE.get(key)
    if hit is None:
        hit = _build(vehicle)
        if len(_CACHE) >= _CACHE_MAX:
            _CACHE.pop(next(iter(_CACHE)))
        _CACHE[key] = hit
    return _with_nozzle(hit, vehicle)


def _build_tables(vehicle: Vehicle) -> AeroTables:
    """The tables without the cache."""
    return _with_nozzle(_build(vehicle), vehicle)


def _with_nozzle(build: _Build, vehicle: Vehicle) -> AeroTables:
    """The build's tables with the power-on drag of this vehicle's nozzle exit: C_D,on =
    C_D,off − C_D,base·(1 − fill), exact because the fill only scales the base term (drag.py)."""
    if build.base_cd is None:
        return build.tables
    fill = base_fill(build.base_area_m2, _nozzle_exit_diameter(vehicle))
    cd = build.tables.cd.copy()
    cd[1] = cd[0] - build.base_cd * (1.0 - fill)
    return replace(build.tables, cd=cd)


def _build(vehicle: Vehicle) -> _Build:
    machs = mach_grid()
    aero = np.zeros((machs.size, 6))
    parts = normal_force_parts(vehicle, machs)
    cna = parts.cn_alpha.sum(axis=0)
    s1 = parts.cn_x.sum(axis=0)
    s2 = parts.cn_xx.sum(axis=0)
    a = vehicle.aerodynamics
    ras = None
    if a.rasaero_csv:
        ras = read_rasaero_csv(Path(vehicle.base_dir) / a.rasaero_csv)
    x_cp = np.where(cna != 0, s1 / np.where(cna != 0, cna, 1.0), 0.0)
    if ras is not None and (a.source("cn_alpha") == "rasaero" or a.source("cp") == "rasaero"):
        cn_new = ras.at("cn_alpha", machs) if a.source("cn_alpha") == "rasaero" else cna
        cp_new = ras.at("cp_m", machs) if a.source("cp") == "rasaero" else x_cp
        k = np.where(cna != 0, cn_new / np.where(cna != 0, cna, 1.0), 0.0)
        dx = cp_new - x_cp
        s2 = k * (s2 + 2 * dx * s1 + dx * dx * cna)
        s1 = cn_new * cp_new
        cna, x_cp = cn_new, cp_new
    aero[:, 0] = cna
    aero[:, 1] = x_cp
    aero[:, 2] = s1
    aero[:, 3] = s2
    aero[:, 4] = parts.cl_delta
    # The flight core applies −C_lp·p·d/(2V) with a positive damping coefficient.
    aero[:, 5] = -parts.clp

    alts = np.arange(0.0, ALT_MAX_M + 1.0, ALT_STEP_M)
    cd = np.zeros((2, alts.size, machs.size))
    source = a.source("cd")
    base_cd = None
    if source == "csv":
        imported_off = read_cd_csv(Path(vehicle.base_dir) / a.cd_power_off)
        imported_on = read_cd_csv(Path(vehicle.base_dir) / a.cd_power_on) if a.cd_power_on else None
        cd[0, :, :] = np.interp(machs, *imported_off)
        cd[1, :, :] = np.interp(machs, *(imported_on or imported_off))
    elif source == "rasaero" and ras is not None:
        off = ras.at("cd_power_off", machs)
        on = ras.at("cd_power_on", machs) if np.all(np.isfinite(ras.cd_power_on)) else off
        cd[0, :, :] = off
        cd[1, :, :] = on
    else:
        mm = np.maximum(machs, 1e-3)[None, :]
        re = np.array([_reynolds_per_m(mm[0], alt) for alt in alts])  # (n_alt, n_mach)
        terms = drag_breakdown(vehicle, mm, re, False, 0.0)
        cd[0] = terms["total"]
        cd[1] = terms["total"]
        base_cd = np.asarray(terms["base"], dtype=float)
    cross = body_crossflow(vehicle)
    tables = AeroTables(MACH_STEP, aero, 0.0, ALT_STEP_M, cd, cross.k, cross.x_m, cross.ratio)
    return _Build(tables, base_cd, base_area_m2(vehicle) if base_cd is not None else 0.0)


def _nozzle_exit_diameter(vehicle: Vehicle) -> float:
    """Nozzle exit diameter that fills part of the base when firing [m]: a solid motor's is
    taken as 80 % of its casing diameter (typical of commercial reloads); a liquid engine's is its
    nozzle's exit diameter."""
    if vehicle.engine is not None:
        return vehicle.engine.nozzle.exit_diameter
    curve = vehicle.thrust_curve
    d = vehicle.motor.diameter or (curve.diameter_m if curve is not None else None) or 0.0
    return 0.8 * d
