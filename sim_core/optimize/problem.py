"""Plain data for a design-optimisation problem: variables, the design space, evaluations.

Everything an optimiser needs to know about a problem lives here, so the optimisers
(:mod:`bayes`, :mod:`hill_climb`, :mod:`annealing`, :mod:`swarm`) can be driven from stored
results alone: a :class:`Space` (bounded design variables, optionally discrete), a list of
finished :class:`Evaluation` objects and the designs still being evaluated.

Designs are plain ``dict[str, float]`` keyed by variable name, in the variables' own units
(seconds, metres, ...). Optimisers work internally in *unit coordinates*: each free variable
mapped linearly from ``[low, high]`` onto ``[0, 1]``; a fixed variable (``low == high``) has no
unit coordinate of its own and always takes its one value.

A failed evaluation (the simulation raised, or returned NaN/inf) is stored with
``objective=None``. :func:`objective_values` turns such entries into one large finite number,
strictly worse than every finite objective in the same history (see :func:`failure_value`), so
every optimiser ranks failures the same way and surrogate models never see infinities.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.stats import qmc

__all__ = [
    "FAILED_ALONE",
    "DesignIndex",
    "Evaluation",
    "Space",
    "Variable",
    "best_evaluation",
    "evaluate_safely",
    "failure_value",
    "if_unseen",
    "known_designs",
    "objective_values",
    "rng_for",
]

Design = dict[str, float]

#: Objective given to failures when a history holds no finite objective at all (any constant
#: would do: every point is then equally bad).
FAILED_ALONE = 1.0e6

# Unit coordinates are quantised to this resolution to build exact lookup keys.
_KEY_RESOLUTION = 1e-9


@dataclass(frozen=True)
class Variable:
    """One design variable: a name, inclusive bounds and optionally a discrete set of values.

    ``values`` (sorted ascending) restricts the variable to a list of allowed values, e.g.
    nominal pipe outer diameters; ``integer=True`` restricts it to whole numbers. Optimisers
    search a continuous relaxation and *round* each design to the nearest allowed value
    inside ``[low, high]`` before proposing it (:meth:`snap`). ``unit`` is informational.
    """

    name: str
    low: float
    high: float
    values: tuple[float, ...] | None = None
    integer: bool = False
    unit: str = ""

    def __post_init__(self) -> None:
        if not (math.isfinite(self.low) and math.isfinite(self.high)):
            raise ValueError(f"{self.name}: bounds must be finite (got {self.low}, {self.high})")
        if self.high < self.low:
            raise ValueError(f"{self.name}: high < low ({self.high} < {self.low})")
        if self.values is not None:
            vals = tuple(sorted(float(v) for v in self.values))
            object.__setattr__(self, "values", vals)
            if not self.levels():
                raise ValueError(f"{self.name}: no allowed value inside [{self.low}, {self.high}]")
        if self.integer and math.floor(self.high) < math.ceil(self.low):
            raise ValueError(f"{self.name}: no integer inside [{self.low}, {self.high}]")

    @property
    def discrete(self) -> bool:
        """True when the variable takes only listed or integer values."""
        return self.values is not None or self.integer

    @property
    def fixed(self) -> bool:
        """True when the variable can take only one value (zero-width bounds or one level)."""
        levels = self.levels()
        return self.high == self.low or (levels is not None and len(levels) == 1)

    def levels(self) -> tuple[float, ...] | None:
        """The allowed values inside the bounds (``None`` for a continuous variable)."""
        if self.values is not None:
            eps = 1e-12 * max(1.0, abs(self.low), abs(self.high))
            return tuple(v for v in self.values if self.low - eps <= v <= self.high + eps)
        if self.integer:
            return tuple(float(v) for v in range(math.ceil(self.low), math.floor(self.high) + 1))
        return None

    def snap(self, x: float) -> float:
        """``x`` clipped into the bounds and rounded to the nearest allowed value."""
        x = min(max(float(x), self.low), self.high)
        if self.values is None and not self.integer:
            return x
        levels = self.levels()
        assert levels is not None
        arr = np.asarray(levels)
        return float(arr[int(np.argmin(np.abs(arr - x)))])


@dataclass(frozen=True)
class Space:
    """A box of design variables, with an optional starting design (e.g. thesis Table 3.5).

    ``initial`` is used by the optimisers that start from a point (hill climb, annealing) and as
    the first point of the space-filling designs (Bayesian optimisation, swarm), so that every
    method sees the same start. It is snapped into the space on construction.
    """

    variables: tuple[Variable, ...]
    initial: Mapping[str, float] | None = None
    _free: tuple[Variable, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "variables", tuple(self.variables))
        object.__setattr__(self, "_free", tuple(v for v in self.variables if not v.fixed))
        names = [v.name for v in self.variables]
        if len(set(names)) != len(names):
            raise ValueError(f"duplicate variable names in {names}")
        if not names:
            raise ValueError("a space needs at least one variable")
        if self.initial is not None:
            missing = set(names) - set(self.initial)
            if missing:
                raise ValueError(f"initial design lacks {sorted(missing)}")
            object.__setattr__(self, "initial", self.snap(self.initial))

    # --- geometry ---------------------------------------------------------------------------
    @property
    def names(self) -> tuple[str, ...]:
        """Variable names, in order."""
        return tuple(v.name for v in self.variables)

    @property
    def free(self) -> tuple[Variable, ...]:
        """The variables that can change (not fixed)."""
        return self._free

    @property
    def dim(self) -> int:
        """Number of free variables: the dimension of the unit cube the optimisers search."""
        return len(self._free)

    def variable(self, name: str) -> Variable:
        """The variable called ``name`` (``KeyError`` if none)."""
        for v in self.variables:
            if v.name == name:
                return v
        raise KeyError(name)

    def to_unit(self, design: Mapping[str, float]) -> NDArray[np.float64]:
        """Unit coordinates (length :attr:`dim`) of ``design``'s free variables."""
        return np.array(
            [(float(design[v.name]) - v.low) / (v.high - v.low) for v in self.free], dtype=float
        )

    def from_unit(self, u: Sequence[float] | NDArray[np.float64]) -> Design:
        """The design at unit coordinates ``u``: clipped to the cube, discrete values rounded."""
        # Plain Python on purpose: the replaying optimisers call this for every particle/step.
        coords = [float(c) for c in np.asarray(u, dtype=float).ravel()]
        if len(coords) != len(self._free):
            raise ValueError(f"expected {len(self._free)} unit coordinates, got {len(coords)}")
        it = iter(coords)
        out: Design = {}
        for v in self.variables:
            if v in self._free:
                c = min(max(next(it), 0.0), 1.0)
                out[v.name] = v.snap(v.low + c * (v.high - v.low))
            else:
                out[v.name] = v.snap(v.low)
        return out

    def snap(self, design: Mapping[str, float]) -> Design:
        """``design`` clipped into the bounds, discrete variables rounded, extra keys dropped."""
        return {v.name: v.snap(design[v.name]) for v in self.variables}

    def contains(self, design: Mapping[str, float], tol: float = 1e-9) -> bool:
        """True when every variable of ``design`` is inside its bounds (``tol`` × span slack)."""
        for v in self.variables:
            x = float(design[v.name])
            pad = tol * max(v.high - v.low, 1.0)
            if not (v.low - pad <= x <= v.high + pad):
                return False
        return True

    def with_bounds(self, name: str, low: float | None = None, high: float | None = None) -> Space:
        """A copy with new bounds on one variable (``low == high`` fixes it); initial re-snapped."""
        vs = tuple(
            replace(v, low=v.low if low is None else low, high=v.high if high is None else high)
            if v.name == name
            else v
            for v in self.variables
        )
        return Space(vs, initial=self.initial)

    def relaxed(self, name: str) -> Space:
        """A copy with variable ``name`` made continuous (its discrete set dropped)."""
        vs = tuple(
            replace(v, values=None, integer=False) if v.name == name else v for v in self.variables
        )
        return Space(vs, initial=self.initial)

    def sample(self, n: int, seed: int, include_initial: bool = True) -> list[Design]:
        """``n`` space-filling designs: scrambled Sobol points (seeded), the initial design first.

        The sequence for a given seed is a prefix of the sequence for a larger ``n``, so a
        caller can extend an initial design without changing the points already proposed.
        """
        out: list[Design] = []
        if include_initial and self.initial is not None and n > 0:
            out.append(dict(self.initial))
        need = n - len(out)
        if need <= 0:
            return out
        if self.dim == 0:
            return out + [self.from_unit([]) for _ in range(need)]
        m = max(1, math.ceil(math.log2(max(need, 2))))
        sobol = qmc.Sobol(self.dim, scramble=True, seed=np.random.default_rng([seed, 0x5B01]))
        pts = sobol.random_base2(m)[:need]
        return out + [self.from_unit(p) for p in pts]


