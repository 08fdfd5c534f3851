"""Vehicle file schema (pydantic), loading and validation.

A vehicle file is JSON. Components are listed from the nose; nose, body tubes and transitions
stack end to end, fin sets attach at a station (root leading edge, metres aft of the nose tip;
default: trailing edge flush with the aft end). Lengths, masses, pressures and forces may carry
a unit suffix (``"12 in"``, ``"350 psi"``, ``"1500 lbf"``); bare numbers are SI. Angles are in
degrees in fields whose name ends in ``_deg``.

Bad input raises :class:`VehicleError`, whose message names every offending field with its
value (``components[3].span: must be > 0 (got -0.1)``). Every number must be finite (NaN and
±Infinity are refused, also as unit strings such as ``"1e309 m"``) and within a physical range
(:mod:`sim_core.limits`: masses up to 1e6 kg, vehicle lengths up to 1 km, pressures up to 1 GPa,
parachute drag areas up to 1e4 m² and inflation lags up to 60 s…): out-of-range values are
typing slips or probes, and flown they would give verdicts that mean nothing.

With ``confine_files`` (the service) the files a vehicle names (motor curve, drag and RASAero
tables) must be files inside its own folder, so a stored or dispersed vehicle cannot make a
worker read anything else on its machine.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    model_validator,
)

from . import limits as lim
from .files import VEHICLE_FILE_MAX_BYTES, FileReadError, confined_file, read_text_bounded
from .propulsion.engine_file import LiquidEngine
from .propulsion.motor import MotorFileError, ThrustCurve, read_thrust_curve
from .units import si_field


class VehicleError(ValueError):
    """Invalid vehicle input. ``errors`` lists ``(field_path, message)`` pairs."""

    def __init__(self, errors: list[tuple[str, str]], source: str | None = None):
        self.errors = errors
        self.source = source
        head = f"invalid vehicle file {source}" if source else "invalid vehicle"
        lines = "\n".join(f"  {path}: {msg}" for path, msg in errors)
        super().__init__(f"{head}:\n{lines}")


# Vehicle dimensions and stations are bounded by MAX_LENGTH_M; distances on the ground and
# altitudes (landing zone, deployment altitude, apogee limit) by MAX_DISTANCE_M.
Length = Annotated[float, si_field("length"), Field(ge=-lim.MAX_LENGTH_M, le=lim.MAX_LENGTH_M)]
PosLength = Annotated[float, si_field("length"), Field(gt=0, le=lim.MAX_LENGTH_M)]
NonNegLength = Annotated[float, si_field("length"), Field(ge=0, le=lim.MAX_LENGTH_M)]
Distance = Annotated[
    float, si_field("length"), Field(ge=-lim.MAX_DISTANCE_M, le=lim.MAX_DISTANCE_M)
]
PosDistance = Annotated[float, si_field("length"), Field(gt=0, le=lim.MAX_DISTANCE_M)]
Mass = Annotated[float, si_field("mass"), Field(ge=0, le=lim.MAX_MASS_KG)]
PosMass = Annotated[float, si_field("mass"), Field(gt=0, le=lim.MAX_MASS_KG)]
Area = Annotated[float, si_field("area"), Field(gt=0, le=lim.MAX_AREA_M2)]
Inertia = Annotated[float, si_field("inertia"), Field(gt=0, le=lim.MAX_INERTIA_KGM2)]
Scale = Annotated[float, Field(gt=0, le=lim.MAX_SCALE)]
Pressure = Annotated[float, si_field("pressure"), Field(gt=0, le=lim.MAX_PRESSURE_PA)]
StabilityMargin = Annotated[  # calibers
    float, Field(ge=-lim.MAX_STABILITY_CAL, le=lim.MAX_STABILITY_CAL)
]
Reliability = Annotated[float, Field(ge=lim.RELIABILITY_RANGE[0], le=lim.RELIABILITY_RANGE[1])]
ConsumerRisk = Annotated[float, Field(ge=lim.CONSUMER_RISK_RANGE[0], le=lim.CONSUMER_RISK_RANGE[1])]


class _Model(BaseModel):
    # allow_inf_nan=False: NaN and ±Infinity (JSON ``NaN``/``Infinity``/``1e309``) are refused in
    # every float field, also after a unit string's conversion.
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


# --- components -------------------------------------------------------------------------------


class Nose(_Model):
    """Nose cone. ``shape``: conical, ogive (tangent), von_karman (LD-Haack), haack (with
    ``haack_c``), power (``power`` exponent), elliptical, or custom (``profile`` of (x, r) points
    from the tip, metres or unit strings)."""

    type: Literal["nose"]
    name: str = "nose"
    shape: Literal["conical", "ogive", "von_karman", "haack", "power", "elliptical", "custom"]
    length: PosLength
    diameter: PosLength
    power: Annotated[float, Field(gt=0, le=1)] = 0.5
    haack_c: Annotated[float, Field(ge=0, le=1)] = 0.0
    profile: list[tuple[Length, Length]] | None = None
    tip_radius: NonNegLength = 0.0
    wall_thickness: PosLength = 0.003
    mass: Mass
    cg: NonNegLength | None = None  # from the component's fore end; default from its shape

    @model_validator(mode="after")
    def _check_profile(self) -> Nose:
        if self.shape == "custom":
            if not self.profile or len(self.profile) < 2:
                raise ValueError("a custom nose needs 'profile' with at least two (x, r) points")
            xs = [p[0] for p in self.profile]
            if any(b <= a for a, b in zip(xs, xs[1:], strict=False)):
                raise ValueError("profile x values must increase from the tip")
            if any(p[1] < 0 for p in self.profile):
                raise ValueError("profile radii must be >= 0")
        if self.tip_radius >= self.diameter / 2:
            raise ValueError("tip_radius must be smaller than the base radius")
        return self


class BodyTube(_Model):
    """Cylindrical body tube."""

    type: Literal["body"]
    name: str = "body"
    length: PosLength
    diameter: PosLength
    wall_thickness: PosLength = 0.003
    mass: Mass
    cg: NonNegLength | None = None


class Transition(_Model):
    """Conical shoulder (aft diameter larger) or boattail (aft diameter smaller)."""

    type: Literal["transition"]
    name: str = "transition"
    length: PosLength
    fore_diameter: PosLength
    aft_diameter: PosLength
    wall_thickness: PosLength = 0.003
    mass: Mass
    cg: NonNegLength | None = None


class FinSet(_Model):
    """Trapezoidal fin set: ``count`` fins (3 or 4) of root and tip chord, semi-span ``span``
    (from the body surface), leading-edge ``sweep`` distance, at ``position`` (root leading edge,
    metres aft of the nose tip; default: trailing edge flush with the aft end). A root that runs
    onto a transition (fins on a boattail) is approximated by a straight root on a cylinder of
    the body radius at mid root chord, with the span measured from there."""

    type: Literal["fins"]
    name: str = "fins"
    count: Literal[3, 4]
    root_chord: PosLength
    tip_chord: NonNegLength
    span: PosLength
    sweep: Length = 0.0
    thickness: PosLength = 0.005
    leading_edge_radius: NonNegLength = 0.0
    cross_section: Literal["square", "rounded", "airfoil", "double_wedge", "hexagonal"] = "rounded"
    position: NonNegLength | None = None
    cant_deg: Annotated[float, Field(ge=-15, le=15)] = 0.0
    mass: Mass
    cg: NonNegLength | None = None  # from the root leading edge


Component = Annotated[Nose | BodyTube | Transition | FinSet, Field(discriminator="type")]


class PointMass(_Model):
    """A mass at a station (metres aft of the nose tip)."""

    name: str
    mass: PosMass
    position: NonNegLength


class MassOverride(_Model):
    """Measured mass properties of the vehicle without its motor/engine propellant and casing."""

    mass: PosMass
    cg: NonNegLength  # from the nose tip
    ixx: Inertia  # roll, about the axis
    iyy: Inertia  # pitch/yaw, about the CG


# --- propulsion, aerodynamics, recovery, launch -----------------------------------------------


class Motor(_Model):
    """Prescribed-thrust motor from a RASP ``.eng`` or ``time,thrust`` CSV file (path relative to
    the vehicle file). ``position`` is the motor's aft end (nozzle exit), metres aft of the nose
    tip. Propellant and total masses default to the file's header (RASP)."""

    type: Literal["thrust_curve"] = "thrust_curve"
    file: str
    position: PosLength
    propellant_mass: PosMass | None = None
    dry_mass: Mass | None = None
    length: PosLength | None = None
    diameter: PosLength | None = None


