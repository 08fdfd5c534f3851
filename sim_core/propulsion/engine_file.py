"""Vehicle-file schema of a pressure-fed liquid engine (the ``engine`` block).

A pressurant tank (helium or nitrogen) feeds a regulator at a set pressure; one sonic venturi per
propellant tank meters the gas into that tank's ullage; each propellant flows through its line
(pipe, bends, valves, injector) into the chamber; a conical nozzle expands the gas. Stations are
metres aft of the nose tip (unit suffixes accepted, SI inside). Field names follow the paths the
Table 3.8 dispersions use (``engine.regulator.pressure``, ``engine.oxidizer.tank_pressure``, …).
Every number is finite and within a physical range (:mod:`sim_core.limits`; pressures up to 1 GPa,
lengths up to 1 km, temperatures up to 10 000 K…), as in the rest of the vehicle file.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from .. import limits as lim
from ..units import si_field

PosLength = Annotated[float, si_field("length"), Field(gt=0, le=lim.MAX_LENGTH_M)]
NonNegLength = Annotated[float, si_field("length"), Field(ge=0, le=lim.MAX_LENGTH_M)]
Pressure = Annotated[float, si_field("pressure"), Field(gt=0, le=lim.MAX_PRESSURE_PA)]
Mass = Annotated[float, si_field("mass"), Field(ge=0, le=lim.MAX_MASS_KG)]
Volume = Annotated[float, si_field("volume"), Field(gt=0, le=lim.MAX_VOLUME_M3)]
Density = Annotated[float, si_field("density"), Field(gt=0, le=lim.MAX_DENSITY_KGM3)]
Temperature = Annotated[float, si_field("temperature"), Field(gt=0, le=lim.MAX_TEMPERATURE_K)]
Time = Annotated[float, si_field("time"), Field(ge=0, le=lim.MAX_TIME_S)]
Area = Annotated[float, si_field("area"), Field(gt=0, le=lim.MAX_AREA_M2)]
MassFlow = Annotated[float, si_field("mass_flow"), Field(gt=0, le=lim.MAX_MASS_FLOW_KGS)]
# Loss coefficients and valve flow coefficients: dimensionless, large but finite.
Coefficient = Annotated[float, Field(ge=0, le=1e4)]

# Pressurant gases: specific gas constant R [J/(kg·K)] and ratio of specific heats γ.
GASES: dict[str, tuple[float, float]] = {
    "helium": (2077.1, 1.667),
    "nitrogen": (296.80, 1.400),
    "air": (287.05, 1.400),
}


class _Model(BaseModel):
    # NaN and ±Infinity are refused in every float field (as in sim_core.vehicle).
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class Line(_Model):
    """Feed line from tank to chamber (thesis Eq. 3.48–3.54). The injector is given by its
    total C_d·A, or by a measured pressure drop at a reference flow and density."""

    pipe_diameter: PosLength
    pipe_length: NonNegLength = 1.0
    roughness: NonNegLength = 1.5e-6
    bends: Annotated[int, Field(ge=0, le=1000)] = 0
    k_bend: Coefficient = 0.3
    k_fittings: Coefficient = 0.0
    valve_cv: list[Annotated[float, Field(gt=0, le=1e4)]] = Field(default=[], max_length=100)
    injector_cda: Area | None = None
    injector_dp_ref: Pressure | None = None
    injector_mdot_ref: MassFlow | None = None
    injector_rho_ref: Density | None = None

    @model_validator(mode="after")
    def _one_injector_model(self) -> Line:
        ref = (self.injector_dp_ref, self.injector_mdot_ref, self.injector_rho_ref)
        has_ref = all(v is not None for v in ref)
        if any(v is not None for v in ref) and not has_ref:
            raise ValueError(
                "a measured injector needs injector_dp_ref, injector_mdot_ref and "
                "injector_rho_ref together"
            )
        if (self.injector_cda is None) == (not has_ref):
            raise ValueError(
                "give exactly one injector model: injector_cda, or the measured "
                "injector_dp_ref/injector_mdot_ref/injector_rho_ref"
            )
        return self


class Tank(_Model):
    """Cylindrical tank with hemispherical end caps: inner diameter, length of the cylindrical
    part, and the station of its fore dome's tip."""

    inner_diameter: PosLength
    cylinder_length: NonNegLength
    fore_station: NonNegLength


class Propellant(_Model):
    """One propellant: liquid properties, tank, initial ullage state, venturi and line.
    ``fill_fraction`` of the tank volume is liquid at ignition (5 % ullage by default)."""

    density: Density
    viscosity: Annotated[float, Field(gt=0, le=1e3)] = 1e-3  # Pa·s (honey ~10)
    tank: Tank
    fill_fraction: Annotated[float, Field(gt=0, lt=1)] = 0.95
    tank_pressure: Pressure
    ullage_temperature: Temperature | None = None  # default: the pressurant's temperature
    venturi_throat_diameter: PosLength
    venturi_cd: Annotated[float, Field(gt=0, le=1)] = 0.98
    line: Line


class PressurantTank(_Model):
    """Pressurant bottle: gas, internal volume, station of its centre, initial state."""

    gas: Literal["helium", "nitrogen", "air"] = "helium"
    volume: Volume
    station: NonNegLength
    pressure: Pressure
    temperature: Temperature = 293.15


class Regulator(_Model):
    """Pressure regulator: outlet set pressure (it passes the bottle pressure once the bottle
    falls below it — blowdown)."""

    pressure: Pressure


class Nozzle(_Model):
    """Conical nozzle: throat and exit diameters, divergence half-angle (Eq. 3.46), and the
    kinetic efficiency η_k of Eq. 3.47."""

    throat_diameter: PosLength
    exit_diameter: PosLength
    half_angle_deg: Annotated[float, Field(ge=0, lt=45)] = 15.0
    efficiency: Annotated[float, Field(gt=0, le=1)] = 0.97

    @model_validator(mode="after")
    def _expands(self) -> Nozzle:
        if self.exit_diameter <= self.throat_diameter:
            raise ValueError(
                f"exit_diameter ({self.exit_diameter:.4g} m) must be larger than "
                f"throat_diameter ({self.throat_diameter:.4g} m)"
            )
        return self


class Propellants(_Model):
    """Propellant names as CEA knows them (e.g. LOX / RP-1, LOX / Ethanol, N2O / IPA)."""

    oxidizer: str
    fuel: str


class LiquidEngine(_Model):
    """Pressure-fed liquid engine. ``position``: nozzle exit station; ``dry_mass``/``cg``: engine,
    valves and plumbing (tank walls belong to the airframe components). ``startup_time``: main
    valves open linearly over this time (0: instantaneous, as the thesis assumed)."""

    type: Literal["liquid"] = "liquid"
    propellants: Propellants
    position: PosLength
    dry_mass: Mass = 0.0
    cg: NonNegLength | None = None
    nozzle: Nozzle
    oxidizer: Propellant
    fuel: Propellant
    pressurant: PressurantTank
    regulator: Regulator
    startup_time: Time = 0.0
