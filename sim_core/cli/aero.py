"""Aerodynamic coefficients of a vehicle vs Mach number, as a table (and optionally a CSV).

``python -m sim_core aero VEHICLE.json [--mach 0.3 1.5 ...] [--altitude M] [--csv PATH]``

Columns: Mach, CNα [1/rad], CP [m from the nose tip and calibers], drag power off/on, roll
forcing C_lδ [1/rad] and damping C_lp. Coefficients that the vehicle file takes from an imported
table (``aerodynamics.*_source``) are shown as imported; the rest are computed
(:func:`sim_core.aero.coefficients`).
"""

from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

import numpy as np

from ..aero import coefficients
from ..aero.crossflow import body_crossflow, crossflow_factor
from ..aero.rasaero import read_rasaero_csv
from ..aero.tables import _nozzle_exit_diameter, read_cd_csv
from ..vehicle import load_vehicle

DEFAULT_MACH = (0.1, 0.3, 0.5, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0)
COLUMNS = (
    ("mach", "Mach", "{:.3f}"),
    ("cn_alpha", "CNa/rad", "{:.3f}"),
    ("cp_m", "CP m", "{:.4f}"),
    ("cp_cal", "CP cal", "{:.3f}"),
    ("cd_power_off", "Cd off", "{:.4f}"),
    ("cd_power_on", "Cd on", "{:.4f}"),
    ("cl_delta", "Cl_delta", "{:.3f}"),
    ("clp", "Cl_p", "{:.3f}"),
)


def aero_rows(vehicle, machs: list[float], altitude_m: float | None = None) -> list[dict]:
    """One dict per Mach number with the keys of ``COLUMNS`` (and ``sources``)."""
    a = vehicle.aerodynamics
    ras = None
    if a.rasaero_csv:
        ras = read_rasaero_csv(Path(vehicle.base_dir) / a.rasaero_csv)
    csv_off = csv_on = None
    if a.source("cd") == "csv":
        csv_off = read_cd_csv(Path(vehicle.base_dir) / a.cd_power_off)
        csv_on = read_cd_csv(Path(vehicle.base_dir) / a.cd_power_on) if a.cd_power_on else None
    nozzle = _nozzle_exit_diameter(vehicle)
    d = vehicle.reference_diameter_m
    rows = []
    for m in machs:
        c = coefficients(vehicle, m, altitude_m=altitude_m, nozzle_exit_d=nozzle)
        row = {
            "mach": m,
            "cn_alpha": c.cn_alpha,
            "cp_m": c.cp_m,
            "cd_power_off": c.cd_power_off,
            "cd_power_on": c.cd_power_on,
            "cl_delta": c.cl_delta,
            "clp": c.clp,
        }
        if ras is not None and a.source("cn_alpha") == "rasaero":
            row["cn_alpha"] = float(ras.at("cn_alpha", np.array(m)))
        if ras is not None and a.source("cp") == "rasaero":
            row["cp_m"] = float(ras.at("cp_m", np.array(m)))
        if ras is not None and a.source("cd") == "rasaero":
            row["cd_power_off"] = float(ras.at("cd_power_off", np.array(m)))
            on = ras.at("cd_power_on", np.array(m))
            row["cd_power_on"] = float(on) if np.isfinite(on) else row["cd_power_off"]
        if csv_off is not None:
            row["cd_power_off"] = float(np.interp(m, *csv_off))
            row["cd_power_on"] = float(np.interp(m, *(csv_on or csv_off)))
        row["cp_cal"] = row["cp_m"] / d
        rows.append(row)
    return rows


def run(args: argparse.Namespace) -> int:
    """Print the coefficient table; write it to ``--csv`` if asked."""
    vehicle = load_vehicle(args.vehicle)
    machs = sorted(args.mach) if args.mach else list(DEFAULT_MACH)
    if any(m < 0 or m > 6.0 for m in machs):
        print("error: --mach values must lie in 0 to 6", file=sys.stderr)
        return 2
    rows = aero_rows(vehicle, machs, args.altitude)
    a = vehicle.aerodynamics
    sources = ", ".join(f"{k} {a.source(k)}" for k in ("cn_alpha", "cp", "cd"))
    alt = "sea level" if args.altitude is None else f"{args.altitude:g} m"
    print(f"{vehicle.name} — d_ref {vehicle.reference_diameter_m:.4f} m, {alt} ({sources})")
    interference = {"pitts": "Pitts K_W(B) + K_B(W)", "barrowman": "classical 1 + r/(s + r)"}
    k = "Jorgensen eta*C_dn at M sin(alpha) = 0" if a.crossflow_k is None else "file's crossflow_k"
    rises = ", rising with M sin(alpha)" if a.crossflow_k is None else ""
    print(
        f"fin-body interference {interference[a.interference]}; body lift "
        f"{body_crossflow(vehicle).k:.3f}*sin^2(alpha) ({k} = {crossflow_factor(vehicle):.3f}"
        f"{rises})"
    )
    widths = [max(len(h), 8) for _, h, _ in COLUMNS]
    print("  ".join(h.rjust(w) for (_, h, _), w in zip(COLUMNS, widths, strict=True)))
    for row in rows:
        cells = [
            fmt.format(row[k]).rjust(w) for (k, _, fmt), w in zip(COLUMNS, widths, strict=True)
        ]
        print("  ".join(cells))
    if args.csv:
        with Path(args.csv).open("w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow([k for k, _, _ in COLUMNS])
            for row in rows:
                w.writerow([repr(float(row[k])) for k, _, _ in COLUMNS])
        print(f"table written to {args.csv}")
    return 0


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``python -m sim_core aero``."""
    parser.add_argument("vehicle", help="vehicle JSON file")
    parser.add_argument(
        "--mach",
        type=float,
        nargs="+",
        metavar="M",
        help="Mach numbers (0 to 6; default: a grid from 0.1 to 6)",
    )
    parser.add_argument(
        "--altitude",
        type=float,
        default=None,
        metavar="M",
        help="altitude for the Reynolds number [m] (default: sea-level standard)",
    )
    parser.add_argument("--csv", metavar="PATH", help="also write the table to a CSV file")
