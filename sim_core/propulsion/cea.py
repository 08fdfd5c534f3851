"""Chamber thermochemistry tables from NASA CEA (through rocketcea), cached on disk.

The combustion chamber state depends only on the propellant pair, the chamber pressure and the
mixture ratio, not on the nozzle (docs/architecture.md §3.1), so one table per propellant pair
over chamber pressure × mixture ratio serves every run and every dispersed nozzle. The nozzle is
then computed with the isentropic relations (``nozzle.py``, thesis Eq. 3.41–3.47).

What is tabulated (all at the chamber station of CEA's infinite-area-combustor rocket problem,
equilibrium composition):

* ``temperature_k``: adiabatic flame temperature T_c [K].
* ``gamma``: CEA's equilibrium isentropic exponent γ_s = (∂ln P/∂ln ρ)_s in the chamber, the value
  ``CEA_Obj.get_Chamber_MolWt_gamma`` returns. Because it carries the composition shift with
  pressure, a constant-γ_s isentropic expansion approximates CEA's *shifting-equilibrium*
  nozzle: the c* it implies agrees with CEA's to ~0.02 % and the Isp to < 1 % for area ratios up to
  ~15 at 2–3 MPa (see the tests).
* ``gamma_frozen``: c_p/c_v of the frozen chamber mixture, for a frozen-expansion model (a
  constant-γ_frozen expansion tracks CEA's frozen-at-chamber Isp instead).
* ``molecular_weight`` [kg/kmol] (CEA's M = 1/n: mixture mass per mole of gas, so p = ρRT holds
  for the whole mixture) and ``gas_constant`` R = R_u/M [J/(kg·K)].
* ``cstar_mps``: CEA's characteristic velocity c* [m/s] (equilibrium throat).

Grids: chamber pressure log-spaced, mixture ratio (oxidiser/fuel mass ratio) linear; both uniform,
so the numba kernel :func:`interp_chamber` finds its cell arithmetically (no search). Bilinear
interpolation in (ln P_c, MR); outside the grid the value is clamped to the edge.

Accuracy of the default 25 × 61 grid against direct CEA runs (LOX/RP-1): ≤ 0.05 % over MR 1.6–3.6
(median 0.002 %); where solid carbon appears (MR ≲ 1.3) the properties have kinks and bilinear
interpolation errs by up to ~0.5 %.

Cache: ``$KARMAN_HOME/cache/cea/`` (``<repository>/var/cache/cea/`` when ``KARMAN_HOME`` is not set)
or the directory the caller gives; one ``.npz`` per propellant pair and grid, written atomically so
concurrent workers never read a half-written file.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import math
import os
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numba import njit

PSI_PA = 6894.757293168  # 1 lbf/in² in Pa (exact by definition of lbf and inch)
FT_M = 0.3048  # 1 ft in m (exact)
R_UNIVERSAL = 8314.462618  # J/(kmol·K), CODATA 2018
RANKINE_PER_KELVIN = 1.8

# Layers of CeaTable.props, the stacked array the kernel reads.
PROP_T = 0
PROP_GAMMA = 1
PROP_R = 2
PROP_CSTAR = 3
N_PROPS = 4

_TABLE_FORMAT = 1  # bump when the tabulated quantities or their meaning change
# Arrays stored per table (and in the .npz), each (n_pc, n_mr).
_ARRAYS = ("temperature_k", "gamma", "molecular_weight", "cstar_mps", "gamma_frozen")

# Short names people use that rocketcea spells differently.
_ALIASES = {"IPA": "Isopropanol", "METHANE": "CH4", "LCH4": "CH4", "KEROSENE": "Kerosene"}


@dataclass(frozen=True, eq=False)
class CeaTable:
    """Chamber properties on a (chamber pressure × mixture ratio) grid; arrays are (n_pc, n_mr)."""

    ox: str
    fuel: str
    pc_grid_pa: np.ndarray
    mr_grid: np.ndarray
    temperature_k: np.ndarray
    gamma: np.ndarray
    molecular_weight: np.ndarray
    cstar_mps: np.ndarray
    gamma_frozen: np.ndarray
    cache_path: Path | None = None
    gas_constant: np.ndarray = field(init=False)
    props: np.ndarray = field(init=False)  # (N_PROPS, n_pc, n_mr), layers PROP_*

    def __post_init__(self) -> None:
        r_gas = R_UNIVERSAL / self.molecular_weight
        object.__setattr__(self, "gas_constant", r_gas)
        stacked = np.stack([self.temperature_k, self.gamma, r_gas, self.cstar_mps])
        object.__setattr__(self, "props", np.ascontiguousarray(stacked, dtype=np.float64))
        # One table is shared by every run in a process: make it impossible to edit by accident.
        for name in (*_ARRAYS, "pc_grid_pa", "mr_grid", "gas_constant", "props"):
            getattr(self, name).flags.writeable = False

    def contains(self, pc: float, mr: float) -> bool:
        """True when (pc [Pa], mr [-]) lies inside the tabulated grid (no clamping needed)."""
        return bool(
            self.pc_grid_pa[0] <= pc <= self.pc_grid_pa[-1]
            and self.mr_grid[0] <= mr <= self.mr_grid[-1]
        )


@dataclass(frozen=True)
class ChamberProperties:
    """Chamber state at one (P_c, MR): T [K], γ [-], R [J/(kg·K)], c* [m/s]."""

    temperature_k: float
    gamma: float
    gas_constant: float
    cstar_mps: float


# --------------------------------------------------------------------------- propellant names


def _rocketcea_cards() -> tuple[dict, dict]:
    # rocketcea prints its home directory on import; keep library output quiet.
    with contextlib.redirect_stdout(io.StringIO()):
        from rocketcea.input_cards import fuelCards, oxCards
    return oxCards, fuelCards


def _rocketcea_spelling(name: str) -> str:
    """Apply rocketcea's own renaming ('-' and '+' become '_', 'X(G)' becomes 'GX')."""
    name = _ALIASES.get(name.strip().upper(), name.strip())
    name = name.replace("(g)", "(G)").replace("-", "_").replace("+", "_")
    if name.endswith("(G)"):
        name = "G" + name[:-3]
    return name