class Aerodynamics(_Model):
    """``model``: computed (Barrowman subsonic, supersonic panel methods, transonic blend) or
    tables. Imported tables (paths relative to the vehicle file): ``cd_power_off``/``cd_power_on``
    ``Mach,Cd`` CSVs, and ``rasaero_csv``, a RASAero II "Aero Plots" export. Each coefficient may
    come from an import or the computed model: ``cn_alpha_source`` and ``cp_source``
    ("computed" or "rasaero"; default rasaero when ``rasaero_csv`` is given) and ``cd_source``
    ("computed", "csv" or "rasaero"; default csv when ``cd_power_off`` is given, else rasaero
    when ``rasaero_csv`` is, else computed). ``cd_scale``/``cna_scale`` multiply the
    coefficients (Monte Carlo dispersions). ``crossflow_k`` is K of the viscous body lift
    K·(A_plan/A_ref)·sin²α added to either model (aero/crossflow.py; unset: Jorgensen's
    η·C_dn(M sin α); 0 switches it off). ``boundary_layer``: "natural" transition (a laminar run
    up to Re 5·10⁵ on each surface) or "tripped" (turbulent from every leading edge, as with a
    grit strip or rough leading edges)."""

    model: Literal["computed", "tables"] = "computed"
    cd_power_off: str | None = None
    cd_power_on: str | None = None
    rasaero_csv: str | None = None
    cn_alpha_source: Literal["computed", "rasaero"] | None = None
    cp_source: Literal["computed", "rasaero"] | None = None
    cd_source: Literal["computed", "csv", "rasaero"] | None = None
    cd_scale: Scale = 1.0
    cna_scale: Scale = 1.0
    surface_roughness: NonNegLength = 20e-6
    boundary_layer: Literal["natural", "tripped"] = "natural"
    interference: Literal["pitts", "barrowman"] = "pitts"
    # Body lift K·(A_plan/A_ref)·sin²α (aero/crossflow.py): None is Jorgensen's η·C_dn(M sin α),
    # 0 leaves only linear theory.
    crossflow_k: Annotated[float, Field(ge=0, le=3)] | None = None

    @model_validator(mode="after")
    def _tables_need_files(self) -> Aerodynamics:
        if self.model == "tables" and not (self.cd_power_off or self.rasaero_csv):
            raise ValueError("model 'tables' needs 'cd_power_off' (a Mach,Cd CSV) or 'rasaero_csv'")
        for name in ("cn_alpha_source", "cp_source", "cd_source"):
            if getattr(self, name) == "rasaero" and not self.rasaero_csv:
                raise ValueError(f"{name} 'rasaero' needs 'rasaero_csv'")
        if self.cd_source == "csv" and not self.cd_power_off:
            raise ValueError("cd_source 'csv' needs 'cd_power_off' (a Mach,Cd CSV)")
        return self

    def source(self, coefficient: str) -> str:
        """Where ``coefficient`` (cn_alpha, cp or cd) comes from: computed, csv or rasaero."""
        chosen = getattr(self, f"{coefficient}_source")
        if chosen is not None:
            return chosen
        if coefficient == "cd" and self.cd_power_off:
            return "csv"
        return "rasaero" if self.rasaero_csv else "computed"


