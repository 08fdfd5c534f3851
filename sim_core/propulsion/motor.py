"""Prescribed-thrust motors: RASP ``.eng`` and ``time,thrust`` CSV thrust curves.

The thrust curve is piecewise linear between the file's points, starting from (0, 0). Propellant
mass drains in proportion to the impulse delivered (the usual assumption for solid motors and
what RASP-based tools do): m_p(t) = m_p0 · (1 − I(t)/I_total).

Files are read through :func:`sim_core.files.read_text_bounded` (regular files of at most
``MOTOR_FILE_MAX_BYTES``): a device or a huge file is an error, not a worker reading forever.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import files


class MotorFileError(ValueError):
    """A thrust-curve file that cannot be read; the message says where and why."""


@dataclass(frozen=True)
class ThrustCurve:
    """A thrust curve: time [s] and thrust [N] arrays, plus what the file's header gave."""

    time_s: np.ndarray
    thrust_n: np.ndarray
    name: str = ""
    diameter_m: float | None = None
    length_m: float | None = None
    propellant_mass_kg: float | None = None
    total_mass_kg: float | None = None

    @property
    def burn_time_s(self) -> float:
        """Time of the last point of the curve [s]."""
        return float(self.time_s[-1])

    @property
    def total_impulse_ns(self) -> float:
        """Total impulse [N·s], trapezoidal integral of the piecewise-linear curve."""
        return float(np.trapezoid(self.thrust_n, self.time_s))

    def cumulative_impulse(self, t: np.ndarray) -> np.ndarray:
        """Impulse delivered up to each time in ``t`` [N·s], exact for a piecewise-linear curve."""
        t = np.clip(np.asarray(t, dtype=float), 0.0, self.burn_time_s)
        seg = np.concatenate(
            [
                [0.0],
                np.cumsum(0.5 * (self.thrust_n[1:] + self.thrust_n[:-1]) * np.diff(self.time_s)),
            ]
        )
        i = np.clip(np.searchsorted(self.time_s, t, side="right") - 1, 0, len(self.time_s) - 2)
        t0, f0 = self.time_s[i], self.thrust_n[i]
        slope = (self.thrust_n[i + 1] - f0) / (self.time_s[i + 1] - t0)
        dt = t - t0
        return seg[i] + f0 * dt + 0.5 * slope * dt * dt


def _read(path: Path) -> str:
    """The file's text, bounded (module docstring); MotorFileError when it cannot be read."""
    try:
        return files.read_text_bounded(path, files.MOTOR_FILE_MAX_BYTES, "motor file")
    except files.FileReadError as exc:
        raise MotorFileError(str(exc)) from None


def _finish(times: list[float], thrusts: list[float], where: str, **header) -> ThrustCurve:
    if len(times) < 2:
        raise MotorFileError(
            f"{where}: needs at least two (time, thrust) points, found {len(times)}"
        )
    t = np.asarray(times, dtype=float)
    f = np.asarray(thrusts, dtype=float)
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(f))):
        raise MotorFileError(f"{where}: non-finite time or thrust value")
    if np.any(f < 0):
        raise MotorFileError(f"{where}: negative thrust {f.min()} N")
    if t[0] < 0:
        raise MotorFileError(f"{where}: negative time {t[0]} s")
    if np.any(np.diff(t) <= 0):
        k = int(np.argmax(np.diff(t) <= 0))
        raise MotorFileError(f"{where}: times must increase (t={t[k + 1]} s after t={t[k]} s)")
    if t[0] > 0:
        t = np.concatenate([[0.0], t])
        f = np.concatenate([[0.0], f])
    # A curve ending at non-zero thrust is an instantaneous cut-off at its last time: the
    # flight core treats the end of the table as a known-time event, so no ramp is needed.
    if np.trapezoid(f, t) <= 0:
        raise MotorFileError(f"{where}: total impulse is zero")
    return ThrustCurve(time_s=t, thrust_n=f, **header)


