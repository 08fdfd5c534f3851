"""Print and plot the computed normal force and CP against the Arcas Robin wind-tunnel models
(NASA TN D-4013/D-4014, Mach 0.6–4.63), for the default model and the classical-interference
option; then against RASAero II's export of RocketPy's Calisto (another code), coefficients and
the flight on the imported table; and the Basic Finner's roll damping against Barrowman's theory
and the wind tunnel; and the Arcas Robin's measured forebody drag and its bodies' normal force at
6–21°. Writes
var/reports/aero-validation/arcas_robin.png, arcas_robin_drag.png and calisto_rasaero.png. The
data sets are the package data of sim_core.validation (sim_core/validation/data/).

    python scripts/validate_aero.py   (or: make validate-aero)
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from sim_core import fly, load_vehicle  # noqa: E402
from sim_core.validation import data_path  # noqa: E402
from sim_core.validation.code_comparison import code_comparison_rows, compare_rasaero  # noqa: E402
from sim_core.validation.forebody_drag import (  # noqa: E402
    compare_forebody_drag,
    forebody_drag_curve,
    forebody_drag_rows,
)
from sim_core.validation.high_alpha import compare_high_alpha, high_alpha_rows  # noqa: E402
from sim_core.validation.wind_tunnel import (  # noqa: E402
    compare_fins_off,
    compare_flared_cone,
    compare_roll_damping,
    compare_tn3527,
    compare_wind_tunnel,
    fin_increment_rows,
    model_curve,
    summary_rows,
    tn3527_rows,
)

ROOT = Path(__file__).resolve().parents[1]
DATA = data_path("wind_tunnel/arcas_robin.json")
MODELS = {
    "default (Pitts interference, body lift)": {},
    "classical 1 + r/(s+r) interference": {"interference": "barrowman"},
    "default without body lift": {"crossflow_k": 0.0},
}


def main() -> None:
    results = {label: compare_wind_tunnel(DATA, aero) for label, aero in MODELS.items()}
    for label, points in results.items():
        print(f"\n== {label}")
        print("\n".join(summary_rows(points)))
    for label in list(MODELS)[:2]:
        print(f"\n== where the error lies, {label}: body alone (fins off) and fin increment")
        print("\n".join(fin_increment_rows(compare_fins_off(DATA, MODELS[label]))))
    fig, axes = plt.subplots(2, 2, figsize=(12, 8), sharex=True)
    styles = ("-", "--", ":")
    for col, config in enumerate(("short", "long")):
        ax_cn, ax_cp = axes[0, col], axes[1, col]
        first = next(iter(results.values()))
        meas = [p for p in first if p.configuration == config]
        m = [p.mach for p in meas]
        ax_cn.plot(m, [p.cn_alpha_measured for p in meas], "ko", label="wind tunnel")
        ax_cp.errorbar(
            m,
            [p.cp_percent_measured for p in meas],
            yerr=[p.cp_uncertainty_percent for p in meas],
            fmt="ko",
            label="wind tunnel",
        )
        grid = np.linspace(0.6, 4.7, 83)  # the model between the tunnel's Mach numbers
        for style, (label, points) in zip(styles, results.items(), strict=True):
            sel = [p for p in points if p.configuration == config]
            cn, cp = model_curve(DATA, config, grid, MODELS[label])
            (line,) = ax_cn.plot(grid, cn, style, label=label)
            ax_cp.plot(grid, cp, style, color=line.get_color(), label=label)
            # the model at the tunnel's own α points, as compared in the tables
            ax_cn.plot(m, [p.cn_alpha_model for p in sel], ".", color=line.get_color())
            ax_cp.plot(m, [p.cp_percent_model for p in sel], ".", color=line.get_color())
        ax_cn.set_title(f"Arcas Robin, {config} body")
        ax_cn.set_ylabel("CNα [1/rad, body cross-section]")
        ax_cp.set_ylabel("CP [% of length from the nose tip]")
        ax_cp.set_xlabel("Mach")
        ax_cn.grid(alpha=0.3)
        ax_cp.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    fig.tight_layout()
    out = ROOT / "var" / "reports" / "aero-validation"
    out.mkdir(parents=True, exist_ok=True)
    fig.savefig(out / "arcas_robin.png", dpi=120)
    print(f"\nplot: {out / 'arcas_robin.png'}")
    drag(out)
    high_alpha()
    roll()
    flared_cone()
    bodies()
    calisto(out)


def drag(out: Path) -> None:
    """The Arcas Robin models' measured forebody axial force against the model's forebody drag,
    fins on and off: the table and var/reports/aero-validation/arcas_robin_drag.png."""
    data = data_path("wind_tunnel/arcas_robin_drag.json")
    print("\n== Arcas Robin forebody drag at zero incidence (base excluded), tunnel vs model")
    points = compare_forebody_drag(data)
    print("\n".join(forebody_drag_rows(points)))
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5), sharey=True)
    grid = np.linspace(0.6, 4.7, 83)
    for ax, config in zip(axes, ("short", "long"), strict=True):
        for fins, color in ((True, "C0"), (False, "C1")):
            sel = [p for p in points if p.configuration == config and p.fins == fins]
            label = "fins on" if fins else "fins off"
            ax.errorbar(
                [p.mach for p in sel],
                [p.measured for p in sel],
                yerr=[p.uncertainty for p in sel],
                fmt="o",
                color=color,
                label=f"wind tunnel, {label}",
            )
            ax.plot(
                grid,
                forebody_drag_curve(data, config, fins, grid),
                "-",
                color=color,
                label=f"model, {label}",
            )
        ax.set_title(f"Arcas Robin, {config} body: forebody drag")
        ax.set_xlabel("Mach")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("C_D forebody [-, body cross-section]")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "arcas_robin_drag.png", dpi=120)
    print(f"\nplot: {out / 'arcas_robin_drag.png'}")


def high_alpha() -> None:
    """The Arcas Robin bodies' measured C_N at 6–21° (fins off) against the model, with
    Jorgensen's body lift and with Galejs's fixed K = 1.1."""
    data = data_path("wind_tunnel/arcas_robin_high_alpha.json")
    for label, aero in (("Jorgensen (default)", None), ("Galejs K = 1.1", {"crossflow_k": 1.1})):
        print(f"\n== Arcas Robin bodies (fins off) at 6-21 deg, Mach 1.5-4.63, body lift {label}")
        print("\n".join(high_alpha_rows(compare_high_alpha(data, aero))))


def bodies() -> None:
    """NACA TN 3527's cone- and ogive-cylinders: the body model against tunnel and method."""
    print("\n== NACA TN 3527 bodies, Mach 3.00-6.28 (CNa error %, CP difference in calibers)")
    points = compare_tn3527(data_path("wind_tunnel/tn_3527_bodies.json"))
    print("\n".join(tn3527_rows(points)))


