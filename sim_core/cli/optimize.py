"""Design optimisation on this machine: ``python -m sim_core optimize VEHICLE.json --method bayes``.

Evaluations run asynchronously in worker processes: whenever one finishes, the optimiser is
rebuilt from the finished history with the designs still in flight as pending points and proposes
the next (the same ask/tell loop the service runs on its workers). Prints a progress bar with the
best objective so far and a Table-4.2-style summary (initial vs optimised design).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from pathlib import Path

from ..optimize.bayes import BayesOptions
from ..optimize.branch_bound import NOMINAL_OD_M, branch_and_bound
from ..optimize.driver import METHODS
from ..optimize.evaluate import DESIGN_SPACE, IN, evaluate_design
from ..optimize.problem import Evaluation, best_evaluation, evaluate_safely
from ..vehicle import load_vehicle


def _evaluate(design: dict) -> Evaluation:
    return evaluate_safely(evaluate_design, design)


def default_options(method: str):
    """Optimiser options for the penalised rocket problem: BO models log(objective − offset),
    whose curvature jump at an active constraint a stationary Gaussian process handles better."""
    if method == "bayes":
        return BayesOptions(transform="log")
    return None


def optimize(
    method: str,
    budget: int,
    seed: int,
    workers: int = 1,
    space=DESIGN_SPACE,
    progress: bool = True,
    history: list[Evaluation] | None = None,
) -> list[Evaluation]:
    """Run ``budget`` evaluations with ``workers`` in flight; returns the full history."""
    proposer = METHODS[method]
    options = default_options(method)
    hist: list[Evaluation] = list(history or [])
    try:
        from tqdm import tqdm  # deferred: tqdm is optional (no progress bar without it)
    except ImportError:  # pragma: no cover
        tqdm = None
    bar = tqdm(total=budget, unit="eval", disable=not progress, file=sys.stderr) if tqdm else None
    in_flight: dict = {}
    done = 0
    with ProcessPoolExecutor(max_workers=max(workers, 1)) as pool:
        while done < budget:
            room = min(workers - len(in_flight), budget - done - len(in_flight))
            if room > 0:
                pending = [d for d in in_flight.values()]
                for design in proposer(hist, pending, room, seed, space, options=options):
                    in_flight[pool.submit(_evaluate, design)] = design
            if not in_flight:
                break
            finished, _ = wait(list(in_flight), return_when=FIRST_COMPLETED)
            for fut in finished:
                in_flight.pop(fut)
                hist.append(fut.result())
                done += 1
                if bar is not None:
                    best = best_evaluation(hist)
                    bar.update(1)
                    if best is not None:
                        bar.set_postfix(best=f"{best.objective:.2f} kg")
    if bar is not None:
        bar.close()
    return hist


def table_4_2(rows: list[tuple[str, Evaluation]]) -> str:
    """The thesis's Table 4.2 layout: one column per design."""
    lines = [f"{'Parameter':<26}" + "".join(f"{name:>16}" for name, _ in rows)]

    def row(label, fn):
        cells = []
        for _, e in rows:
            try:
                cells.append(f"{fn(e):>16}")
            except (KeyError, TypeError):
                cells.append(f"{'—':>16}")
        lines.append(f"{label:<26}" + "".join(cells))

    row("Propellant mass fraction", lambda e: f"{100 * e.design['zeta']:.2f} %")
    row("Outer diameter (in.)", lambda e: f"{e.design['od_m'] / IN:.2f}")
    row("Burn time (s)", lambda e: f"{e.design['t_burn_s']:.2f}")
    row("Propellant mass (kg)", lambda e: f"{e.info['propellant_kg']:.2f}")
    row("Apogee altitude (km)", lambda e: f"{e.info['apogee_km']:.2f}")
    row("Aspect ratio", lambda e: f"{e.info['aspect_ratio']:.2f}")
    row("Mass margin (kg)", lambda e: f"{e.info['mass_margin_kg']:.2f}")
    row("Objective function", lambda e: f"{e.objective:.2f}")
    return "\n".join(lines)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Arguments of the ``optimize`` sub-command."""
    p.add_argument("vehicle", help="reference vehicle JSON (its engine is the fixed engine)")
    p.add_argument(
        "--method", default="bayes", choices=("bayes", "hill_climb", "annealing", "swarm")
    )
    p.add_argument("--budget", type=int, default=150, help="evaluations")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--workers", type=int, default=2, help="evaluations in flight")
    p.add_argument(
        "--discrete-od",
        action="store_true",
        help="branch and bound on nominal pipe outer diameters",
    )
    p.add_argument("--json", metavar="PATH", help="write the history as JSON")


def run(args: argparse.Namespace) -> int:
    load_vehicle(args.vehicle)  # a bad reference file is one clear error
    t0 = time.perf_counter()
    initial = _evaluate(DESIGN_SPACE.initial)
    hist = optimize(args.method, args.budget, args.seed, args.workers, history=[initial])
    best = best_evaluation(hist)
    rows = [("Initial", initial), ("Optimized", best)]
    if args.discrete_od and best is not None:
        ods = tuple(NOMINAL_OD_M)
        bb = branch_and_bound(
            lambda space, hist0, budget: optimize(
                args.method,
                budget,
                args.seed,
                args.workers,
                space=space,
                progress=False,
                history=hist0,
            ),
            DESIGN_SPACE,
            "od_m",
            ods,
            hist,
            max(args.budget // 2, 20),
        )
        rows.append((f"OD {bb.design['od_m'] / IN:.3f} in", bb))
    print(table_4_2(rows))
    print(
        f"\n{len(hist) - 1} evaluations in {time.perf_counter() - t0:.1f} s "
        f"({args.workers} in flight, method {args.method})"
    )
    if best is not None and initial.ok:
        saved = 100 * (1 - best.info["propellant_kg"] / initial.info["propellant_kg"])
        print(
            f"propellant {initial.info['propellant_kg']:.2f} → {best.info['propellant_kg']:.2f} kg "
            f"({saved:+.1f} % saved)"
        )
    if args.json:
        Path(args.json).write_text(
            json.dumps(
                [
                    {
                        "design": dict(e.design),
                        "objective": e.objective,
                        "constraints": dict(e.constraints),
                        "info": {k: v for k, v in e.info.items() if k != "summary"},
                    }
                    for e in hist
                ],
                indent=1,
                default=str,
            )
        )
    return 0