def valid_propellants() -> tuple[list[str], list[str]]:
    """Names rocketcea knows, as (oxidisers, fuels), from its propellant cards."""
    ox_cards, fuel_cards = _rocketcea_cards()
    return sorted(ox_cards, key=str.upper), sorted(fuel_cards, key=str.upper)


def _check_propellant(name: str, role: str) -> str:
    """Return rocketcea's spelling of ``name`` or raise ValueError listing the valid names."""
    with contextlib.redirect_stdout(io.StringIO()):
        from rocketcea import blends
    ox_cards, fuel_cards = _rocketcea_cards()
    spelled = _rocketcea_spelling(name)
    if role == "oxidizer":
        cards = ox_cards
        # Parametric blends rocketcea builds on the fly (e.g. MON25, FLOX70, Peroxide95).
        ok = (
            spelled in cards
            or blends.isMON_Ox_Blend(spelled)
            or blends.isFLOX_Ox_Blend(spelled)
            or blends.isAPeroxide_Blend(spelled)
        )
        blend_hint = "MONxx, FLOXxx, Peroxidexx"
    else:
        cards = fuel_cards
        ok = spelled in cards or blends.isAnMMH_N2H4_Blend(spelled)
        blend_hint = "Mxx (MMH/N2H4)"
    if not ok:
        names = ", ".join(sorted(cards, key=str.upper))
        aliases = ", ".join(f"{k}->{v}" for k, v in _ALIASES.items())
        raise ValueError(
            f"unknown {role} {name!r} for CEA. Valid {role}s: {names}; blends: {blend_hint}; "
            f"aliases: {aliases}. ('-' is read as '_', so 'RP-1' is 'RP_1'.)"
        )
    return spelled


# --------------------------------------------------------------------------- cache


def default_cache_dir() -> Path:
    """``$KARMAN_HOME/cache/cea`` or, without KARMAN_HOME, ``<repository>/var/cache/cea``."""
    home = os.environ.get("KARMAN_HOME")
    base = Path(home) if home else Path(__file__).resolve().parents[2] / "var"
    return base.resolve() / "cache" / "cea"


def _cache_key(ox: str, fuel: str, pc_grid: np.ndarray, mr_grid: np.ndarray) -> str:
    import rocketcea

    text = "|".join(
        [
            f"format={_TABLE_FORMAT}",
            f"rocketcea={getattr(rocketcea, '__version__', '?')}",
            f"ox={ox}",
            f"fuel={fuel}",
            "pc=" + ",".join(f"{v:.9e}" for v in pc_grid),
            "mr=" + ",".join(f"{v:.9e}" for v in mr_grid),
        ]
    )
    return text