def flared_cone() -> None:
    """NASA TN D-4865's flared cone (Model 2): CNα and CP, tunnel against model."""
    print("\n== TN D-4865 Model 2, blunted cone + 18.5° flare (CP in base diameters from the tip)")
    print("Mach  CNa meas CNa model    err  CP meas CP model  dCP")
    data = data_path("wind_tunnel/tn_d_4865_flared_cone.json")
    for p in compare_flared_cone(data):
        d = p.diameter_m
        print(
            f"{p.mach:4.2f}  {p.cn_alpha_measured:8.3f} {p.cn_alpha_model:9.3f}"
            f" {p.cn_alpha_error:+6.1%}  {p.cp_measured_m / d:7.3f} {p.cp_model_m / d:8.3f}"
            f" {p.cp_error_diameters:+5.3f}"
        )


def roll() -> None:
    """The Basic Finner's roll damping against Barrowman's theory value and the wind tunnel."""
    print("\n== Basic Finner roll damping C_lp (Barrowman 1967 Fig. 5-7)")
    print("Mach  reference        ref   model    err")
    for p in compare_roll_damping(data_path("wind_tunnel/basic_finner_roll.json")):
        print(f"{p.mach:4.2f}  {p.kind:12s} {p.reference:7.2f} {p.model:7.2f} {p.error:+6.1%}")


def calisto(out: Path) -> None:
    """Calisto against RASAero II: the coefficient table per model, the plot, the two flights."""
    export, vehicle = data_path("rasaero/calisto-rasaero-ii.csv"), data_path("rasaero/calisto.json")
    # the linear coefficients do not see the body lift, so that variant is left out here
    labels = list(MODELS)[:2]
    models = {**{k: MODELS[k] for k in labels}, "default, smooth surface": {"surface_roughness": 0}}
    results = {label: compare_rasaero(vehicle, export, aero) for label, aero in models.items()}
    for label in models:
        print(f"\n== Calisto vs RASAero II (a code, not a measurement), {label}")
        print("\n".join(code_comparison_rows(results[label])))
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5), sharex=True)
    first = next(iter(results.values()))
    m = [p.mach for p in first]
    ref = (
        [p.cn_alpha_reference for p in first],
        [p.cp_reference_m for p in first],
        [p.cd_reference for p in first],
    )
    for ax, values in zip(axes, ref, strict=True):
        ax.plot(m, values, "ko", label="RASAero II")
    for style, (label, points) in zip(("-", "--", "-."), results.items(), strict=True):
        axes[0].plot(m, [p.cn_alpha_model for p in points], style, label=label)
        axes[1].plot(m, [p.cp_model_m for p in points], style, label=label)
        axes[2].plot(m, [p.cd_model for p in points], style, label=label)
    for ax, title in zip(
        axes, ("CNα [1/rad]", "CP [m from the nose tip]", "CD power-off [-]"), strict=True
    ):
        ax.set_title(f"Calisto: {title}")
        ax.set_xlabel("Mach")
        ax.grid(alpha=0.3)
    axes[2].legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    fig.savefig(out / "calisto_rasaero.png", dpi=120)
    print(f"\nplot: {out / 'calisto_rasaero.png'}")
    print("\n== Calisto flights (US76, no wind)")
    for name in ("calisto.json", "calisto-rasaero-imported.json"):
        s = fly(load_vehicle(data_path(f"rasaero/{name}"))).summary
        print(
            f"{name:32s} apogee {s['apogee_m']:8.1f} m  max Mach {s['max_mach']:.3f}"
            f"  min stability {s['min_stability_cal']:.2f} cal"
        )


if __name__ == "__main__":
    main()
