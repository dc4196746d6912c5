"""The planar loops of a grid without gravity (and, for the slopes, without
Mie-Grueneisen cells) are copies that skip rows such grids do not need
(docs/kernels.md, "Planar loops"): they must give bitwise what the general planar loops
give, and the grid's gravity flag must say whether any cell has gravity."""

from __future__ import annotations

import copy
import importlib.util
from pathlib import Path

import numpy as np
import pytest

from emuscl.deck import Deck
from emuscl.scheme.driver import StepSettings, advance_to
from emuscl.scheme.grid import BK_GRAVITY, C_HG
from emuscl.scheme.timestep import STEP_RULES
from emuscl.simulation import Setup

_spec = importlib.util.spec_from_file_location(
    "make_planar_digests", Path(__file__).parent / "data" / "make_planar_digests.py")
digests = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(digests)

#: Decks of the planar digests: a gas-only one (every plain loop) and one with solids.
DECKS = ("sod_order2", "steel_spall")


def _run(data, force_general):
    problem = Deck.from_dict(data)
    grid = Setup(problem).grid
    assert grid.bc_kind[BK_GRAVITY] == 0 and not grid.cell_f[C_HG].any()
    if force_general:
        grid.bc_kind[BK_GRAVITY] = 1  # C_HG stays 0: the general loops, same numbers
    settings = StepSettings(cfl=problem.cfl, order=problem.order,
                            vacuum_epsilon=problem.vacuum_epsilon,
                            step_rule=STEP_RULES[problem.step_rule])
    chunk, steps = advance_to(grid, problem.t_end, settings)
    assert chunk.status == 0
    return grid, steps


@pytest.mark.parametrize("name", DECKS)
def test_plain_loops_match_the_general_ones_bitwise(name):
    plain, steps_plain = _run(digests.DECKS[name], False)
    general, steps_general = _run(digests.DECKS[name], True)
    assert steps_plain == steps_general
    for a, b in ((plain.cell_f, general.cell_f), (plain.node_f, general.node_f),
                 (plain.node_i, general.node_i)):
        assert a.tobytes() == b.tobytes()


def test_gravity_flag_follows_the_deck():
    data = copy.deepcopy(digests.DECKS["sod_order2"])
    assert Setup(Deck.from_dict(data)).grid.bc_kind[BK_GRAVITY] == 0
    data.setdefault("run", {})["gravity"] = -9.81
    grid = Setup(Deck.from_dict(data)).grid
    assert grid.bc_kind[BK_GRAVITY] == 1 and np.all(grid.cell_f[C_HG] < 0.0)
