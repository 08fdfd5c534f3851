"""The flight environment: atmosphere + wind + optional perturbations (docs/architecture.md §3.1).

``Environment.table()`` tabulates everything the right-hand side needs once per flight on a
fixed altitude grid (metres above mean sea level), so the compiled step loop only interpolates:
columns temperature [K], ln pressure [ln Pa], ln density [ln kg/m³], speed of sound [m/s],
wind east/north/up [m/s]. Logarithms make linear interpolation of the near-exponential pressure
and density profiles accurate to < 1e-6 on the 20 m grid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .us1976 import tabulate_us1976
from .wind import WindProfile

# Grid: 20 m from -1 km to 120 km (where the flight spends its dense-air time), then 1 km to
# 1000 km. The flight core reads these numbers from the parameter vector.
H0 = -1000.0
DH1 = 20.0
H_SPLIT = 120_000.0
DH2 = 1000.0
H_TOP = 1_000_000.0
N1 = int(round((H_SPLIT - H0) / DH1)) + 1
N2 = int(round((H_TOP - H_SPLIT) / DH2))
# Density/pressure floor in log space above the table (vacuum to any practical purpose).
LOG_FLOOR = math.log(1e-300)

T_COL, LNP_COL, LNRHO_COL, A_COL, WE_COL, WN_COL, WU_COL = range(7)
N_COLS = 7


def altitude_grid() -> np.ndarray:
    """The table's altitudes [m above MSL]: N1 points at DH1 spacing, then N2 at DH2."""
    a = H0 + DH1 * np.arange(N1)
    b = H_SPLIT + DH2 * np.arange(1, N2 + 1)
    return np.concatenate([a, b])


_BASE_CACHE: dict[str, np.ndarray] = {}


def _standard_columns() -> np.ndarray:
    """US76 temperature, pressure, density, speed of sound on the grid (computed once)."""
    if "us76" not in _BASE_CACHE:
        h = altitude_grid()
        h_eval = np.maximum(h, -1000.0)
        _BASE_CACHE["us76"] = tabulate_us1976(h_eval)
    return _BASE_CACHE["us76"]


@dataclass(frozen=True)
class Perturbation:
    """Multiplicative perturbations versus altitude [m MSL]: density and temperature factors
    (1 = standard). Pressure follows from the ideal gas law, p = ρ R T."""

    altitude_m: np.ndarray
    density_factor: np.ndarray
    temperature_factor: np.ndarray


@dataclass(frozen=True)
class Environment:
    """Atmosphere (US Standard Atmosphere 1976) plus wind and optional perturbations.

    ``density_scale`` multiplies density everywhere (0 gives a vacuum, used by analytic tests).
    """

    wind: WindProfile | None = None
    perturbation: Perturbation | None = None
    density_scale: float = 1.0
    _table: list = field(default_factory=list, repr=False, compare=False)

    @classmethod
    def standard(cls, wind_speed_mps: float = 0.0, wind_from_deg: float = 0.0) -> Environment:
        """US76 with a constant wind of ``wind_speed_mps`` blowing from ``wind_from_deg``."""
        if not math.isfinite(wind_speed_mps) or wind_speed_mps < 0:
            raise ValueError(f"wind_speed_mps must be a finite value >= 0 (got {wind_speed_mps})")
        if wind_speed_mps == 0.0:
            return cls()
        return cls(wind=WindProfile.constant(wind_speed_mps, wind_from_deg))

    @classmethod
    def vacuum(cls) -> Environment:
        """No air at all: zero density (and so no aerodynamic force), for analytic checks."""
        return cls(density_scale=0.0)

    def table(self) -> np.ndarray:
        """The (N1+N2, 7) table the flight core interpolates (built once, then reused)."""
        if self._table:
            return self._table[0]
        base = _standard_columns()
        h = altitude_grid()
        tab = np.empty((h.size, N_COLS))
        temp = base[:, 0].copy()
        rho = base[:, 2].copy()
        if self.perturbation is not None:
            p = self.perturbation
            fr = np.interp(h, p.altitude_m, p.density_factor)
            ft = np.interp(h, p.altitude_m, p.temperature_factor)
            rho *= fr
            temp *= ft
        pres = base[:, 1] * (rho / base[:, 2]) * (temp / base[:, 0])
        rho = rho * self.density_scale
        tab[:, T_COL] = temp
        with np.errstate(divide="ignore"):
            tab[:, LNP_COL] = np.where(pres > 0, np.log(np.maximum(pres, 1e-300)), LOG_FLOOR)
            tab[:, LNRHO_COL] = np.where(rho > 0, np.log(np.maximum(rho, 1e-300)), LOG_FLOOR)
        # Speed of sound scales with √T at fixed composition.
        tab[:, A_COL] = base[:, 3] * np.sqrt(temp / base[:, 0])
        if self.wind is not None:
            tab[:, WE_COL : WU_COL + 1] = self.wind.at(h)
        else:
            tab[:, WE_COL : WU_COL + 1] = 0.0
        if self.density_scale == 0.0:
            tab[:, LNRHO_COL] = LOG_FLOOR
        self._table.append(tab)
        return tab