def _cache_file(cache_dir: Path, ox: str, fuel: str, key: str) -> Path:
    digest = hashlib.sha1(key.encode()).hexdigest()[:16]
    safe = "".join(c if c.isalnum() or c == "_" else "_" for c in f"{ox}__{fuel}")
    return cache_dir / f"{safe}__{digest}.npz"


def _load(path: Path, key: str) -> dict[str, np.ndarray] | None:
    try:
        with np.load(path, allow_pickle=False) as data:
            if str(data["key"]) != key:  # hash collision or stale format: rebuild
                return None
            return {name: np.array(data[name]) for name in _ARRAYS}
    except (OSError, KeyError, ValueError):
        return None


def _save(path: Path, key: str, arrays: dict[str, np.ndarray]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.tmp.npz")
    np.savez(tmp, key=np.array(key), **arrays)
    os.replace(tmp, path)  # atomic: readers see the old file or the whole new one


# --------------------------------------------------------------------------- build


def _build(ox: str, fuel: str, pc_grid: np.ndarray, mr_grid: np.ndarray) -> dict[str, np.ndarray]:
    """Run CEA at every grid point (two CEA runs per point, ~0.2 ms each)."""
    with contextlib.redirect_stdout(io.StringIO()):
        from rocketcea.cea_obj import CEA_Obj

        cea = CEA_Obj(oxName=ox, fuelName=fuel)
    shape = (pc_grid.size, mr_grid.size)
    out = {name: np.empty(shape) for name in _ARRAYS}
    for i, pc in enumerate(pc_grid):
        pc_psia = pc / PSI_PA
        for j, mr in enumerate(mr_grid):
            # Chamber values do not depend on eps; eps=2 is what rocketcea uses for get_Cstar.
            _, cstar_fps, tc_r, mw, gam = cea.get_IvacCstrTc_ChmMwGam(Pc=pc_psia, MR=mr, eps=2.0)
            cp_frozen = cea.get_Chamber_Cp(Pc=pc_psia, MR=mr, eps=2.0, frozen=1) * 4184.0
            r_gas = R_UNIVERSAL / mw
            out["temperature_k"][i, j] = tc_r / RANKINE_PER_KELVIN
            out["gamma"][i, j] = gam
            out["molecular_weight"][i, j] = mw  # lbm/lbmol == kg/kmol
            out["cstar_mps"][i, j] = cstar_fps * FT_M
            out["gamma_frozen"][i, j] = cp_frozen / (cp_frozen - r_gas)
    bad = ~(
        (out["temperature_k"] > 0.0) & (out["cstar_mps"] > 0.0) & (out["gamma"] > 1.0)
    ) | ~np.isfinite(out["gamma_frozen"])
    if bad.any():
        i, j = np.argwhere(bad)[0]
        raise RuntimeError(
            f"CEA failed for {ox}/{fuel} at Pc={pc_grid[i]:.4g} Pa, MR={mr_grid[j]:.4g} "
            f"({int(bad.sum())} grid points); narrow the grid"
        )
    return out


_TABLES: dict[tuple[str, str], CeaTable] = {}  # (cache folder, key) → table, in this process


def cea_table(
    ox: str,
    fuel: str,
    pc_range_pa: tuple[float, float] = (2.0e5, 1.0e7),
    mr_range: tuple[float, float] = (1.0, 4.0),
    n_pc: int = 25,
    n_mr: int = 61,
    cache_dir: str | Path | None = None,
) -> CeaTable:
    """Chamber property table for a propellant pair, from the disk cache or built with CEA.

    ``ox``/``fuel`` are rocketcea propellant names (e.g. "LOX", "N2O", "RP-1", "Ethanol", "CH4");
    unknown names raise ValueError listing the valid ones. The chamber-pressure grid [Pa] is
    log-spaced over ``pc_range_pa`` with ``n_pc`` points, the mixture-ratio (O/F by mass) grid
    linear over ``mr_range`` with ``n_mr`` points. The build (NASA CEA, Gordon & McBride 1994, via
    rocketcea) takes well under a second for the default 25 × 61 grid.
    """
    ox_name = _check_propellant(ox, "oxidizer")
    fuel_name = _check_propellant(fuel, "fuel")
    if not (0.0 < pc_range_pa[0] < pc_range_pa[1]) or not (0.0 < mr_range[0] < mr_range[1]):
        raise ValueError(f"need 0 < lo < hi for pc_range_pa={pc_range_pa}, mr_range={mr_range}")
    if n_pc < 2 or n_mr < 2:
        raise ValueError("n_pc and n_mr must be at least 2")
    pc_grid = np.exp(np.linspace(math.log(pc_range_pa[0]), math.log(pc_range_pa[1]), n_pc))
    mr_grid = np.linspace(float(mr_range[0]), float(mr_range[1]), n_mr)

    directory = Path(cache_dir) if cache_dir is not None else default_cache_dir()
    key = _cache_key(ox_name, fuel_name, pc_grid, mr_grid)
    memo = _TABLES.get((str(directory), key))
    if memo is not None:  # every dispersed run of a campaign asks again: ~1 ms of file read saved
        return memo
    path = _cache_file(directory, ox_name, fuel_name, key)
    arrays = _load(path, key) if path.exists() else None
    if arrays is None:
        arrays = _build(ox_name, fuel_name, pc_grid, mr_grid)
        try:
            _save(path, key, arrays)
        except OSError as exc:  # read-only cache: the table is still good, only not kept
            warnings.warn(f"could not cache CEA table in {directory}: {exc}", stacklevel=2)
            path = None
    table = CeaTable(
        ox=ox_name, fuel=fuel_name, pc_grid_pa=pc_grid, mr_grid=mr_grid, cache_path=path, **arrays
    )
    for array in (pc_grid, mr_grid, *arrays.values()):
        array.setflags(write=False)  # shared by every caller from now on
    if len(_TABLES) >= 16:
        _TABLES.pop(next(iter(_TABLES)))
    _TABLES[(str(directory), key)] = table
    return table


# --------------------------------------------------------------------------- interpolation


@njit(cache=True)
def _cell(x: float, x0: float, x1: float, n: int) -> tuple[int, float]:
    """Cell index and fraction on a uniform grid of n points from x0 to x1, clamped."""
    u = (x - x0) / (x1 - x0) * (n - 1)
    if u <= 0.0:
        return 0, 0.0
    if u >= n - 1:
        return n - 2, 1.0
    i = int(u)
    if i > n - 2:
        i = n - 2
    return i, u - i


@njit(cache=True)
def _bilinear(props: np.ndarray, k: int, i: int, j: int, a: float, b: float) -> float:
    return (1.0 - b) * ((1.0 - a) * props[k, i, j] + a * props[k, i + 1, j]) + b * (
        (1.0 - a) * props[k, i, j + 1] + a * props[k, i + 1, j + 1]
    )


@njit(cache=True)
def interp_chamber(
    pc_grid: np.ndarray, mr_grid: np.ndarray, props: np.ndarray, pc: float, mr: float
) -> tuple[float, float, float, float]:
    """Bilinear interpolation in (ln P_c, MR) of ``CeaTable.props``.

    pc [Pa], mr [-] (O/F mass ratio); returns (T_c [K], γ [-], R [J/(kg·K)], c* [m/s]).
    Points outside the grid take the edge value (clamped), so a root-finder probing far
    off-design never sees NaN; check ``CeaTable.contains`` where that matters.
    """
    n_pc = pc_grid.shape[0]
    n_mr = mr_grid.shape[0]
    lp = math.log(pc) if pc > 0.0 else -1.0e300
    i, a = _cell(lp, math.log(pc_grid[0]), math.log(pc_grid[n_pc - 1]), n_pc)
    j, b = _cell(mr, mr_grid[0], mr_grid[n_mr - 1], n_mr)
    return (
        _bilinear(props, PROP_T, i, j, a, b),
        _bilinear(props, PROP_GAMMA, i, j, a, b),
        _bilinear(props, PROP_R, i, j, a, b),
        _bilinear(props, PROP_CSTAR, i, j, a, b),
    )


def chamber_properties(table: CeaTable, pc: float, mr: float) -> ChamberProperties:
    """Chamber state at chamber pressure ``pc`` [Pa] and mixture ratio ``mr`` [-] from ``table``.

    Raises ValueError outside the tabulated grid (the kernel clamps instead).
    """
    if not table.contains(pc, mr):
        raise ValueError(
            f"Pc={pc:.4g} Pa, MR={mr:.4g} outside the CEA table "
            f"(Pc {table.pc_grid_pa[0]:.4g}..{table.pc_grid_pa[-1]:.4g} Pa, "
            f"MR {table.mr_grid[0]:.4g}..{table.mr_grid[-1]:.4g})"
        )
    t, g, r, c = interp_chamber(table.pc_grid_pa, table.mr_grid, table.props, float(pc), float(mr))
    return ChamberProperties(float(t), float(g), float(r), float(c))
