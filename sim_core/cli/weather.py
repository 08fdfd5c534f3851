"""``python -m sim_core weather SOURCE``: sample weather profiles, write a CSV and a PNG plot.

SOURCE is a site climatology (``.json`` file or the name of a shipped site, e.g.
``spaceport_america_december``) or a profile database (GRAM Suite CSV or simple profile CSV).
Sample j is the weather of Monte Carlo run ``first_index + j`` of a campaign with seed ``--seed``,
exactly what :func:`~sim_core.atmosphere.stochastic.environment_for_run` gives that run.

The CSV is the simple profile layout of :mod:`sim_core.atmosphere.gram` (``run, altitude_m,
wind_east_mps, wind_north_mps, density_factor, temperature_factor``), so it can be read back as a
profile database. The plot follows the thesis's Fig. 3.5 (Rose 2021): every profile drawn as a
translucent line, east-west and north-south components side by side, with the sample mean.
"""

from __future__ import annotations

import argparse
import csv
import sys
import time
from pathlib import Path

import numpy as np

from ..atmosphere.climatology import Climatology, ClimatologyError, LaunchWindow, load_climatology
from ..atmosphere.gram import GramFormatError, load_profile_database
from ..atmosphere.stochastic import draw_weather, generate, weather_seed_for_run


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Arguments of ``python -m sim_core weather``."""
    p.add_argument("source", help="site climatology JSON (or shipped site name) or profile CSV")
    p.add_argument("--samples", type=int, default=100, help="number of profiles (default 100)")
    p.add_argument("--seed", type=int, default=1, help="campaign seed (default 1)")
    p.add_argument("--first-index", type=int, default=1, help="run index of sample 0 (default 1)")
    p.add_argument("--window-start", help="launch window start, ISO 8601 (e.g. 2021-12-01T08:00)")
    p.add_argument("--window-end", help="launch window end, ISO 8601")
    p.add_argument("--csv", type=Path, help="write the profiles to this CSV")
    p.add_argument("--plot", type=Path, help="PNG plot path (default: the CSV path with .png)")
    p.add_argument("--no-plot", action="store_true", help="do not draw the plot")
    p.add_argument("--max-altitude-km", type=float, default=None, help="plot up to this altitude")


def _window(args: argparse.Namespace) -> LaunchWindow | None:
    if (args.window_start is None) != (args.window_end is None):
        raise ValueError("give both --window-start and --window-end, or neither")
    if args.window_start is None:
        return None
    return LaunchWindow.parse(args.window_start, args.window_end)


def _load(source: str):
    p = Path(source)
    if p.suffix.lower() == ".csv":
        return load_profile_database(p)
    return load_climatology(source)


def _samples(src, args, window) -> list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
    """(altitude, east, north, density factor, temperature factor) per sample."""
    out = []
    if isinstance(src, Climatology):
        b = generate(src, args.samples, args.seed, first_index=args.first_index, window=window)
        cols = (b.east_mps, b.north_mps, b.density_factor, b.temperature_factor)
        return [(b.altitude_m, *(c[j] for c in cols)) for j in range(args.samples)]
    for j in range(args.samples):
        d = draw_weather(src, weather_seed_for_run(args.seed, args.first_index + j), window)
        r = src.realisations[d.realisation]
        out.append((r.altitude_m, r.east_mps, r.north_mps, r.density_factor, r.temperature_factor))
    return out


def write_csv(path: Path, samples: list, first_index: int) -> None:
    """Write samples in the simple profile-CSV layout (one row per sample and altitude)."""
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(
            [
                "run",
                "altitude_m",
                "wind_east_mps",
                "wind_north_mps",
                "density_factor",
                "temperature_factor",
            ]  # fmt: skip
        )
        for j, (h, e, n, d, t) in enumerate(samples):
            for row in zip(h, e, n, d, t, strict=True):
                w.writerow([first_index + j, *(f"{v:.6g}" for v in row)])


def plot_profiles(path: Path, samples: list, title: str, max_altitude_km: float | None) -> None:
    """Fig. 3.5-style PNG: translucent east-west and north-south wind profiles vs altitude."""
    import matplotlib  # deferred: matplotlib is heavy and only needed for the plot

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # deferred: after use("Agg"), so no display is needed

    fig, axes = plt.subplots(1, 2, figsize=(10, 6), sharey=True)
    alpha = float(np.clip(8.0 / max(len(samples), 1), 0.03, 0.4))
    grid = np.unique(np.concatenate([s[0] for s in samples]))
    top = np.inf if max_altitude_km is None else max_altitude_km * 1e3
    grid = grid[grid <= top]
    for k, (ax, label) in enumerate(zip(axes, ("East-West", "North-South"), strict=True)):
        for s in samples:
            m = s[0] <= top
            ax.plot(s[1 + k][m], s[0][m] / 1e3, color="tab:blue", alpha=alpha, lw=0.8)
        mean = np.mean([np.interp(grid, s[0], s[1 + k]) for s in samples], axis=0)
        ax.plot(mean, grid / 1e3, color="k", lw=1.8, label="sample mean")
        ax.axvline(0.0, color="0.5", lw=0.6)
        ax.set_xlabel(f"{label} wind [m/s] (positive toward {'east' if k == 0 else 'north'})")
        ax.grid(alpha=0.3)
        ax.legend(loc="lower right")
    axes[0].set_ylabel("Altitude above MSL [km]")
    axes[0].set_ylim(bottom=grid[0] / 1e3)
    fig.suptitle(f"{len(samples)} wind profiles: {title}")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _report(samples: list, elapsed: float) -> None:
    grid = samples[0][0]
    print(f"{len(samples)} profiles in {elapsed * 1e3:.0f} ms")
    print(" altitude_km   east mean / sigma   north mean / sigma   [m/s]")
    for z in (2.0, 5.0, 10.0, 12.0, 15.0, 20.0, 30.0, 50.0, 80.0):
        if not grid[0] <= z * 1e3 <= grid[-1]:
            continue
        e = np.array([np.interp(z * 1e3, s[0], s[1]) for s in samples])
        n = np.array([np.interp(z * 1e3, s[0], s[2]) for s in samples])
        print(f"{z:11.1f}   {e.mean():8.2f} / {e.std():6.2f}   {n.mean():9.2f} / {n.std():6.2f}")


def run(args: argparse.Namespace) -> int:
    """Execute a parsed ``weather`` command; returns the process exit status."""
    try:
        if args.samples < 1:
            raise ValueError("--samples must be >= 1")
        window = _window(args)
        src = _load(args.source)
        t0 = time.perf_counter()
        samples = _samples(src, args, window)
        elapsed = time.perf_counter() - t0
    except (ClimatologyError, GramFormatError, ValueError) as exc:
        print(f"weather: error: {exc}", file=sys.stderr)
        return 2
    _report(samples, elapsed)
    try:
        if args.csv is not None:
            write_csv(args.csv, samples, args.first_index)
            print(f"wrote {args.csv}")
        if not args.no_plot:
            png = args.plot or (args.csv.with_suffix(".png") if args.csv else Path("weather.png"))
            title = src.name if isinstance(src, Climatology) else Path(args.source).name
            plot_profiles(png, samples, title, args.max_altitude_km)
            print(f"wrote {png}")
    except OSError as exc:
        print(f"weather: error: {exc}", file=sys.stderr)
        return 2
    return 0
