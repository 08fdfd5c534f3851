"""Zero-lift drag against wind-tunnel measurement: the Arcas Robin models' forebody axial force.

The data (``data_path("wind_tunnel/arcas_robin_drag.json")``): NASA TN D-4013 (Mach 0.6–1.2) and
TN D-4014 (Mach 1.5–4.63), both half-scale Arcas Robin bodies (short and long), fins on and off,
at α = 0 and the tunnels' 9.84·10⁶ per metre with transition fixed by grit. The reports give the
*forebody* axial force — the base's share removed (TN D-4013's C_A,corr; TN D-4014's C_A less
the balance-chamber term) — so the model is compared without its base term: C_D,forebody =
C_D0 − C_D,base from :func:`drag.drag_breakdown` at the tunnel's Reynolds number, each
configuration's vehicle file as it is (its aerodynamics block gives the polished model's
surface roughness and the tripped boundary layer of the grit strips), and the fins-off rows with
the fin sets removed. The fins' own drag is the difference of the two
(:func:`fin_drag_increments`).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..aero.drag import drag_breakdown
from .wind_tunnel import _vehicle

__all__ = [
    "ForebodyDragPoint",
    "compare_forebody_drag",
    "fin_drag_increments",
    "forebody_drag_curve",
    "forebody_drag_rows",
]


@dataclass(frozen=True)
class ForebodyDragPoint:
    """One configuration (``short``/``long``, fins on or off) at one Mach number: the measured
    forebody axial force and its reading uncertainty, and the model's forebody drag with its
    terms [-, on the body cross-section]."""

    configuration: str
    mach: float
    fins: bool
    measured: float
    uncertainty: float
    model: float
    terms: dict[str, float]

    @property
    def error(self) -> float:
        """Model over measurement, minus 1 [-]."""
        return self.model / self.measured - 1.0


def compare_forebody_drag(
    data_path: str | Path, aerodynamics: dict | None = None
) -> list[ForebodyDragPoint]:
    """Every row of the forebody-drag data set against the model (module docstring);
    ``aerodynamics`` entries override the vehicle files' aerodynamics block."""
    path = Path(data_path)
    data = json.loads(path.read_text())
    re = float(data["reynolds_per_m"])
    out = []
    for name, conf in data["configurations"].items():
        vehicles = {
            True: _vehicle(path, conf, aerodynamics, fins=True),
            False: _vehicle(path, conf, aerodynamics, fins=False),
        }
        for mach, fins, c_a, unc, _figure in conf["rows"]:
            on = fins == "on"
            b = drag_breakdown(vehicles[on], float(mach), re)
            terms = {k: float(v) for k, v in b.items() if k not in ("total", "base")}
            out.append(
                ForebodyDragPoint(
                    configuration=name,
                    mach=float(mach),
                    fins=on,
                    measured=float(c_a),
                    uncertainty=float(unc),
                    model=float(b["total"] - b["base"]),
                    terms=terms,
                )
            )
    return out


def forebody_drag_curve(
    data_path: str | Path,
    configuration: str,
    fins: bool,
    mach: np.ndarray,
    aerodynamics: dict | None = None,
) -> np.ndarray:
    """The model's forebody drag [-] of one configuration on a Mach grid (for plots between the
    tunnel's Mach numbers), as :func:`compare_forebody_drag` computes it."""
    path = Path(data_path)
    data = json.loads(path.read_text())
    vehicle = _vehicle(path, data["configurations"][configuration], aerodynamics, fins=fins)
    b = drag_breakdown(vehicle, np.asarray(mach, dtype=float), float(data["reynolds_per_m"]))
    return np.asarray(b["total"] - b["base"])


def fin_drag_increments(
    points: list[ForebodyDragPoint],
) -> list[tuple[str, float, float, float]]:
    """Per configuration and Mach number with both rows: (configuration, Mach, measured, model)
    fin drag increment, fins on minus fins off [-, on the body cross-section]."""
    by = {(p.configuration, p.mach, p.fins): p for p in points}
    return [
        (c, m, p.measured - by[(c, m, False)].measured, p.model - by[(c, m, False)].model)
        for (c, m, fins), p in by.items()
        if fins and (c, m, False) in by
    ]


def forebody_drag_rows(points: list[ForebodyDragPoint]) -> list[str]:
    """Printable table of :func:`compare_forebody_drag`: per point the measurement, the model,
    the error and the model's friction / nose / transitions / fin-pressure split; then the error
    range per configuration and Mach band (M ≤ 0.9, 0.95–1.2, ≥ 1.5)."""
    rows = [
        f"{'config':<6} {'fins':<4} {'Mach':>5} {'meas':>6} {'model':>6} {'err':>7}"
        f" {'friction':>8} {'nose':>6} {'transit':>7} {'fin p':>6}"
    ]
    for p in points:
        t = p.terms
        fin_p = t["fin_leading_edge"] + t["fin_trailing_edge"] + t["fin_wave"]
        rows.append(
            f"{p.configuration:<6} {'on' if p.fins else 'off':<4} {p.mach:5.2f} {p.measured:6.3f}"
            f" {p.model:6.3f} {p.error:+7.1%} {t['friction_body'] + t['friction_fins']:8.3f}"
            f" {t['nose_pressure'] + t['nose_tip']:6.3f} {t['transitions']:7.3f} {fin_p:6.3f}"
        )
    bands = (("M <= 0.9", 0.0, 0.9), ("M 0.95-1.2", 0.95, 1.2), ("M >= 1.5", 1.5, 9.0))
    for fins in (True, False):
        for label, lo, hi in bands:
            e = np.array([p.error for p in points if p.fins == fins and lo <= p.mach <= hi])
            rows.append(
                f"fins {'on ' if fins else 'off'} {label:<11} {e.min():+7.1%} … {e.max():+6.1%}"
                f" (n = {e.size})"
            )
    inc = fin_drag_increments(points)
    rows.append("fin drag increment (on - off), measured / model:")
    for config in dict.fromkeys(c for c, *_ in inc):
        cells = "  ".join(f"{m:g}: {a:.3f}/{b:.3f}" for c, m, a, b in inc if c == config)
        rows.append(f"  {config:<6} {cells}")
    return rows