class Parachute(_Model):
    """Parachute with drag area ``cd_area`` (Cd·A); deploys at ``apogee`` or when descending
    through ``altitude`` (above ground). ``lag`` is the inflation time (linear growth of Cd·A),
    at most a minute: a parachute that takes longer has failed."""

    name: str
    cd_area: Area
    trigger: Literal["apogee", "altitude"] = "apogee"
    altitude: PosDistance | None = None
    lag: Annotated[float, si_field("time"), Field(ge=0, le=lim.MAX_PARACHUTE_LAG_S)] = 0.0

    @model_validator(mode="after")
    def _altitude_trigger(self) -> Parachute:
        if self.trigger == "altitude" and self.altitude is None:
            raise ValueError("trigger 'altitude' needs 'altitude' (above ground)")
        return self


class Rail(_Model):
    """Launch rail: travel ``length``, elevation above the horizon, heading (degrees clockwise
    from north) and the rail-button friction coefficient."""

    length: PosLength
    elevation_deg: Annotated[float, Field(gt=0, le=90)] = 85.0
    heading_deg: Annotated[float, Field(ge=-360, le=360)] = 0.0
    friction: Annotated[float, Field(ge=0, le=1)] = 0.05


class Site(_Model):
    """Launch site: latitude/longitude in degrees, elevation above mean sea level."""

    latitude_deg: Annotated[float, Field(ge=-90, le=90)] = 0.0
    longitude_deg: Annotated[float, Field(ge=-180, le=360)] = 0.0
    elevation: Annotated[float, si_field("length"), Field(ge=-500, le=8000)] = 0.0


