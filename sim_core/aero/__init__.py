"""Aerodynamic coefficients of a vehicle from Mach 0 to 6: subsonic normal force and centre of
pressure (barrowman.py), supersonic panel methods (supersonic/), the transonic bridge and the
full-range assembly (transonic.py), zero-lift drag (drag.py), fin–body interference
(interference.py), geometry (geometry.py), imported tables (tables.py, rasaero.py).

:func:`coefficients` gathers everything at one flight condition.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from ..atmosphere.us1976 import us1976
from .crossflow import body_crossflow, ratio_at
from .drag import drag_coefficient
from .transonic import normal_force_parts

if TYPE_CHECKING:  # pragma: no cover
    from ..vehicle.schema import Vehicle

__all__ = ["AeroCoefficients", "coefficients", "reynolds_per_metre"]

# Sea-level standard day (US76): density [kg/m³], dynamic viscosity [Pa·s], speed of sound [m/s].
SEA_LEVEL_DENSITY = 1.225
SEA_LEVEL_VISCOSITY = 1.789e-5
SEA_LEVEL_SPEED_OF_SOUND = 340.29


@dataclass(frozen=True)
class AeroCoefficients:
    """Coefficients at one Mach number, all on A_ref = π d_ref²/4 (moments also on d_ref).

    - ``cn_alpha`` [1/rad], ``cp_m`` [m aft of the nose tip]: linear normal force (Barrowman);
    - ``cd_power_off``, ``cd_power_on`` [-]: zero-lift drag coasting / with the motor firing;
    - ``cl_delta`` [per radian of fin cant], ``cl_cant`` [-] (= Σ C_lδ·δ at the file's cant),
      ``clp`` [per unit p·d_ref/(2V), negative]: roll forcing and damping;
    - ``damping_cn_alpha`` [1/rad] and ``damping_x_m`` [m]: per-component slopes and stations
      (x_i = Σ∫x dCNα / CNα_i of the component's own lift);
    - ``moment_sums`` = (Σ CNα_i, Σ CNα_i x_i, Σ CNα_i x_i²) [1/rad, m/rad, m²/rad] of the
      distributed lift, from which :meth:`pitch_damping_sum` forms Σ CNα_i·(x_i − x_cg)² as the
      flight core does;
    - ``cn_crossflow`` [-] and ``crossflow_x_m`` [m]: the viscous body lift
      C_N,cf = cn_crossflow·r(M_n)·sin²α and where it acts (crossflow.py), r the tabulated
      ``crossflow_ratio`` at the cross-flow Mach number M_n = M·|sin α| (1 at M_n = 0);
      :meth:`normal_force` adds it to the linear term at a finite incidence.
    The raw computed values: ``cd_scale``/``cna_scale`` and imported tables are not applied.
    """

    mach: float
    reynolds_per_m: float
    reference_diameter_m: float
    reference_area_m2: float
    cn_alpha: float
    cp_m: float
    cd_power_off: float
    cd_power_on: float
    cl_delta: float
    cl_cant: float
    clp: float
    damping_cn_alpha: tuple[float, ...]
    damping_x_m: tuple[float, ...]
    moment_sums: tuple[float, float, float] | None = None
    cn_crossflow: float = 0.0
    crossflow_x_m: float = 0.0
    crossflow_ratio: tuple[float, ...] = (1.0,)

    def normal_force(self, alpha_rad: float) -> tuple[float, float]:
        """(C_N, x_CP [m aft of the nose tip]) at incidence α [rad], as the flight core forms
        them: CNα·sin α at ``cp_m`` plus the cross-flow term cn_crossflow·r(M_n)·sin α·|sin α|
        at ``crossflow_x_m``. At α = 0 the CP is the linear ``cp_m``."""
        s = math.sin(alpha_rad)
        ratio = float(ratio_at(self.crossflow_ratio, self.mach * s))
        lin, cf = self.cn_alpha * s, self.cn_crossflow * ratio * s * abs(s)
        cn = lin + cf
        if abs(cn) < 1e-300:
            return 0.0, self.cp_m
        return cn, (lin * self.cp_m + cf * self.crossflow_x_m) / cn

    def pitch_damping_sum(self, x_cg_m: float) -> float:
        """Σ CNα_i·(x_i − x_cg)² [m²/rad] about a CG at ``x_cg_m`` [m aft of the nose tip]."""
        if self.moment_sums is not None:
            s0, s1, s2 = self.moment_sums
            return s2 - 2.0 * x_cg_m * s1 + x_cg_m * x_cg_m * s0
        return sum(
            c * (x - x_cg_m) ** 2
            for c, x in zip(self.damping_cn_alpha, self.damping_x_m, strict=True)
        )


def reynolds_per_metre(mach: float, altitude_m: float | None = None) -> float:
    """Free-stream Reynolds number per metre ρ·M·a/μ [1/m]: sea-level standard values when
    ``altitude_m`` is None, else the US 1976 atmosphere with Sutherland's viscosity law
    μ = 1.458·10⁻⁶·T^1.5/(T + 110.4)."""
    if altitude_m is None:
        return SEA_LEVEL_DENSITY * SEA_LEVEL_SPEED_OF_SOUND * mach / SEA_LEVEL_VISCOSITY
    atm = us1976(altitude_m)
    t = float(atm.temperature_k)
    mu = 1.458e-6 * t**1.5 / (t + 110.4)
    return float(atm.density_kgm3) * float(atm.speed_of_sound_mps) * mach / mu


def coefficients(
    vehicle: Vehicle,
    mach: float,
    alpha_rad: float = 0.0,
    *,
    altitude_m: float | None = None,
    reynolds_per_m: float | None = None,
    nozzle_exit_d: float = 0.0,
) -> AeroCoefficients:
    """All coefficients of ``vehicle`` at Mach ``mach`` (0 to 6; see :class:`AeroCoefficients`).

    Reynolds number: ``reynolds_per_m`` if given, else at ``altitude_m`` (US 1976), else at
    sea-level standard conditions for this Mach. ``nozzle_exit_d`` [m] is the firing nozzle's
    exit diameter for the power-on base drag (0: power-on equals power-off). The slopes are
    the linear (small-incidence) ones at any ``alpha_rad``; the non-linear body lift is the
    separate cross-flow term (``cn_crossflow``; :meth:`AeroCoefficients.normal_force` at α).
    """
    del alpha_rad  # the slopes are linear; incidence enters through normal_force(α)
    m = abs(float(mach))
    re = reynolds_per_m if reynolds_per_m is not None else reynolds_per_metre(m, altitude_m)
    parts = normal_force_parts(vehicle, m)
    cn_i = parts.cn_alpha[:, 0]
    cnx_i = parts.cn_x[:, 0]
    cn = float(cn_i.sum())
    cp = float(cnx_i.sum()) / cn if abs(cn) > 1e-12 else math.nan
    mid = [0.5 * (a + b) for a, b in vehicle.stations()]  # where a component without lift sits
    x_i = [
        float(cx / c) if abs(c) > 1e-12 else float(xm)
        for c, cx, xm in zip(cn_i, cnx_i, mid, strict=True)
    ]
    d = vehicle.reference_diameter_m
    cross = body_crossflow(vehicle)
    return AeroCoefficients(
        mach=float(mach),
        reynolds_per_m=float(re),
        reference_diameter_m=d,
        reference_area_m2=math.pi * d * d / 4.0,
        cn_alpha=cn,
        cp_m=cp,
        cd_power_off=float(drag_coefficient(vehicle, m, re, power_on=False)),
        cd_power_on=float(drag_coefficient(vehicle, m, re, True, nozzle_exit_d)),
        cl_delta=float(parts.cl_delta[0]),
        cl_cant=float(parts.cl_cant[0]),
        clp=float(parts.clp[0]),
        damping_cn_alpha=tuple(float(c) for c in cn_i),
        damping_x_m=tuple(x_i),
        moment_sums=(cn, float(cnx_i.sum()), float(parts.cn_xx[:, 0].sum())),
        cn_crossflow=cross.k,
        crossflow_x_m=cross.x_m,
        crossflow_ratio=cross.ratio,
    )