@dataclass(frozen=True)
class Evaluation:
    """One finished evaluation of a design.

    ``objective`` is the (penalised) value to minimise, or ``None`` when the evaluation failed.
    ``constraints`` holds every constraint value (negative-null form where applicable) and
    ``info`` anything else worth keeping: the flight summary, an error message, timings.
    """

    design: Mapping[str, float]
    objective: float | None
    constraints: Mapping[str, float] = field(default_factory=dict)
    info: Mapping[str, Any] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        """True when the evaluation produced a finite objective."""
        return self.objective is not None and math.isfinite(self.objective)


def evaluate_safely(
    func: Callable[[Design], Evaluation | float], design: Mapping[str, float]
) -> Evaluation:
    """Call ``func(design)`` and always return an :class:`Evaluation`.

    ``func`` may return an :class:`Evaluation` or a bare number. An exception, or a NaN/inf
    objective, becomes a failed evaluation (``objective=None``) with the reason in
    ``info["error"]``: a failed flight is data for the optimiser, not a crash of the campaign.
    """
    d = dict(design)
    try:
        res = func(d)
    except Exception as exc:  # noqa: BLE001 - any model failure is a failed design
        return Evaluation(d, None, {}, {"error": f"{type(exc).__name__}: {exc}"})
    if isinstance(res, Evaluation):
        if res.objective is not None and not math.isfinite(res.objective):
            return replace(res, objective=None, info={**res.info, "error": "non-finite objective"})
        return res
    val = float(res)
    if not math.isfinite(val):
        return Evaluation(d, None, {}, {"error": f"non-finite objective {val!r}"})
    return Evaluation(d, val)


