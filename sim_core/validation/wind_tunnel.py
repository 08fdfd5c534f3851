"""Comparison of the computed coefficients with wind-tunnel measurements (normal force and CP;
roll damping, :func:`compare_roll_damping`; a flared body, :func:`compare_flared_cone`).

A data set (JSON, e.g. ``data_path("wind_tunnel/arcas_robin.json")``) gives, per model
configuration, a vehicle file, the body length, C_N against α at each Mach number and the measured
centre of pressure in percent of the length. The measured normal-force slope is the least-squares
line through the (α, C_N) points (intercept free: tunnel flow angularity and model asymmetry shift
C_N at α = 0). The model is treated exactly the same way: C_N(α) and the pitching moment
C_N·x_CP at the *same* α points (linear slope plus the cross-flow body lift, as the flight core
forms them; :meth:`sim_core.aero.AeroCoefficients.normal_force`), least-squares slopes of both,
CP = slope of C_N·x over slope of C_N. So the non-linear body lift the tunnel sees over ±4° is in
both numbers, and neither is compared at a single angle.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..aero import coefficients
from ..vehicle import vehicle_from_dict
from . import data_path

__all__ = [
    "BodyPoint",
    "FinIncrement",
    "RollDampingPoint",
    "ShockExpansionPoint",
    "WindTunnelPoint",
    "aero_only_vehicle",
    "compare_fins_off",
    "compare_flared_cone",
    "compare_roll_damping",
    "compare_tn3527",
    "compare_wind_tunnel",
    "model_curve",
]

INCH = 0.0254


@dataclass(frozen=True)
class WindTunnelPoint:
    """One configuration at one Mach number: measured and computed normal-force slope
    [1/rad on A_ref] and CP [% of body length from the nose tip]; errors as model/measured − 1
    and (model − measured) CP in calibers."""

    configuration: str
    mach: float
    cn_alpha_measured: float
    cn_alpha_model: float
    cp_percent_measured: float
    cp_percent_model: float
    cp_uncertainty_percent: float
    length_m: float
    diameter_m: float

    @property
    def cn_alpha_error(self) -> float:
        return self.cn_alpha_model / self.cn_alpha_measured - 1.0

    @property
    def cp_error_calibers(self) -> float:
        return (
            (self.cp_percent_model - self.cp_percent_measured)
            / 100.0
            * self.length_m
            / (self.diameter_m)
        )


def _slope(x: np.ndarray, y: np.ndarray) -> float:
    return float(np.polyfit(x, y, 1)[0])


def _fitted_model(coeff, alpha: np.ndarray) -> tuple[float, float]:  # noqa: ANN001
    """(CNα [1/rad], CP [m from the nose tip]) of the model reduced like the tunnel: least-squares
    slopes of C_N and of C_N·x_CP at the α points [rad] (AeroCoefficients.normal_force)."""
    model = [coeff.normal_force(float(a)) for a in alpha]
    slope = _slope(alpha, np.array([n for n, _ in model]))
    return slope, _slope(alpha, np.array([n * x for n, x in model])) / slope


def model_curve(
    data_path: str | Path,
    configuration: str,
    mach: np.ndarray,
    aerodynamics: dict | None = None,
    alpha_deg: tuple[float, ...] = (-4.0, -2.0, -1.0, 0.0, 1.0, 2.0, 4.0),
) -> tuple[np.ndarray, np.ndarray]:
    """The model's CNα [1/rad] and CP [% of length] of one configuration on any Mach grid, reduced
    like :func:`compare_wind_tunnel` over the α points ``alpha_deg`` (the tunnel's span): the
    continuous curve between the tunnel's Mach numbers, transonic bridge included."""
    path = Path(data_path)
    conf = json.loads(path.read_text())["configurations"][configuration]
    vehicle = _vehicle(path, conf, aerodynamics)
    alpha = np.radians(np.asarray(alpha_deg, dtype=float))
    fits = [_fitted_model(coefficients(vehicle, float(m)), alpha) for m in np.atleast_1d(mach)]
    length = conf["length_in"] * INCH
    return np.array([f[0] for f in fits]), np.array([100.0 * f[1] / length for f in fits])


def compare_wind_tunnel(
    data_path: str | Path, aerodynamics: dict | None = None
) -> list[WindTunnelPoint]:
    """Every (configuration, Mach) of the data set against the model; ``aerodynamics`` entries
    override the vehicle files' ``aerodynamics`` block (e.g. ``{"interference": "barrowman"}``)."""
    path = Path(data_path)
    data = json.loads(path.read_text())
    out: list[WindTunnelPoint] = []
    for name, conf in data["configurations"].items():
        vehicle = _vehicle(path, conf, aerodynamics)
        length = conf["length_in"] * INCH
        for key, points in conf["cn"].items():
            mach = float(key)
            pts = np.asarray(points, dtype=float)
            alpha = np.radians(pts[:, 0])
            slope, cp_model = _fitted_model(coefficients(vehicle, mach), alpha)
            cp_meas, cp_unc = conf["cp_percent_length"][key]
            out.append(
                WindTunnelPoint(
                    configuration=name,
                    mach=mach,
                    cn_alpha_measured=_slope(alpha, pts[:, 1]),
                    cn_alpha_model=slope,
                    cp_percent_measured=float(cp_meas),
                    cp_percent_model=100.0 * cp_model / length,
                    cp_uncertainty_percent=float(cp_unc),
                    length_m=length,
                    diameter_m=vehicle.reference_diameter_m,
                )
            )
    return out


@dataclass(frozen=True)
class FinIncrement:
    """One configuration at one Mach number split as the tunnel measured it: the body alone
    (fins-off model) and the fins' increment (fins on − fins off, which holds the fin lift and
    its interference with the body), measured and computed normal-force slopes [1/rad on A_ref]."""

    configuration: str
    mach: float
    body_measured: float
    body_model: float
    fins_measured: float
    fins_model: float

    @property
    def body_error(self) -> float:
        return self.body_model / self.body_measured - 1.0

    @property
    def fins_error(self) -> float:
        return self.fins_model / self.fins_measured - 1.0


def _vehicle(path: Path, conf: dict, aerodynamics: dict | None, fins: bool = True):  # noqa: ANN202
    """A configuration's vehicle (``aerodynamics`` entries override its block), or the same
    without its fin sets."""
    raw = json.loads((path.parent / conf["vehicle"]).read_text())
    raw["aerodynamics"] = {**raw.get("aerodynamics", {}), **(aerodynamics or {})}
    if not fins:
        raw["components"] = [c for c in raw["components"] if c.get("type") != "fins"]
    return vehicle_from_dict(raw, base_dir=str(path.parent))


def compare_fins_off(data_path: str | Path, aerodynamics: dict | None = None) -> list[FinIncrement]:
    """Every (configuration, Mach) with fins-off data: the body alone and the fins' increment,
    tunnel against model, each slope fitted at the tunnel's own α points (as
    :func:`compare_wind_tunnel`). It tells whether a CNα error lies in the body or in the fins and
    their interference."""
    path = Path(data_path)
    data = json.loads(path.read_text())
    out: list[FinIncrement] = []
    for name, conf in data["configurations"].items():
        finned = _vehicle(path, conf, aerodynamics)
        bare = _vehicle(path, conf, aerodynamics, fins=False)
        for key, off_points in conf.get("cn_fins_off", {}).items():
            if key not in conf["cn"]:
                continue
            mach = float(key)
            on = np.asarray(conf["cn"][key], dtype=float)
            off = np.asarray(off_points, dtype=float)
            a_on, a_off = np.radians(on[:, 0]), np.radians(off[:, 0])
            body = coefficients(bare, mach)
            body_meas = _slope(a_off, off[:, 1])
            out.append(
                FinIncrement(
                    configuration=name,
                    mach=mach,
                    body_measured=body_meas,
                    body_model=_fitted_model(body, a_off)[0],
                    fins_measured=_slope(a_on, on[:, 1]) - body_meas,
                    fins_model=_fitted_model(coefficients(finned, mach), a_on)[0]
                    - _fitted_model(body, a_on)[0],
                )
            )
    return out


def fin_increment_rows(points: list[FinIncrement]) -> list[str]:
    """Printable table lines of :func:`compare_fins_off`'s points."""
    rows = [
        f"{'config':<7} {'Mach':>5} {'body meas':>9} {'body model':>10} {'err':>7}"
        f" {'fins meas':>9} {'fins model':>10} {'err':>7}"
    ]
    for p in points:
        rows.append(
            f"{p.configuration:<7} {p.mach:5.2f} {p.body_measured:9.2f} {p.body_model:10.2f} "
            f"{p.body_error:+7.1%} {p.fins_measured:9.2f} {p.fins_model:10.2f} "
            f"{p.fins_error:+7.1%}"
        )
    body = np.array([p.body_error for p in points])
    fins = np.array([p.fins_error for p in points])
    rows.append(
        f"body alone: mean {np.mean(body):+.1%}, max |{np.max(np.abs(body)):.1%}|;"
        f" fins + interference: mean {np.mean(fins):+.1%}, max |{np.max(np.abs(fins)):.1%}|"
    )
    return rows


def summary_rows(points: list[WindTunnelPoint]) -> list[str]:
    """Printable table lines of :func:`compare_wind_tunnel`'s points."""
    head = (
        f"{'config':<7} {'Mach':>5} {'CNa meas':>9} {'CNa model':>9} {'err':>7}"
        f" {'CP meas %':>9} {'CP model %':>10} {'dCP cal':>8}"
    )
    rows = [head]
    for p in points:
        rows.append(
            f"{p.configuration:<7} {p.mach:5.2f} {p.cn_alpha_measured:9.2f} "
            f"{p.cn_alpha_model:9.2f} {p.cn_alpha_error:+7.1%} {p.cp_percent_measured:9.2f} "
            f"{p.cp_percent_model:10.2f} {p.cp_error_calibers:+8.2f}"
        )
    errs = np.array([p.cn_alpha_error for p in points])
    cps = np.array([p.cp_error_calibers for p in points])
    rows.append(
        f"CNa error: max |{np.max(np.abs(errs)):.1%}|, rms {math.sqrt(np.mean(errs**2)):.1%};"
        f" CP error: max |{np.max(np.abs(cps)):.2f}| cal, mean {np.mean(cps):+.2f} cal"
    )
    return rows


def aero_only_vehicle(
    name: str, components: list[dict], length_m: float, aerodynamics: dict | None = None
):  # noqa: ANN201 — a sim_core Vehicle
    """A vehicle for an aerodynamic comparison: ``components`` (SI) ending at ``length_m`` [m],
    with the placeholder motor, masses and rail the vehicle schema asks for. None of them enters
    the aerodynamic coefficients."""
    motor = data_path("motors/Cesaroni_M1670.eng")
    raw = {
        "name": name,
        "components": components,
        "motor": {
            "file": str(motor),
            "position": length_m,
            "length": 0.1 * length_m,
            "diameter": 0.001,
            "propellant_mass": 0.001,
            "dry_mass": 0.001,
        },
        "mass_override": {"mass": 1.0, "cg": 0.5 * length_m, "ixx": 0.001, "iyy": 0.01},
        "rail": {"length": 1.0},
        "aerodynamics": aerodynamics or {},
    }
    return vehicle_from_dict(raw)


@dataclass(frozen=True)
class RollDampingPoint:
    """Roll damping derivative C_lp [per unit p·d/(2V), on A_ref·d] at one Mach number: the
    reference (``kind``: "wind tunnel" or "theory", Barrowman's printed value) and the model."""

    mach: float
    kind: str
    reference: float
    model: float

    @property
    def error(self) -> float:
        return self.model / self.reference - 1.0


def _finner_vehicle(geometry: dict, aerodynamics: dict | None):  # noqa: ANN202
    """The Basic Finner from its geometry in calibers (D = 10 in, Barrowman's L_r; C_lp is
    dimensionless; the 20° cone nose does not enter roll damping)."""
    d = 10 * INCH
    g = geometry
    nose = 0.5 * d / math.tan(math.radians(20.0))
    components = [
        {"type": "nose", "shape": "conical", "length": nose, "diameter": d, "mass": 0},
        {"type": "body", "length": g["body_length"] * d - nose, "diameter": d, "mass": 0},
        {
            "type": "fins",
            "count": g["fin_count"],
            "root_chord": g["root_chord"] * d,
            "tip_chord": g["tip_chord"] * d,
            "span": g["span"] * d,
            "sweep": g["sweep"] * d,
            "thickness": g["thickness"] * d,
            "cross_section": "double_wedge",
            "position": (g["body_length"] - g["root_chord"]) * d,
            "mass": 0,
        },
    ]
    return aero_only_vehicle("Basic Finner", components, g["body_length"] * d, aerodynamics)


def compare_roll_damping(
    data_path: str | Path, aerodynamics: dict | None = None
) -> list[RollDampingPoint]:
    """The Basic Finner's C_lp (``data_path("wind_tunnel/basic_finner_roll.json")``): Barrowman's
    printed theory value and the wind-tunnel points against the model."""
    data = json.loads(Path(data_path).read_text())
    vehicle = _finner_vehicle(data["geometry_calibers"], aerodynamics)
    out = []
    for kind, key in (("theory", "barrowman_theory_c_lp"), ("wind tunnel", "wind_tunnel_c_lp")):
        for mach, ref in data[key]:
            out.append(RollDampingPoint(mach, kind, ref, coefficients(vehicle, mach).clp))
    return out


@dataclass(frozen=True)
class BodyPoint:
    """A finless body at one Mach number: normal-force slope [1/rad on A_ref] and CP [m aft of
    the nose tip], each the least-squares reduction over the same α points for tunnel and model
    (as :func:`compare_wind_tunnel`), and the reference diameter [m]."""

    mach: float
    cn_alpha_measured: float
    cn_alpha_model: float
    cp_measured_m: float
    cp_model_m: float
    diameter_m: float

    @property
    def cn_alpha_error(self) -> float:
        return self.cn_alpha_model / self.cn_alpha_measured - 1.0

    @property
    def cp_error_diameters(self) -> float:
        return (self.cp_model_m - self.cp_measured_m) / self.diameter_m


def _flared_cone_vehicle(g: dict, aerodynamics: dict | None):  # noqa: ANN202
    """TN D-4865's Model 2 from its printed geometry (in base diameters): a two-arc blunt nose
    (a sphere from the tip, then an arc tangent to it and to the cone), the 2.75° cone and the
    flare to the base."""
    d = g["base_diameter_m"]
    r1, r2 = g["nose_sphere_radius"], g["nose_second_arc_radius"]
    xc2, yc2 = g["nose_second_arc_centre_x"], -g["nose_second_arc_centre_below_axis"]
    # The circles are internally tangent: the join lies on the line of centres, r2 from c2.
    dx, dy = r1 - xc2, -yc2
    join = (xc2 + dx / math.hypot(dx, dy) * r2, yc2 + dy / math.hypot(dx, dy) * r2)
    a1 = np.linspace(math.pi, math.atan2(join[1], join[0] - r1), 24)
    end = (g["nose_length"], g["nose_end_radius"])
    a2 = np.linspace(
        math.atan2(join[1] - yc2, join[0] - xc2), math.atan2(end[1] - yc2, end[0] - xc2), 16
    )
    pts = [(r1 + r1 * math.cos(a), r1 * math.sin(a)) for a in a1]
    pts += [(xc2 + r2 * math.cos(a), yc2 + r2 * math.sin(a)) for a in a2[1:]]
    pts[0] = (0.0, 0.0)
    nose_d = 2 * pts[-1][1]
    components = [
        {
            "type": "nose",
            "shape": "custom",
            "length": pts[-1][0] * d,
            "diameter": nose_d * d,
            "profile": [[x * d, r * d] for x, r in pts],
            "mass": 0,
        },
        {
            "type": "transition",
            "length": g["cone_length"] * d,
            "fore_diameter": nose_d * d,
            "aft_diameter": g["flare_juncture_diameter"] * d,
            "mass": 0,
        },
        {
            "type": "transition",
            "length": g["flare_length"] * d,
            "fore_diameter": g["flare_juncture_diameter"] * d,
            "aft_diameter": d,
            "mass": 0,
        },
    ]
    return aero_only_vehicle("TN D-4865 Model 2", components, g["length"] * d, aerodynamics)


def compare_flared_cone(data_path: str | Path, aerodynamics: dict | None = None) -> list[BodyPoint]:
    """TN D-4865's flared cone (``data_path("wind_tunnel/tn_d_4865_flared_cone.json")``) against
    the model at every Mach number, over the tunnel's α points up to 8° (the linear range)."""
    data = json.loads(Path(data_path).read_text())
    g = data["geometry_base_diameters"]
    vehicle = _flared_cone_vehicle(g, aerodynamics)
    d, length = g["base_diameter_m"], g["length"] * g["base_diameter_m"]
    alpha = np.radians(np.asarray(data["alpha_deg"], dtype=float))[:3]
    out = []
    for key, row in data["rows"].items():
        cn, cm = np.asarray(row["c_n"])[:3], np.asarray(row["c_m"])[:3]
        slope = _slope(alpha, cn)
        coeff = coefficients(vehicle, float(key))
        model = [coeff.normal_force(float(a)) for a in alpha]
        m_slope = _slope(alpha, np.array([n for n, _ in model]))
        out.append(
            BodyPoint(
                mach=float(key),
                cn_alpha_measured=slope,
                cn_alpha_model=m_slope,
                cp_measured_m=-_slope(alpha, cm) * length / slope,
                cp_model_m=_slope(alpha, np.array([n * x for n, x in model])) / m_slope,
                diameter_m=d,
            )
        )
    return out


@dataclass(frozen=True)
class ShockExpansionPoint:
    """One body of NACA TN 3527's tables at one Mach number: the model's normal-force slope
    [1/rad on the base area] and CP [calibers from the vertex] at α = 0, the report's
    second-order shock-expansion values and its wind-tunnel measurement (None where untested)."""

    nose: str
    fineness: float
    mach: float
    afterbody_calibers: float
    cn_alpha_model: float
    cp_model: float
    cn_alpha_published: float
    cp_published: float
    cn_alpha_measured: float | None
    cp_measured: float | None
    measurement_error: tuple[float, float]  # the report's estimated maxima (CNα, CP cal)


def compare_tn3527(data_path: str | Path) -> list[ShockExpansionPoint]:
    """Every row of ``data_path("wind_tunnel/tn_3527_bodies.json")`` (cone- and tangent-ogive-
    cylinders of nose fineness 3, 5 and 7 with 0–10 diameters of cylinder, Mach 3.00–6.28)
    against the model's linear CNα and CP (the measurement is the α = 0 intercept, so no body
    lift enters). Each body is built once, its coefficients read at all four Mach numbers."""
    data = json.loads(Path(data_path).read_text())
    errors = {float(k): tuple(v) for k, v in data["experiment_max_error"].items()}
    d = 0.1  # any diameter: the coefficients are per base area and the CP in calibers
    vehicles: dict[tuple, object] = {}
    out = []
    for nose, fineness, mach, after, cn_so, cn_ex, cp_so, cp_ex in data["rows"]:
        key = (nose, fineness, after)
        if key not in vehicles:
            shape = "conical" if nose == "cone" else "ogive"
            comps = [
                {"type": "nose", "shape": shape, "length": fineness * d, "diameter": d, "mass": 0}
            ]
            if after:
                comps.append({"type": "body", "length": after * d, "diameter": d, "mass": 0})
            vehicles[key] = aero_only_vehicle(
                f"{nose} {fineness}+{after}", comps, (fineness + after) * d
            )
        c = coefficients(vehicles[key], float(mach))
        out.append(
            ShockExpansionPoint(
                nose=nose,
                fineness=float(fineness),
                mach=float(mach),
                afterbody_calibers=float(after),
                cn_alpha_model=c.cn_alpha,
                cp_model=c.cp_m / d,
                cn_alpha_published=float(cn_so),
                cp_published=float(cp_so),
                cn_alpha_measured=None if cn_ex is None else float(cn_ex),
                cp_measured=None if cp_ex is None else float(cp_ex),
                measurement_error=errors[float(mach)],
            )
        )
    return out


def tn3527_rows(points: list[ShockExpansionPoint]) -> list[str]:
    """Printable summary of :func:`compare_tn3527`: per nose and fineness, over its Mach numbers
    and afterbodies, the model's CNα error range [%] and CP difference range [calibers] against
    the tunnel and against the report's method."""
    rows = [
        f"{'body':<9} {'n':>3} {'CNa vs tunnel':>17} {'CP vs tunnel':>15}"
        f" {'CNa vs method':>17} {'CP vs method':>15}"
    ]
    for nose in ("cone", "ogive"):
        for fineness in sorted({p.fineness for p in points if p.nose == nose}):
            sel = [p for p in points if p.nose == nose and p.fineness == fineness]
            meas = [p for p in sel if p.cn_alpha_measured is not None]
            e = np.array([p.cn_alpha_model / p.cn_alpha_measured - 1 for p in meas])
            c = np.array([p.cp_model - p.cp_measured for p in meas])
            ep = np.array([p.cn_alpha_model / p.cn_alpha_published - 1 for p in sel])
            cp = np.array([p.cp_model - p.cp_published for p in sel])
            rows.append(
                f"{nose + f' {fineness:g}':<9} {len(meas):3d} "
                f"{e.min():+7.1%} … {e.max():+6.1%} {c.min():+6.2f} … {c.max():+5.2f} "
                f"{ep.min():+7.1%} … {ep.max():+6.1%} {cp.min():+6.2f} … {cp.max():+5.2f}"
            )
    meas = [p for p in points if p.cn_alpha_measured is not None]
    e = np.array([p.cn_alpha_model / p.cn_alpha_measured - 1 for p in meas])
    inside = np.mean(
        [abs(p.cn_alpha_model - p.cn_alpha_measured) <= p.measurement_error[0] for p in meas]
    )
    rows.append(
        f"CNa vs tunnel: rms {np.sqrt(np.mean(e**2)):.1%}, {inside:.1%} within the report's"
        " estimated measurement error"
    )
    return rows
