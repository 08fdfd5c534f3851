"""Comparison of the computed coefficients with another code's: a RASAero II "Aero Plots" export.

RASAero II (Rogers & Cooper) implements the Rogers modified Barrowman method: the reference the
thesis (Rose 2021 §4.1) imported its coefficients from. Its export is a code's output, not a
measurement, so this is a cross-check of two implementations, the wind-tunnel comparison
(wind_tunnel.py) being the test against reality.

The export's linear (potential) normal-force slope is its ``CN Potential`` over α at the smallest
α > 0 it lists at that Mach number (2° here); ``CNalpha (0 to 4 deg) (per rad)`` is not used for
this, as above Mach 0.9 it holds RASAero's viscous lift too. It is compared with the model's
linear CNα, its ``CP`` at α = 0 [inches, converted] with the model's linear CP, and its
``CD Power-Off`` at α = 0 with the model's zero-lift drag at the export's own Reynolds number
(RASAero writes it on the body length; the model takes it per metre, Re/L with L the vehicle's
length), so skin friction is compared at the same Re. Mach numbers without both an
α = 0 and an α > 0 row are skipped.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..aero import coefficients
from ..aero.drag import drag_coefficient
from ..aero.rasaero import column_key, read_export
from ..vehicle import vehicle_from_dict

__all__ = ["CodePoint", "code_comparison_rows", "compare_rasaero", "read_reference"]

INCH = 0.0254
_COLUMNS = ("mach", "alpha", "cn potential", "cp", "cd power-off", "reynolds number")


@dataclass(frozen=True)
class CodePoint:
    """One Mach number: the model against the export. Slopes per radian on A_ref, CP in metres
    aft of the nose tip, drag on A_ref; errors as model/reference − 1 and CP in calibers."""

    mach: float
    cn_alpha_reference: float
    cn_alpha_model: float
    cp_reference_m: float
    cp_model_m: float
    cd_reference: float
    cd_model: float
    reynolds: float  # the export's, on the body length
    diameter_m: float

    @property
    def cn_alpha_error(self) -> float:
        return self.cn_alpha_model / self.cn_alpha_reference - 1.0

    @property
    def cp_error_calibers(self) -> float:
        return (self.cp_model_m - self.cp_reference_m) / self.diameter_m

    @property
    def cd_error(self) -> float:
        return self.cd_model / self.cd_reference - 1.0


@dataclass(frozen=True)
class _Reference:
    mach: float
    cn_alpha: float
    cp_m: float
    cd_power_off: float
    reynolds: float


def read_reference(path: str | Path) -> list[_Reference]:
    """The export's linear coefficients per Mach number (module docstring), in SI."""
    _, index, rows = read_export(path)
    cols = {name: index[column_key(name)] for name in _COLUMNS}
    by_mach: dict[float, dict[float, list[str]]] = {}
    for r in rows:
        by_mach.setdefault(float(r[cols["mach"]]), {})[abs(float(r[cols["alpha"]]))] = r
    out = []
    for mach, rows_at in sorted(by_mach.items()):
        lifting = sorted(a for a in rows_at if a > 0)
        if 0.0 not in rows_at or not lifting:
            continue
        zero, lift = rows_at[0.0], rows_at[lifting[0]]
        out.append(
            _Reference(
                mach=mach,
                cn_alpha=float(lift[cols["cn potential"]]) / math.radians(lifting[0]),
                cp_m=float(zero[cols["cp"]]) * INCH,
                cd_power_off=float(zero[cols["cd power-off"]]),
                reynolds=float(zero[cols["reynolds number"]]),
            )
        )
    return out


def compare_rasaero(
    vehicle_path: str | Path, rasaero_csv: str | Path, aerodynamics: dict | None = None
) -> list[CodePoint]:
    """Every Mach number of the export against the computed model of the vehicle file
    (``aerodynamics`` entries override its block, e.g. ``{"interference": "barrowman"}``)."""
    vehicle_path = Path(vehicle_path)
    raw = json.loads(vehicle_path.read_text())
    raw["aerodynamics"] = {"model": "computed", **(aerodynamics or {})}
    vehicle = vehicle_from_dict(raw, base_dir=str(vehicle_path.parent))
    out = []
    for ref in read_reference(rasaero_csv):
        c = coefficients(vehicle, ref.mach)
        out.append(
            CodePoint(
                mach=ref.mach,
                cn_alpha_reference=ref.cn_alpha,
                cn_alpha_model=c.cn_alpha,
                cp_reference_m=ref.cp_m,
                cp_model_m=c.cp_m,
                cd_reference=ref.cd_power_off,
                cd_model=float(
                    drag_coefficient(vehicle, ref.mach, ref.reynolds / vehicle.length_m)
                ),
                reynolds=ref.reynolds,
                diameter_m=vehicle.reference_diameter_m,
            )
        )
    return out


def code_comparison_rows(points: list[CodePoint]) -> list[str]:
    """A printable table and a one-line summary."""
    lines = ["Mach  CNa ref CNa model    err  CP ref m CP model dCP cal  CD ref CD model    err"]
    for p in points:
        lines.append(
            f"{p.mach:4.2f}  {p.cn_alpha_reference:7.2f} {p.cn_alpha_model:9.2f} "
            f"{p.cn_alpha_error:+6.1%}  {p.cp_reference_m:8.3f} {p.cp_model_m:8.3f}"
            f" {p.cp_error_calibers:+7.2f}  {p.cd_reference:6.3f} {p.cd_model:8.3f}"
            f" {p.cd_error:+6.1%}"
        )
    cn = np.array([p.cn_alpha_error for p in points])
    cp = np.array([p.cp_error_calibers for p in points])
    cd = np.array([p.cd_error for p in points])
    lines.append(
        f"CNa error: max |{np.max(np.abs(cn)):.1%}|; CP error: max |{np.max(np.abs(cp)):.2f}| cal;"
        f" CD error: max |{np.max(np.abs(cd)):.1%}|, mean {np.mean(cd):+.1%}"
    )
    return lines