class LandingZone(_Model):
    """Circular landing zone centred east/north of the pad [m]."""

    east_m: Distance = 0.0
    north_m: Distance = 0.0
    radius_m: PosDistance


class Mission(_Model):
    """Success criteria and the reliability requirement a campaign uses by default (the block
    that ``sim_core.qualify.risk.MissionCriteria.from_mission`` reads). The requirement's ranges
    are :data:`~sim_core.limits.RELIABILITY_RANGE` and :data:`~sim_core.limits.CONSUMER_RISK_RANGE`
    (also those of ``Requirement`` and the API), inclusive."""

    min_apogee_m: PosDistance | None = None
    apogee_reference: Literal["ground", "msl"] = "msl"
    max_q_pa: Pressure | None = None
    min_stability_cal: StabilityMargin | None = None
    landing_zone: LandingZone | None = None
    engine_fault_fails: bool = True
    reliability: Reliability | None = None
    consumer_risk: ConsumerRisk | None = None
    requirement: Literal["thesis", "nasa"] | None = None


_STEP_TOLERANCE = 0.01  # adjacent diameters within 1 % count as continuous (a tube's fit)


class Vehicle(_Model):
    """A validated vehicle. Lengths in m, masses in kg, SI throughout. The body's outline is
    continuous: each nose, tube or transition starts at the diameter the one ahead ends with
    (within 1 %)."""

    name: str
    description: str = ""  # free text for people: where the design or its data came from
    components: list[Component] = Field(min_length=1)
    point_masses: list[PointMass] = []
    mass_override: MassOverride | None = None
    motor: Motor | None = None
    engine: LiquidEngine | None = None
    aerodynamics: Aerodynamics = Aerodynamics()
    parachutes: list[Parachute] = []
    rail: Rail
    site: Site = Site()
    mission: Mission | None = None
    # Filled in by load_vehicle: the directory that relative file paths refer to, and the curve.
    base_dir: str = "."
    thrust_curve: Any = Field(default=None, exclude=True)

    @model_validator(mode="after")
    def _check_layout(self) -> Vehicle:
        if self.components[0].type != "nose":
            raise ValueError("the first component must be the nose")
        if (self.motor is None) == (self.engine is None):
            raise ValueError("give exactly one of 'motor' (prescribed thrust) or 'engine' (liquid)")
        # finless vehicles are allowed (unstable, but a legitimate input)
        prev: tuple[int, str, float] | None = None  # index, type, aft diameter
        for i, c in enumerate(self.components):
            if c.type == "fins":
                continue
            fore = c.fore_diameter if c.type == "transition" else c.diameter
            if prev is not None and abs(fore - prev[2]) > _STEP_TOLERANCE * max(fore, prev[2]):
                field = "fore_diameter" if c.type == "transition" else "diameter"
                raise ValueError(
                    f"components[{i}] ({c.type}).{field}: {fore:.6g} m does not continue the "
                    f"{prev[2]:.6g} m aft diameter of components[{prev[0]}] ({prev[1]}); the "
                    "aerodynamics model a change of diameter only as a transition: insert one "
                    "(a short, steep one for a step)"
                )
            prev = (i, c.type, c.aft_diameter if c.type == "transition" else c.diameter)
        return self

    # ---- geometry derived from the component list ----
    def stations(self) -> list[tuple[float, float]]:
        """(fore station, aft station) of each component in metres from the nose tip; fin sets
        get their root leading and trailing edge stations."""
        out: list[tuple[float, float]] = []
        x = 0.0
        for c in self.components:
            if c.type == "fins":
                out.append((math.nan, math.nan))
                continue
            out.append((x, x + c.length))
            x += c.length
        total = x
        for i, c in enumerate(self.components):
            if c.type == "fins":
                le = c.position if c.position is not None else total - c.root_chord
                out[i] = (le, le + c.root_chord)
        return out

    @property
    def is_liquid(self) -> bool:
        """True for a pressure-fed liquid engine, False for a prescribed-thrust motor."""
        return self.engine is not None

    @property
    def nozzle_station_m(self) -> float:
        """Station of the nozzle exit (the motor's or engine's aft end) [m from the nose tip]."""
        return self.engine.position if self.engine is not None else self.motor.position

    @property
    def length_m(self) -> float:
        """Overall length from the nose tip to the aft end of the last body component [m]."""
        return sum(c.length for c in self.components if c.type != "fins")

    @property
    def reference_diameter_m(self) -> float:
        """Maximum body diameter [m]; the reference area is π d²/4."""
        ds = []
        for c in self.components:
            if c.type in ("nose", "body"):
                ds.append(c.diameter)
            elif c.type == "transition":
                ds.extend([c.fore_diameter, c.aft_diameter])
        return max(ds)

    def radius_at(self, x: float) -> float:
        """Body radius at station x [m] (piecewise: stacked components, nose by its shape)."""
        from .aero.geometry import body_radius  # local: geometry imports this module's types

        return body_radius(self, x)