def failure_value(finite: Iterable[float]) -> float:
    """The objective given to failed evaluations: worst finite value + max(1, spread).

    Strictly worse than every finite objective, yet of the same magnitude, so it ranks
    failures last without wrecking the scaling of a surrogate model. With no finite objective
    it is :data:`FAILED_ALONE`.
    """
    arr = np.asarray(list(finite), dtype=float)
    if arr.size == 0:
        return FAILED_ALONE
    hi, lo = float(arr.max()), float(arr.min())
    return hi + max(1.0, hi - lo)


def objective_values(
    history: Sequence[Evaluation], failed: float | None = None
) -> NDArray[np.float64]:
    """Objective of each evaluation, failures replaced by ``failed`` or :func:`failure_value`."""
    finite = [e.objective for e in history if e.ok]
    fill = failure_value(finite) if failed is None else failed
    return np.array([e.objective if e.ok else fill for e in history], dtype=float)


def best_evaluation(history: Sequence[Evaluation]) -> Evaluation | None:
    """The evaluation with the lowest finite objective (earliest on ties), or ``None``."""
    best: Evaluation | None = None
    for e in history:
        if e.ok and (best is None or e.objective < best.objective):  # type: ignore[operator]
            best = e
    return best


class DesignIndex:
    """Exact lookup of designs already seen, by their quantised unit coordinates.

    Optimisers propose designs computed deterministically, and the service stores them as it
    got them, so a design that comes back in the history has bit-identical coordinates; the
    1e-9 quantisation only absorbs round-off from unit conversions.
    """

    def __init__(self, space: Space) -> None:
        self.space = space
        self._affine = [
            (v.name, v.low, 1.0 / ((v.high - v.low) * _KEY_RESOLUTION)) for v in space.free
        ]
        self._pos: dict[tuple[int, ...], int] = {}
        self._units: list[tuple[int, ...]] = []

    def key(self, design: Mapping[str, float]) -> tuple[int, ...]:
        """Hashable key of a design (its unit coordinates quantised to 1e-9)."""
        # Plain Python on purpose: this runs for every stored design on every proposal.
        return tuple([round((design[n] - lo) * inv) for n, lo, inv in self._affine])

    def add(self, design: Mapping[str, float], value: int = -1) -> tuple[int, ...]:
        """Record ``design`` with an integer payload (an index, or -1 for 'in flight').

        Returns the design's key. The first payload recorded for a key is kept.
        """
        k = self.key(design)
        if k not in self._pos:
            self._pos[k] = value
            self._units.append(k)
        return k

    def get(self, design: Mapping[str, float]) -> int | None:
        """The payload stored for ``design``, or ``None`` when it was never added."""
        return self._pos.get(self.key(design))

    def __contains__(self, design: Mapping[str, float]) -> bool:
        return self.key(design) in self._pos

    def min_distance(self, u: NDArray[np.float64]) -> float:
        """Smallest Euclidean distance (unit coordinates) from ``u`` to any stored design."""
        if not self._units:
            return math.inf
        units = np.asarray(self._units, dtype=float) * _KEY_RESOLUTION
        return float(np.min(np.linalg.norm(units - u, axis=1)))


def known_designs(
    space: Space, history: Sequence[Evaluation], pending: Sequence[Mapping[str, float]]
) -> tuple[DesignIndex, list[tuple[int, ...]]]:
    """What a ``propose`` call starts from: an index of the finished designs (payload: their
    position in ``history``) and the in-flight ones (payload −1), and each entry's key in that
    order (history, then pending)."""
    index = DesignIndex(space)
    keys = [index.add(e.design, i) for i, e in enumerate(history)]
    keys += [index.add(p, -1) for p in pending]
    return index, keys


def if_unseen(index: DesignIndex, design: Design, n: int) -> list[Design]:
    """``[design]`` to propose, or ``[]`` when no design is wanted or ``index`` already has it."""
    return [] if n <= 0 or design in index else [design]


def rng_for(seed: int, *tokens: int) -> np.random.Generator:
    """A generator seeded by ``seed`` and integer tokens (step index, climb number, ...).

    Every random choice an ask/tell optimiser makes is drawn from such a stream, keyed by what
    it is for rather than by how many numbers were drawn before, so replaying a history
    reproduces every choice exactly.
    """
    return np.random.default_rng([int(seed) & 0xFFFFFFFF, *(int(t) & 0xFFFFFFFF for t in tokens)])
