"""fly one vehicle from the pad to landing

``python -m sim_core fly VEHICLE.json [--wind-speed M/S --wind-from DEG] [--json] [--csv PATH]``
prints the vehicle's events and summary (or the summary as JSON) and optionally writes the time
series; the exit status is 0 for a flight that ended "ok", 1 otherwise.
"""

from __future__ import annotations

import argparse
import json

from ..atmosphere.environment import Environment
from ..flight.simulate import FlightOptions, fly
from ..vehicle import load_vehicle


def _fmt(v) -> str:
    if v is None:
        return "—"
    if isinstance(v, float):
        return f"{v:,.3f}" if abs(v) < 1e6 else f"{v:.4e}"
    if isinstance(v, list):
        return "; ".join(v) if v else "none"
    return str(v)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Arguments of ``python -m sim_core fly``."""
    p.add_argument("vehicle", help="vehicle JSON file")
    p.add_argument(
        "--wind-speed",
        type=float,
        default=0.0,
        metavar="M/S",
        help="constant wind speed [m/s] (default 0)",
    )
    p.add_argument(
        "--wind-from",
        type=float,
        default=0.0,
        metavar="DEG",
        help="direction the wind blows from, degrees clockwise from north",
    )
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.add_argument("--csv", metavar="PATH", help="write the time series to a CSV file")
    p.add_argument(
        "--no-earth-rotation",
        action="store_true",
        help="switch off the Coriolis and centrifugal terms",
    )


def run(args: argparse.Namespace) -> int:
    """Fly one vehicle and print its summary (or JSON); optionally write the time series."""
    vehicle = load_vehicle(args.vehicle)
    env = Environment.standard(args.wind_speed, args.wind_from)
    result = fly(vehicle, env, FlightOptions(earth_rotation=not args.no_earth_rotation))
    if args.csv:
        result.to_csv(args.csv)
    if args.json:
        print(
            json.dumps(
                {"status": result.status, "events": result.events, "summary": result.summary},
                indent=2,
            )
        )
    else:
        print(f"{vehicle.name} — {result.status}")
        for name, t in result.events.items():
            print(f"  {name:<16} t = {t:9.3f} s")
        for key, value in result.summary.items():
            print(f"  {key:<26} {_fmt(value)}")
        if args.csv:
            print(f"time series written to {args.csv}")
    return 0 if result.ok else 1