def _fmt_loc(loc: tuple[Any, ...], data: dict) -> str:
    parts: list[str] = []
    node: Any = data
    for item in loc:
        if isinstance(item, int):
            label = f"[{item}]"
            try:
                node = node[item]
                if isinstance(node, dict) and "type" in node:
                    label = f"[{item}] ({node['type']})"
            except (IndexError, KeyError, TypeError):
                node = None
            parts.append(label)
        else:
            # Discriminated unions put the tag in the location: drop it, it is already shown.
            if (
                isinstance(node, dict)
                and item in ("nose", "body", "transition", "fins")
                and item not in node
            ):
                continue
            parts.append(("." if parts else "") + str(item))
            node = node.get(item) if isinstance(node, dict) else None
    return "".join(parts) or "(file)"


def _fmt_msg(err: dict) -> str:
    kind = err.get("type", "")
    ctx = err.get("ctx") or {}
    got = err.get("input")
    got_s = f" (got {got!r})" if kind != "missing" and not isinstance(got, dict | list) else ""
    if kind == "missing":
        return "required field is missing"
    if kind == "extra_forbidden":
        return "unknown field" + got_s
    for key, op in (("gt", ">"), ("ge", ">="), ("lt", "<"), ("le", "<=")):
        if key in ctx and kind.startswith(("greater", "less")):
            return f"must be {op} {ctx[key]}{got_s}"
    msg = err.get("msg", "invalid value")
    msg = msg.removeprefix("Value error, ")
    return msg + got_s


def _file_references(vehicle: Vehicle) -> list[tuple[str, str]]:
    """(field path, file name) of every data file the vehicle names."""
    refs = []
    if vehicle.motor is not None:
        refs.append(("motor.file", vehicle.motor.file))
    a = vehicle.aerodynamics
    for name in ("cd_power_off", "cd_power_on", "rasaero_csv"):
        if getattr(a, name) is not None:
            refs.append((f"aerodynamics.{name}", getattr(a, name)))
    return refs


