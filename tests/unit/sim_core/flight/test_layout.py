"""The flat arrays' layouts (sim_core/flight/layout.py and the engine's) are consistent: every
slot has one name, blocks neither overlap nor leave gaps, sizes match what the code builds, and
a model in the wrong shape is refused instead of flown."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from karman_testlib import REPO

from sim_core import load_vehicle
from sim_core.atmosphere import environment as envmod
from sim_core.flight import layout as L
from sim_core.flight import phases
from sim_core.flight.dynamics import rhs
from sim_core.flight.simulate import _PAR_UNSET, Prepared, check_par_filled, prepare
from sim_core.propulsion import cea, engine, feed, tanks


def _constants(module, prefix: str, exclude: tuple[str, ...] = ()) -> dict[str, int]:
    return {
        k: v
        for k, v in vars(module).items()
        if k.startswith(prefix) and type(v) is int and k not in exclude
    }


def _named(module, names: str) -> dict[str, int]:
    """The module's constants listed (space-separated) in ``names``."""
    return {k: getattr(module, k) for k in names.split()}


def _assert_slots(names: dict[str, int], size: int) -> None:
    """The names cover 0 … size − 1, each slot exactly once."""
    values = sorted(names.values())
    assert values == list(range(size)), names


@pytest.fixture(scope="module")
def preps():
    return {
        name: prepare(load_vehicle(REPO / "vehicles" / f"{name}.json"))
        for name in ("hpr-example", "osu-karman")
    }


def test_state_vector():
    rigid = _named(L, "X Y Z VX VY VZ Q0 Q1 Q2 Q3 WX WY WZ")
    _assert_slots(rigid, L.N_RIGID)
    eng = _constants(L, "Y_")
    assert len(eng) == L.N_ENGINE_STATES
    assert sorted(eng.values()) == list(range(L.N_RIGID, L.N_STATE))
    assert L.N_STATE == L.N_RIGID + L.N_ENGINE_STATES == 20
    # The engine module re-exports the same indices (other code imports them from there).
    for k, v in eng.items():
        assert getattr(engine, k) == v
    assert engine.N_ENGINE_STATES == L.N_ENGINE_STATES


def test_state_groups_tile_the_state_vector():
    groups = [
        (L.POS0, L.POS1),
        (L.VEL0, L.VEL1),
        (L.ATT0, L.ATT1),
        (L.RATE0, L.RATE1),
        (L.ENG0, L.ENG1),
    ]
    assert groups[0][0] == 0 and groups[-1][1] == L.N_STATE
    for (_, end), (start, _) in zip(groups, groups[1:], strict=False):
        assert end == start
    assert (L.POS0, L.POS1) == (L.X, L.Z + 1)
    assert (L.VEL0, L.VEL1) == (L.VX, L.VZ + 1)
    assert (L.ATT0, L.ATT1) == (L.Q0, L.Q3 + 1)
    assert (L.RATE0, L.RATE1) == (L.WX, L.WZ + 1)
    assert (L.ENG0, L.ENG1) == (L.N_RIGID, L.N_STATE)


def test_par_slots_unique_contiguous_crossflow_block_last():
    names = _constants(L, "P_", exclude=("P_CF_RATIO",))
    _assert_slots(names, L.P_CF_RATIO)
    assert L.N_PAR == L.P_CF_RATIO + L.N_CF_MACH
    assert L.slot_names("P_", L.P_CF_RATIO) == tuple(sorted(names, key=names.get))


def test_prepare_fills_every_par_slot(preps):
    for prep in preps.values():
        check_par_filled(prep.par)  # prepare already did; again on the finished vector
        assert np.all(np.isfinite(prep.par))


def test_an_unset_par_slot_is_named():
    par = np.zeros(L.N_PAR)
    par[L.P_XCF] = _PAR_UNSET
    par[L.P_CF_RATIO + 2] = _PAR_UNSET
    with pytest.raises(RuntimeError, match=r"P_XCF, P_CF_RATIO \+ 2"):
        check_par_filled(par)


def test_table_columns():
    _assert_slots(_constants(L, "A_"), L.N_AERO)
    _assert_slots(_constants(L, "M_"), L.N_MASS)
    _assert_slots(_constants(L, "C_"), L.N_CHUTE_COLS)
    assert {L.TRIG_APOGEE, L.TRIG_ALTITUDE} == {0, 1}
    env = _named(L, "ENV_T ENV_P ENV_RHO ENV_A ENV_WE ENV_WN ENV_WU")
    _assert_slots(env, L.N_ATM)
    assert L.N_ATM == envmod.N_COLS


def test_table_shapes(preps):
    for prep in preps.values():
        assert prep.y0.shape == (L.N_STATE,)
        assert prep.par.shape == (L.N_PAR,)
        assert prep.aero.shape == (prep.par[L.P_NMACH], L.N_AERO)
        assert prep.cd.shape == (2, prep.par[L.P_NALT_CD], prep.par[L.P_NMACH])
        assert prep.mtab.shape == (prep.par[L.P_NTHRUST], L.N_MASS)
        assert prep.atm.shape == (prep.par[L.P_N1] + prep.par[L.P_N2], L.N_ATM)
        assert prep.chutes.shape == (max(prep.par[L.P_NCHUTE], 1), L.N_CHUTE_COLS)
        assert prep.eng.shape == (engine.N_ENG,)
        assert prep.lines.shape == (2, feed.LINE_N_PARAMS)
        assert prep.tanks.shape[::2] == (2, engine.N_TANK_COLS)
        assert prep.cea.shape[0] == cea.N_PROPS


