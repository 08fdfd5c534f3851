"""Normal force at large incidence against wind-tunnel measurement: the Arcas Robin bodies.

The data (``data_path("wind_tunnel/arcas_robin_high_alpha.json")``): NASA TN D-4014's fins-off
normal force of the short and long Arcas Robin bodies at 6–21° incidence, Mach 1.5–4.63. Where
the linear comparisons (wind_tunnel.py) fit slopes over ±4°, here the model's C_N(α) itself is
compared point by point: the linear shock-expansion normal force plus the body's viscous
cross-flow lift (crossflow.py, Jorgensen's η·C_dn(M sin α)·(A_plan/A_ref)·sin²α), most of the
normal force above about 10°.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..aero import coefficients
from .wind_tunnel import _vehicle

__all__ = ["HighAlphaPoint", "compare_high_alpha", "high_alpha_rows"]


@dataclass(frozen=True)
class HighAlphaPoint:
    """One body (``short``/``long``, fins off) at one Mach number and incidence: the measured and
    the model's normal-force coefficient [-, on the body cross-section]."""

    configuration: str
    mach: float
    alpha_deg: float
    cn_measured: float
    cn_model: float

    @property
    def error(self) -> float:
        """Model over measurement, minus 1 [-]."""
        return self.cn_model / self.cn_measured - 1.0


def compare_high_alpha(
    data_path: str | Path, aerodynamics: dict | None = None
) -> list[HighAlphaPoint]:
    """Every measured point against the model's C_N at the same Mach number and incidence;
    ``aerodynamics`` entries override the vehicle files' aerodynamics block (for example
    ``{"crossflow_k": 1.1}`` for Galejs's fixed factor)."""
    path = Path(data_path)
    data = json.loads(path.read_text())
    out = []
    for name, conf in data["configurations"].items():
        body = _vehicle(path, conf, aerodynamics, fins=False)
        for mach, rows in conf["cn_fins_off"].items():
            coeff = coefficients(body, float(mach))
            for alpha, cn in rows:
                model, _ = coeff.normal_force(math.radians(alpha))
                out.append(HighAlphaPoint(name, float(mach), float(alpha), float(cn), model))
    return out


def high_alpha_rows(points: list[HighAlphaPoint]) -> list[str]:
    """Printable table of :func:`compare_high_alpha`: per body and Mach number the error at each
    measured incidence, then the error range per incidence band (< 10°, 10–15°, > 15°)."""
    rows = [f"{'config':<6} {'Mach':>5}  C_N error at α [deg]"]
    keys = sorted({(p.configuration, p.mach) for p in points}, key=lambda k: (k[0] != "short", k))
    for config, mach in keys:
        sel = [p for p in points if (p.configuration, p.mach) == (config, mach)]
        cells = "  ".join(f"{p.alpha_deg:4.1f}: {p.error:+5.0%}" for p in sel)
        rows.append(f"{config:<6} {mach:5.2f}  {cells}")
    for label, lo, hi in (("α < 10°", 0.0, 10.0), ("α 10-15°", 10.0, 15.0), ("α > 15°", 15.0, 90)):
        e = np.array([p.error for p in points if lo <= p.alpha_deg < hi])
        rows.append(f"{label:<9} {e.min():+6.1%} … {e.max():+6.1%}, mean {e.mean():+6.1%}")
    return rows