def vehicle_from_dict(
    data: dict,
    base_dir: str | Path = ".",
    source: str | None = None,
    *,
    confine_files: bool = False,
) -> Vehicle:
    """Validate a vehicle dict and read its motor file; raise :class:`VehicleError` on bad input.

    ``confine_files`` (the service: ``base_dir`` is the folder the vehicle's stored files were
    written to): every file the vehicle names must be a relative path to a regular file inside
    ``base_dir`` — absolute paths, ``..`` and links out of it are refused with the same message
    as a missing file, which tells nothing about the machine's other files. Without it (the local
    CLI) relative paths resolve against ``base_dir`` and absolute ones are the user's own."""
    if not isinstance(data, dict):
        raise VehicleError([("(file)", "a vehicle file must be a JSON object")], source)
    payload = {k: v for k, v in data.items() if k not in ("base_dir", "thrust_curve")}
    try:
        vehicle = Vehicle.model_validate(payload)
    except ValidationError as exc:
        errors = [(_fmt_loc(tuple(e["loc"]), payload), _fmt_msg(e)) for e in exc.errors()]
        raise VehicleError(errors, source) from None
    base = Path(base_dir)
    if confine_files:
        outside = [
            (field, f"{name!r} is not a file uploaded with the vehicle")
            for field, name in _file_references(vehicle)
            if confined_file(name, base) is None
        ]
        if outside:
            raise VehicleError(outside, source)
    curve = None
    if vehicle.motor is not None:
        motor_path = Path(vehicle.motor.file)
        if not motor_path.is_absolute():
            motor_path = base / motor_path
        try:
            curve = read_thrust_curve(motor_path)
        except MotorFileError as exc:
            raise VehicleError([("motor.file", str(exc))], source) from None
    vehicle = vehicle.model_copy(update={"base_dir": str(base.resolve()), "thrust_curve": curve})
    _check_physical(vehicle, curve, source)
    return vehicle


def _check_physical(vehicle: Vehicle, curve: ThrustCurve | None, source: str | None) -> None:
    """Cross-field checks that need the whole vehicle: motor masses, engine feasibility, CG
    inside the airframe."""
    from .flight.mass import liftoff_mass_properties

    errors: list[tuple[str, str]] = []
    if vehicle.engine is not None:
        from .propulsion.engine_checks import check_engine

        errors.extend(check_engine(vehicle))
    motor = vehicle.motor
    if motor is None:
        pass
    elif motor.propellant_mass is None and curve.propellant_mass_kg is None:
        errors.append(
            ("motor.propellant_mass", "required: the motor file gives no propellant mass")
        )
    if motor is not None and motor.dry_mass is None and curve.total_mass_kg is None:
        errors.append(("motor.dry_mass", "required: the motor file gives no total mass"))
    if motor is not None and motor.position > vehicle.length_m + 0.5:
        errors.append(
            (
                "motor.position",
                f"aft end {motor.position:.3f} m is behind the vehicle "
                f"(length {vehicle.length_m:.3f} m)",
            )
        )
    for i, c in enumerate(vehicle.components):
        if c.type == "fins":
            le, te = vehicle.stations()[i]
            if te > vehicle.length_m + 1e-9:
                errors.append(
                    (
                        f"components[{i}] (fins).position",
                        f"fin trailing edge at {te:.3f} m is behind the aft end "
                        f"({vehicle.length_m:.3f} m)",
                    )
                )
    for i, p in enumerate(vehicle.point_masses):
        if p.position > vehicle.length_m:
            errors.append(
                (
                    f"point_masses[{i}].position",
                    f"{p.position:.3f} m is behind the aft end ({vehicle.length_m:.3f} m)",
                )
            )
    for i, ch in enumerate(vehicle.parachutes):
        if ch.trigger == "apogee" and any(o.trigger == "apogee" for o in vehicle.parachutes[:i]):
            errors.append((f"parachutes[{i}].trigger", "only one parachute can deploy at apogee"))
    if errors:
        raise VehicleError(errors, source)
    props = liftoff_mass_properties(vehicle)
    if not (0.0 < props.cg_m < vehicle.length_m):
        where = "mass_override.cg" if vehicle.mass_override else "components"
        raise VehicleError(
            [
                (
                    where,
                    f"the centre of gravity at lift-off ({props.cg_m:.3f} m from the tip) lies "
                    f"outside the airframe (0 to {vehicle.length_m:.3f} m)",
                )
            ],
            source,
        )


def load_vehicle(path: str | Path) -> Vehicle:
    """Load and validate a vehicle JSON file. Raises :class:`VehicleError` naming bad fields."""
    path = Path(path)
    try:
        text = read_text_bounded(path, VEHICLE_FILE_MAX_BYTES, "vehicle file")
    except FileReadError as exc:
        raise VehicleError([("(file)", str(exc))]) from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise VehicleError(
            [("(file)", f"not valid JSON: {exc.msg} at line {exc.lineno} column {exc.colno}")],
            str(path),
        ) from None
    return vehicle_from_dict(data, base_dir=path.parent, source=str(path))
