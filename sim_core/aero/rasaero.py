"""RASAero II "Aero Plots" CSV export: read (and write, for round trips and tests).

The export has one row per Mach number × angle of attack, with the header
(docs/references.md §1.6)

``Mach,Alpha,CD,CD Power-Off,CD Power-On,CA Power-Off,CA Power-On,CL,CN,CN Potential,
CN Viscous,CNalpha (0 to 4 deg) (per rad),CP,CP (0 to 4 deg),Reynolds Number``

α in degrees, CP in inches from the nose tip, coefficients on the maximum body cross-section
(Karman's A_ref). Headers are matched case- and whitespace-insensitively. The bare ``CD`` column
repeats the α = 0 value whatever the motor does, so drag is read from the power-off and power-on
columns; the normal-force slope from ``CNalpha (0 to 4 deg) (per rad)`` and the centre of
pressure from ``CP (0 to 4 deg)`` (falling back to ``CP``), each at the row of smallest |α| for
every Mach number.
"""

from __future__ import annotations

import csv
import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from .. import files

__all__ = [
    "HEADER",
    "RasaeroTable",
    "column_key",
    "read_export",
    "read_rasaero_csv",
    "write_rasaero_csv",
]

HEADER = (
    "Mach",
    "Alpha",
    "CD",
    "CD Power-Off",
    "CD Power-On",
    "CA Power-Off",
    "CA Power-On",
    "CL",
    "CN",
    "CN Potential",
    "CN Viscous",
    "CNalpha (0 to 4 deg) (per rad)",
    "CP",
    "CP (0 to 4 deg)",
    "Reynolds Number",
)
INCH = 0.0254


def column_key(name: str) -> str:
    """A header name as matched: case- and whitespace-insensitive."""
    return re.sub(r"\s+", "", name).lower()


@dataclass(frozen=True)
class RasaeroTable:
    """Coefficients vs Mach at zero incidence, SI: ``cn_alpha`` [1/rad on A_ref], ``cp_m``
    [m aft of the nose tip], ``cd_power_off`` and ``cd_power_on`` [-] (NaN where absent)."""

    mach: NDArray[np.float64]
    cn_alpha: NDArray[np.float64]
    cp_m: NDArray[np.float64]
    cd_power_off: NDArray[np.float64]
    cd_power_on: NDArray[np.float64]

    def at(self, name: str, mach: NDArray[np.float64]) -> NDArray[np.float64]:
        """Column ``name`` linearly interpolated at ``mach`` (held beyond the table's ends)."""
        return np.interp(np.asarray(mach, dtype=float), self.mach, getattr(self, name))


def read_export(path: str | Path) -> tuple[list[str], dict[str, int], list[list[str]]]:
    """(header, column index by :func:`column_key`, data rows) of an Aero Plots CSV, blank rows
    dropped; ``ValueError`` when it cannot be read or holds no data row."""

    path = Path(path)
    text = files.read_text_bounded(
        path, files.TABLE_FILE_MAX_BYTES, "RASAero table", encoding="utf-8-sig"
    )
    rows = [r for r in csv.reader(text.splitlines()) if r and "".join(r).strip()]
    if len(rows) < 2:
        raise ValueError(f"{path.name}: a RASAero table needs a header and at least one row")
    return rows[0], {column_key(name): i for i, name in enumerate(rows[0])}, rows[1:]


def read_rasaero_csv(path: str | Path) -> RasaeroTable:
    """Read a RASAero II Aero Plots CSV (module docstring). Raises ``ValueError`` naming the
    file, line and column for missing columns and non-numeric or non-finite values."""
    path = Path(path)
    header, cols, data = read_export(path)

    def col(*names: str, required: bool = True) -> int | None:
        for n in names:
            if column_key(n) in cols:
                return cols[column_key(n)]
        if required:
            raise ValueError(f"{path.name}: missing column {names[0]!r} (header: {header})")
        return None

    i_m, i_a = col("Mach"), col("Alpha")
    i_off, i_on = col("CD Power-Off"), col("CD Power-On", required=False)
    i_cn = col("CNalpha (0 to 4 deg) (per rad)")
    i_cp = col("CP (0 to 4 deg)", "CP")
    best: dict[float, tuple[float, list[float]]] = {}
    for n, row in enumerate(data, start=2):
        vals = []
        for name, i in (("Mach", i_m), ("Alpha", i_a), ("CD Power-Off", i_off), ("CN", i_cn)):
            vals.append(_number(row, i, path.name, n, name))
        vals.append(_number(row, i_cp, path.name, n, "CP"))
        vals.append(
            _number(row, i_on, path.name, n, "CD Power-On") if i_on is not None else math.nan
        )
        mach, alpha = vals[0], abs(vals[1])
        if mach < 0:
            raise ValueError(f"{path.name} line {n}: Mach must be >= 0 (got {mach})")
        if mach not in best or alpha < best[mach][0]:
            best[mach] = (alpha, vals)
    machs = np.array(sorted(best))
    data = np.array([best[m][1] for m in machs])
    if machs.size < 2:
        raise ValueError(f"{path.name}: a RASAero table needs at least two Mach numbers")
    return RasaeroTable(machs, data[:, 3], data[:, 4] * INCH, data[:, 2], data[:, 5])


def _number(row: list[str], i: int | None, name: str, line: int, column: str) -> float:
    try:
        v = float(row[i])  # type: ignore[index]
    except (IndexError, TypeError, ValueError):
        got = row[i] if i is not None and i < len(row) else "nothing"
        raise ValueError(
            f"{name} line {line}: column {column!r}: expected a number, got {got!r}"
        ) from None
    if not math.isfinite(v):
        raise ValueError(f"{name} line {line}: column {column!r} must be finite (got {v})")
    return v


def write_rasaero_csv(
    path: str | Path,
    mach: NDArray[np.float64],
    cn_alpha: NDArray[np.float64],
    cp_m: NDArray[np.float64],
    cd_power_off: NDArray[np.float64],
    cd_power_on: NDArray[np.float64],
    alphas_deg: tuple[float, ...] = (0.0, 2.0, 4.0),
    reynolds: NDArray[np.float64] | None = None,
) -> None:
    """Write coefficients in the Aero Plots layout (CP in inches; at α ≠ 0 the linear-range CN
    = CNα·α and the drag columns grow by CN·sin α, the way RASAero rows do; the bare CD repeats
    the α = 0 power-off value)."""
    mach = np.asarray(mach, dtype=float)
    rey = np.zeros_like(mach) if reynolds is None else np.asarray(reynolds, dtype=float)
    with Path(path).open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(HEADER)
        for i, m in enumerate(mach):
            for a in alphas_deg:
                ar = math.radians(a)
                cn = cn_alpha[i] * ar
                off, on = cd_power_off[i] + cn * math.sin(ar), cd_power_on[i] + cn * math.sin(ar)
                cp_in = cp_m[i] / INCH
                w.writerow(
                    [
                        f"{m:.2f}", f"{a:g}", f"{cd_power_off[i]:.5f}", f"{off:.5f}", f"{on:.5f}",
                        f"{off:.5f}", f"{on:.5f}", f"{cn * math.cos(ar):.5f}", f"{cn:.5f}",
                        f"{cn:.5f}", "0", f"{cn_alpha[i]:.5f}", f"{cp_in:.4f}", f"{cp_in:.4f}",
                        f"{rey[i]:.4g}",
                    ]
                )  # fmt: skip
