"""Optimisers on the full simulation (thesis §4.2): Bayesian optimisation and multi-start random
hill climbing from the reference design, with two evaluations in flight.

    python bench/optimize_full.py [--bo-budget 150] [--hc-budget 300] [--seed 1]

Prints, for each method, the best objective and design, and the evaluations and wall time it
needed to get within 1 % of the best objective any method found (the "best known"). Writes the
convergence curves to var/reports/optimize_full.png. Asserts nothing.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))


def main() -> None:
    from sim_core.cli.optimize import optimize
    from sim_core.optimize.evaluate import DESIGN_SPACE, IN, evaluate_design
    from sim_core.optimize.problem import best_evaluation

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bo-budget", type=int, default=150)
    ap.add_argument("--hc-budget", type=int, default=300)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    initial = evaluate_design(DESIGN_SPACE.initial)
    runs = {}
    for method, budget in (("bayes", args.bo_budget), ("hill_climb", args.hc_budget)):
        t0 = time.perf_counter()
        hist = optimize(method, budget, args.seed, args.workers, progress=False, history=[initial])
        wall = time.perf_counter() - t0
        objs = np.array([e.objective if e.ok else np.inf for e in hist[1:]])
        runs[method] = (hist, np.minimum.accumulate(objs), wall)
    best_known = min(float(c[-1]) for _, c, _ in runs.values())
    print(f"best known objective {best_known:.3f} kg (initial design {initial.objective:.3f} kg)")
    print(
        f"{'method':<12}{'best kg':>9}{'m_p kg':>8}{'zeta':>7}{'t_b s':>7}{'OD in':>7}"
        f"{'evals':>7}{'to 1 %':>8}{'s to 1 %':>9}"
    )
    for method, (hist, curve, wall) in runs.items():
        b = best_evaluation(hist)
        hit = np.nonzero(curve <= best_known * 1.01)[0]
        n1 = int(hit[0]) + 1 if hit.size else None
        t1 = wall * n1 / len(curve) if n1 else None
        print(
            f"{method:<12}{b.objective:>9.3f}{b.info['propellant_kg']:>8.2f}"
            f"{b.design['zeta']:>7.4f}{b.design['t_burn_s']:>7.2f}{b.design['od_m'] / IN:>7.2f}"
            f"{len(curve):>7}{(n1 or '—')!s:>8}{(f'{t1:.0f}' if t1 else '—'):>9}"
        )
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(7, 4))
        for method, (_h, curve, _w) in runs.items():
            ax.plot(np.arange(1, len(curve) + 1), curve, label=method)
        ax.axhline(best_known * 1.01, ls="--", c="grey", label="within 1 % of best known")
        ax.set_xlabel("evaluations (full 6DoF flights)")
        ax.set_ylabel("best objective so far [kg]")
        ax.set_title("Design optimisation on the full simulation")
        ax.set_ylim(best_known * 0.98, float(initial.objective) * 1.05)
        ax.legend()
        out = REPO / "var" / "reports" / "optimize_full.png"
        out.parent.mkdir(parents=True, exist_ok=True)
        fig.tight_layout()
        fig.savefig(out, dpi=110)
        print(f"convergence plot: {out}")
    except ImportError:  # pragma: no cover
        pass


if __name__ == "__main__":
    main()