def test_work_blocks_tile_the_scratch_array():
    starts = {k: v for k, v in _constants(L, "W_").items() if not k.endswith("_N")}
    blocks = sorted((v, getattr(L, k + "_N"), k) for k, v in starts.items())
    end = 0
    for start, size, name in blocks:
        assert start == end, f"{name} starts at {start}, the block before ends at {end}"
        assert size > 0
        end = start + size
    assert end == L.WORK_SIZE
    assert L.W_ENV_N == L.N_ATM and L.W_MASS_N == L.N_MASS and L.W_AERO_N == L.N_AERO
    # The engine's blocks hold the engine's layouts.
    assert L.W_CHAMBER_N == engine.N_SOLVER_WORK
    assert L.W_ENGINE_N == engine.N_EA
    assert L.W_LIQUID_N == engine.N_TANK_COLS == tanks.T_SURFACE + 1


def test_engine_layouts():
    _assert_slots(_constants(engine, "E_"), engine.N_ENG)
    _assert_slots(_constants(engine, "EA_"), engine.N_EA)
    _assert_slots(_constants(engine, "SW_"), engine.N_SOLVER_WORK)
    _assert_slots(_constants(engine, "LMP_"), engine.N_LMP)
    assert {engine.PROP_OX, engine.PROP_FU} == {0, 1}
    # liquid_mass_properties writes into the mass row from M_MASS on, in the same order.
    for k in ("MASS", "CG", "IXX", "IYY"):
        assert L.M_MASS + getattr(engine, "LMP_" + k) == getattr(L, "M_" + k)


def test_aux_slots():
    names = _constants(L, "X_")
    _assert_slots(names, L.N_AUX)
    assert len(L.slot_names("X_", L.N_AUX)) == L.N_AUX


def test_phases_events_status():
    assert len(L.PHASE_NAMES) == L.N_PHASES
    _assert_slots(_named(L, "RAIL POWERED COAST DROGUE MAIN LANDED"), L.N_PHASES)
    assert len(L.EVENT_NAMES) == L.N_EVENTS == len(set(L.EVENT_NAMES))
    _assert_slots(_constants(L, "E_"), L.N_EVENTS)
    codes = {k: getattr(L, k) for k in ("OK",) + tuple(_constants(L, "ERR_"))}
    _assert_slots(codes, L.N_STATUS)
    assert len(L.STATUS_NAMES) == L.N_STATUS == len(set(L.STATUS_NAMES))


def test_phase_state_and_event_slots():
    ph = {k: v for k, v in _constants(phases, "PH_").items() if k != "PH_SIZE"}
    assert sorted(ph.values()) == list(range(phases.MAX_CHUTES, phases.PH_SIZE))
    slots = _constants(phases, "SLOT_")
    values = sorted(slots.values())
    # SLOT_CHUTE0 names the first of MAX_CHUTES slots; the others fill the rest once each.
    chutes = list(range(phases.SLOT_CHUTE0, phases.SLOT_CHUTE0 + phases.MAX_CHUTES))
    assert sorted(set(values) | set(chutes)) == list(range(phases.N_EVENT_SLOTS))
    assert len(values) + phases.MAX_CHUTES - 1 == phases.N_EVENT_SLOTS
    assert phases.SLOT_IMPACT == phases.N_EVENT_SLOTS - 1


def test_model_is_the_named_tuple_prepared_builds(preps):
    fields = L.FlightModel._fields
    assert fields == (
        "par",
        "aero",
        "cd",
        "mtab",
        "atm",
        "chutes",
        "eng",
        "lines",
        "tanks",
        "cea",
    )
    prepared_fields = {f.name for f in dataclasses.fields(Prepared)}
    assert set(fields) <= prepared_fields
    for prep in preps.values():
        model = prep.model
        assert type(model) is L.FlightModel
        for name in fields:
            assert getattr(model, name) is getattr(prep, name), name


def test_a_plain_tuple_model_is_refused(preps):
    """The compiled code reads the model by name: the same arrays as a plain tuple (which could
    be in any order) do not compile, so they cannot fly with the wrong table."""
    prep = preps["hpr-example"]
    y = prep.y0.copy()
    args = (np.zeros(L.N_STATE), np.zeros(L.N_AUX), np.zeros(L.WORK_SIZE))
    rhs(0.1, y, L.RAIL, np.full(phases.PH_SIZE, -1.0), prep.model, *args)  # the named tuple flies
    with pytest.raises(Exception, match="par"):
        rhs(0.1, y, L.RAIL, np.full(phases.PH_SIZE, -1.0), tuple(prep.model), *args)
