"""Random hill climb (thesis Alg. 3.2), multi-start, as an ask/tell optimiser.

Transitions (thesis §3.2.1.5): each free variable may move by ± each step size in ``steps``
(default 0.05, 0.01, 0.001, 0.0001) in *normalised* units; a discrete variable moves one allowed
value up or down instead. With three continuous variables that is the thesis's 24 transitions.
The normalised unit of a variable is ``scale[name]`` design units (the thesis used minutes for
the burn time, metres for the diameter and the mass fraction as is: ``{"t_burn_s": 60,
"od_m": 1, "zeta": 1}``); by default it is the variable's range, i.e. unit coordinates.

One climb: from the current point x, draw a random transition; evaluate the neighbour; move
there if it is better. After ``max_failures`` draws without a move (default: the number of
transitions, 24 for the thesis problem) every untried neighbour is evaluated (the thesis's
exhaustive check); the climb moves at the first improvement or, if none, has converged and
the next climb starts from a new random point (the first climb starts from ``space.initial``).

State from history (ask/tell): nothing is stored between calls; each call derives the state
from the evaluations alone, which is possible because

* the current point of a climb is always the best point the climb has evaluated (it only
  ever moves to a strictly better neighbour), so it is the argmin over the climb's members;
* draws come from a random stream keyed by (seed, climb number, current point), so the draw
  sequence at a point is the same on every call; walking it, a draw of a neighbour already
  evaluated (or in flight) counts as a failure without a new evaluation — the thesis
  re-evaluated repeated draws, which a deterministic simulation answers identically;
* climbs are segmented by their start points: start points are a deterministic sequence, and
  a climb starts only when the previous one has converged with nothing in flight, so in the
  history (in proposal or completion order) every entry after climb c's start and before
  climb c+1's start belongs to climb c.

Batches: with ``n > 1`` the next ``n`` unseen draws from the current point are proposed
together (speculation: if one of them improves, the others were wasted). The climb cannot
speculate past a start point whose value is unknown, so ``propose`` may return fewer than
``n`` designs (even none, while a climb's start is in flight).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from .problem import Design, Evaluation, Space, if_unseen, known_designs, objective_values, rng_for

__all__ = ["HillClimbOptions", "neighbours", "propose", "start_point"]

_TAG = 0x4C11  # random-stream tag: keeps hill-climb draws apart from other optimisers'


@dataclass(frozen=True)
class HillClimbOptions:
    """Tuning of the random hill climb (defaults: thesis §3.2.1.5)."""

    steps: tuple[float, ...] = (0.05, 0.01, 0.001, 0.0001)
    scale: Mapping[str, float] | None = None  # design units per normalised unit; default: range
    max_failures: int | None = None  # default: the number of transitions (24 for 3 variables)


def neighbours(space: Space, x: Mapping[str, float], options: HillClimbOptions) -> list[Design]:
    """Every transition from ``x`` in a fixed order (variable, step, sign), clipped to the bounds.

    Transitions that clip back onto ``x`` and duplicates are dropped.
    """
    out: list[Design] = []
    seen = {tuple(x[v.name] for v in space.variables)}
    for v in space.free:
        levels = v.levels()
        moves: list[float] = []
        if levels is not None:
            i = levels.index(v.snap(x[v.name]))
            moves = [levels[j] for j in (i - 1, i + 1) if 0 <= j < len(levels)]
        else:
            unit = (options.scale or {}).get(v.name, v.high - v.low)
            moves = [
                x[v.name] + sign * step * unit for step in options.steps for sign in (1.0, -1.0)
            ]
        for value in moves:
            y = dict(x)
            y[v.name] = v.snap(value)
            k = tuple(y[w.name] for w in space.variables)
            if k not in seen:
                seen.add(k)
                out.append(y)
    return out


def start_point(space: Space, seed: int, climb: int) -> Design:
    """Start of climb number ``climb``: the space's initial design first, then random points."""
    if climb == 0 and space.initial is not None:
        return dict(space.initial)
    return space.from_unit(rng_for(seed, _TAG, 1, climb).random(space.dim))


def _max_failures(space: Space, options: HillClimbOptions) -> int:
    if options.max_failures is not None:
        return options.max_failures
    n = 0
    for v in space.free:
        n += 2 if v.discrete else 2 * len(options.steps)
    return n


def propose(
    history: Sequence[Evaluation],
    pending: Sequence[Mapping[str, float]],
    n: int,
    seed: int,
    space: Space,
    *,
    options: HillClimbOptions | None = None,
) -> list[Design]:
    """Up to ``n`` designs to evaluate next, derived from ``history`` and ``pending`` alone.

    ``history`` is in proposal (or completion) order; see the module docstring for how the
    climb state is reconstructed. Returns fewer than ``n`` designs when the climb cannot
    usefully speculate, and never a design that is finished, pending or repeated.
    """
    opts = options or HillClimbOptions()
    index, keys = known_designs(space, history, pending)
    scores = objective_values(history)
    if space.dim == 0:
        return if_unseen(index, space.from_unit([]), n)

    # Segment the ordered entries into climbs by their (deterministic) start points.
    entries: list[tuple[Mapping[str, float], float | None]] = [
        (e.design, float(s)) for e, s in zip(history, scores, strict=True)
    ] + [(p, None) for p in pending]
    climb = -1
    members: list[tuple[Mapping[str, float], float | None]] = []
    next_key = index.key(start_point(space, seed, 0))
    for (design, score), key in zip(entries, keys, strict=True):
        if key == next_key:
            climb += 1
            members = []
            next_key = index.key(start_point(space, seed, climb + 1))
        if climb >= 0:
            members.append((design, score))

    if climb < 0:  # nothing of ours yet (maybe foreign warm-start points): begin climb 0
        return if_unseen(index, start_point(space, seed, 0), n)

    finished = [(d, s) for d, s in members if s is not None]
    if not finished:  # this climb's start point is still in flight
        return []
    # Current point: the climb's best (earliest on ties), because it only moves to improvements.
    x = dict(min(finished, key=lambda item: item[1])[0])
    nbrs = neighbours(space, x, opts)
    out: list[Design] = []
    out_keys: set[tuple[int, ...]] = set()

    def fresh(y: Design) -> bool:
        k = index.key(y)
        return k not in out_keys and y not in index

    limit = _max_failures(space, opts)
    if nbrs:
        rng = rng_for(seed, _TAG, 2, climb, *index.key(x))
        draws = rng.integers(len(nbrs), size=limit)
        failures = 0
        for j in draws:
            if len(out) >= n:
                break
            failures += 1  # a draw already tried, in flight, or now proposed: not a move (yet)
            y = nbrs[int(j)]
            if fresh(y):
                out.append(y)
                out_keys.add(index.key(y))
        if failures >= limit:  # exhaustive check of the remaining neighbours (thesis)
            for y in nbrs:
                if len(out) >= n:
                    break
                if fresh(y):
                    out.append(y)
                    out_keys.add(index.key(y))
    if out:
        return out
    if any(s is None for _, s in members):
        return []  # some of this climb is still in flight and may yet improve on x
    # Converged: every neighbour is evaluated and none is better. Start the next climb.
    return if_unseen(index, start_point(space, seed, climb + 1), n)
