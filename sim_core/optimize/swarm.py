"""Particle swarm optimisation (thesis Alg. 3.4, Kennedy & Eberhart) by generations, as ask/tell.

Each particle i keeps a velocity, its own best point x_best^i and sees the swarm's best x_G:

    v_{k+1} = w·v_k + c1·r1·(x_best^i − x_k) + c2·r2·(x_G − x_k),   |v| ≤ v_max,
    x_{k+1} = x_k + v_{k+1}

(Eq. 3.179 with an inertia weight w; r1, r2 uniform per coordinate). Alg. 3.4 is w = 1 with
c1 = c2 = 2 and a speed limit; that swarm never settles without the limit, so the defaults here
are the widely used constriction values w = 0.72, c1 = c2 = 1.49 (Clerc & Kennedy 2002), with
|v| ≤ 0.2 in unit coordinates. Positions live in the unit cube; a particle that would leave it
stops at the face and loses that velocity component. Particle 0 starts at ``space.initial``,
the rest on a scrambled Sobol design; velocities start at zero (Alg. 3.4).

State from history: generation g's positions are a deterministic function of the seed and
the objective values of generations 0..g−1, so a call replays generations from the start,
looking each particle's (snapped) design up among finished and pending evaluations, until it
reaches a generation with designs not yet finished. It proposes that generation's unseen
designs (up to ``n``); a generation's designs are never mixed with the next one's, so while a
generation is partly in flight ``propose`` may return fewer than ``n`` designs. Particles at
an identical design share one evaluation. The swarm reports convergence (returns nothing)
after ``patience`` consecutive generations that needed no new evaluation.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from .problem import Design, Evaluation, Space, if_unseen, known_designs, objective_values, rng_for

__all__ = ["SwarmOptions", "propose"]

_TAG = 0x5A42


@dataclass(frozen=True)
class SwarmOptions:
    """Swarm size and the coefficients of Eq. 3.179 (module docstring explains the defaults)."""

    particles: int = 20
    inertia: float = 0.72
    c1: float = 1.49
    c2: float = 1.49
    v_max: float = 0.2  # unit coordinates
    patience: int = 20  # generations without a new design before the swarm counts as converged


def propose(
    history: Sequence[Evaluation],
    pending: Sequence[Mapping[str, float]],
    n: int,
    seed: int,
    space: Space,
    *,
    options: SwarmOptions | None = None,
) -> list[Design]:
    """Up to ``n`` unseen designs of the first generation that is not completely finished."""
    opts = options or SwarmOptions()
    index, _ = known_designs(space, history, pending)
    if n <= 0:
        return []
    if space.dim == 0:
        return if_unseen(index, space.from_unit([]), n)
    scores = objective_values(history)
    count, dim = opts.particles, space.dim

    x = np.array([space.to_unit(d) for d in space.sample(count, seed)])
    v = np.zeros_like(x)
    best_x = x.copy()
    best_f = np.full(count, np.inf)
    seen_before: set[tuple[int, ...]] = set()
    idle = 0
    generation = 0
    while idle < opts.patience:
        designs = [space.from_unit(row) for row in x]
        keys = [index.key(d) for d in designs]
        slots = [index.get(d) for d in designs]
        if any(s is None or s < 0 for s in slots):
            out: list[Design] = []
            taken: set[tuple[int, ...]] = set()
            for d, k, s in zip(designs, keys, slots, strict=True):
                if s is None and k not in taken and len(out) < n:
                    out.append(d)
                    taken.add(k)
            return out  # empty while the rest of this generation is in flight
        f = scores[np.asarray(slots, dtype=int)]
        idle = idle + 1 if all(k in seen_before for k in keys) else 0
        seen_before.update(keys)
        better = f < best_f
        best_x[better], best_f[better] = x[better], f[better]
        g = best_x[int(np.argmin(best_f))]
        r = rng_for(seed, _TAG, generation).random((2, count, dim))
        v = opts.inertia * v + opts.c1 * r[0] * (best_x - x) + opts.c2 * r[1] * (g - x)
        speed = np.linalg.norm(v, axis=1, keepdims=True)
        v = np.where(speed > opts.v_max, v * (opts.v_max / np.maximum(speed, 1e-300)), v)
        x_new = x + v
        hit = (x_new < 0.0) | (x_new > 1.0)
        x = np.clip(x_new, 0.0, 1.0)
        v[hit] = 0.0
        generation += 1
    return []