def read_eng(path: str | Path) -> ThrustCurve:
    """Read a RASP ``.eng`` file: comment lines start with ';', then a header line
    ``name diameter_mm length_mm delays propellant_kg total_kg manufacturer`` and
    ``time thrust`` pairs in seconds and newtons."""
    path = Path(path)
    lines = _read(path).splitlines()
    header = None
    times: list[float] = []
    thrusts: list[float] = []
    for n, raw in enumerate(lines, start=1):
        line = raw.split(";", 1)[0].strip()
        if not line:
            continue
        parts = line.split()
        if header is None:
            if len(parts) < 7:
                raise MotorFileError(
                    f"{path.name} line {n}: RASP header needs 7 fields "
                    "(name diameter length delays propellant_mass total_mass maker), "
                    f"found {len(parts)}"
                )
            try:
                header = dict(
                    name=parts[0],
                    diameter_m=float(parts[1]) * 1e-3,
                    length_m=float(parts[2]) * 1e-3,
                    propellant_mass_kg=float(parts[4]),
                    total_mass_kg=float(parts[5]),
                )
            except ValueError as exc:
                raise MotorFileError(f"{path.name} line {n}: bad RASP header: {exc}") from exc
            continue
        if len(parts) != 2:
            raise MotorFileError(f"{path.name} line {n}: expected 'time thrust', got {line!r}")
        try:
            times.append(float(parts[0]))
            thrusts.append(float(parts[1]))
        except ValueError as exc:
            raise MotorFileError(f"{path.name} line {n}: not a number in {line!r}") from exc
    if header is None:
        raise MotorFileError(f"{path.name}: no RASP header line found")
    return _finish(times, thrusts, path.name, **header)


def read_thrust_csv(path: str | Path) -> ThrustCurve:
    """Read a ``time,thrust`` CSV (seconds, newtons); a non-numeric first row is a header."""
    path = Path(path)
    text = _read(path)
    times: list[float] = []
    thrusts: list[float] = []
    for n, row in enumerate(csv.reader(text.splitlines()), start=1):
        if not row or not "".join(row).strip() or row[0].lstrip().startswith("#"):
            continue
        if len(row) < 2:
            raise MotorFileError(f"{path.name} line {n}: expected 'time,thrust', got {row!r}")
        try:
            t, f = float(row[0]), float(row[1])
        except ValueError as exc:
            if n == 1 and not times:
                continue
            raise MotorFileError(f"{path.name} line {n}: not a number in {row!r}") from exc
        times.append(t)
        thrusts.append(f)
    return _finish(times, thrusts, path.name, name=path.stem)


def read_thrust_curve(path: str | Path) -> ThrustCurve:
    """Read a thrust curve by extension: ``.eng`` (RASP) or ``.csv``.

    Curves are kept per process by (path, modification time, size): a Monte Carlo campaign
    validates its vehicle file once per run, and re-reading the motor file was ~0.25 ms of each
    solid-motor run. The cached arrays are read-only, so no caller can alter another's curve.
    """
    suffix = Path(path).suffix.lower()
    if suffix not in (".eng", ".csv"):
        raise MotorFileError(f"unknown motor file type {suffix!r} (expected .eng or .csv)")
    try:
        st = Path(path).stat()
        key = (str(Path(path).resolve()), st.st_mtime_ns, st.st_size)
    except OSError:
        key = None  # the reader reports the missing file
    if key is not None and key in _CURVES:
        return _CURVES[key]
    curve = read_eng(path) if suffix == ".eng" else read_thrust_csv(path)
    curve.time_s.flags.writeable = False
    curve.thrust_n.flags.writeable = False
    if key is not None:
        if len(_CURVES) >= 64:
            _CURVES.clear()
        _CURVES[key] = curve
    return curve


_CURVES: dict[tuple[str, int, int], ThrustCurve] = {}
