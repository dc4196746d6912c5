"""The step bounds (5.10)-(5.12) of :mod:`emuscl.scheme.timestep` on hand-built grids.

Three cells of air (V = 1 m^3/kg, P = 1 Pa, at rest) with star values set by hand at
the nodes; every expected step is computed here from the paper's formulas.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from emuscl import materials as mats
from emuscl.scheme.grid import (
    BC_TRANSMISSIVE, C_E, N_AVG_P, N_AVG_U_MINUS, N_AVG_U_PLUS, N_AVG_V_MINUS, N_AVG_V_PLUS,
    N_CM, N_CP, N_PGUESS, N_PS, N_PT, N_USM, N_USP, N_UTM, N_UTP, N_VM, N_VP, N_WM, N_WP,
    N_XM, N_XP, NI_VAC, build_grid,
)
from emuscl.scheme.timestep import (
    MAX_REDUCTIONS, STEP_RULE_PAPER, cfl_bound, choose_time_step,
)

CFL = 0.8
EPS = 1e-3


def air_cells(dm=(1.0, 1.0, 1.0)):
    """A grid of len(dm) air cells at rest, V = 1, P = 1; star values P* = 1, V* = 1,
    C* = 1 at every node, no rates; leading speeds W = 1 at both domain ends."""
    params = mats.pack([mats.LIBRARY["air"]])
    n = len(dm)
    grid = build_grid(params, np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int64),
                      np.array(dm), np.ones(n), np.zeros(n), None, np.ones(n), 0.0,
                      [BC_TRANSMISSIVE, BC_TRANSMISSIVE], [[0.0, 0.0]], [[0.0, 0.0]])
    g = grid.node_f
    g[N_PS] = 1.0
    g[N_VM] = g[N_VP] = 1.0
    g[N_CM] = g[N_CP] = 1.0
    g[N_WP, 0] = 1.0
    g[N_WM, n] = 1.0
    return grid


def step(grid, dt_nodes=math.inf):
    return choose_time_step(grid.params, grid.cell_f, grid.cell_i, grid.node_f, grid.node_i,
                            CFL, STEP_RULE_PAPER, dt_nodes, EPS, None, 0, 0)


def test_cfl_bound_is_5_10_for_one_slab_end():
    assert cfl_bound(1.0, CFL, STEP_RULE_PAPER, 2.0, 5.0) == CFL * 2.0 / (2.0 * 5.0)
    assert cfl_bound(0.01, CFL, STEP_RULE_PAPER, 2.0, 5.0) == 0.01  # a shorter step is kept
    assert cfl_bound(0.3, CFL, STEP_RULE_PAPER, 2.0, 0.0) == 0.3  # no wave: no bound


def test_5_10_takes_the_tighter_domain_end_and_the_nodes_bound():
    grid = air_cells(dm=(1.0, 1.0, 0.5))
    grid.node_f[N_WP, 0] = 2.0
    grid.node_f[N_WM, 3] = 4.0
    left, right = CFL * 1.0 / (2.0 * 2.0), CFL * 0.5 / (2.0 * 4.0)
    assert step(grid) == min(left, right) == right
    assert step(grid, dt_nodes=0.01) == 0.01  # the interior nodes' own (5.10) bound


def test_time_averages_5_1d_e_of_the_returned_step_are_stored():
    grid = air_cells()
    g = grid.node_f
    g[N_USM, 1] = g[N_USP, 1] = 0.25
    g[N_UTM, 1] = g[N_UTP, 1] = -2.0
    g[N_PT, 1] = 3.0
    g[N_CM, 1], g[N_CP, 1] = 2.0, 4.0
    dt = step(grid)
    assert dt == CFL / 2.0
    assert g[N_AVG_U_MINUS, 1] == g[N_AVG_U_PLUS, 1] == 0.25 + 0.5 * dt * -2.0
    assert g[N_AVG_P, 1] == 1.0 + 0.5 * dt * 3.0
    # V_t = -P_t / C*^2 on each side of the node
    assert g[N_AVG_V_MINUS, 1] == 1.0 - 0.5 * dt * 3.0 / 4.0
    assert g[N_AVG_V_PLUS, 1] == 1.0 - 0.5 * dt * 3.0 / 16.0
    # the next solve's Newton start: the GRP's P* at the end of the step (interior only)
    assert g[N_PGUESS, 1] == 1.0 + dt * 3.0
    assert np.isnan(g[N_PGUESS, 0]) and np.isnan(g[N_PGUESS, 3])


def test_5_11_a_slab_crushed_within_the_step_halves_it():
    """The middle slab's ends approach at 2 U: it keeps a positive width V + dt/dm (-2 U)
    only for dt < 1/(2 U) = 0.25; (5.10) gives 0.4, halved once."""
    grid = air_cells()
    U = 2.0
    g = grid.node_f
    g[N_USM, 1] = g[N_USP, 1] = U
    g[N_USM, 2] = g[N_USP, 2] = -U
    dt_cfl = CFL * 1.0 / 2.0
    assert 1.0 - 2.0 * U * dt_cfl <= 0.0 < 1.0 - 2.0 * U * 0.5 * dt_cfl
    assert step(grid) == 0.5 * dt_cfl


def test_5_11_a_gas_cell_keeps_a_positive_internal_energy():
    """A pressure jump of 100 across a cell accelerates it by dt/dm * 100: its kinetic
    energy exceeds E = 2.5 J/kg unless dt < sqrt(2 E)/100 (about 0.0224); the momentum
    update (5.1b) is u = -dt * 100 and the energy one (5.1c) leaves E unchanged here."""
    grid = air_cells()
    grid.node_f[N_PS, 2] = 101.0
    E = float(grid.cell_f[C_E, 1])
    limit = math.sqrt(2.0 * E) / 100.0
    dt = step(grid)
    halvings = math.ceil(math.log2((CFL / 2.0) / limit))
    assert dt == (CFL / 2.0) / 2.0 ** halvings
    assert dt < limit < 2.0 * dt


def test_5_12_a_closing_vacuum_sets_the_step_to_its_closing_time():
    """An open vacuum of width 0.1 m at node 2 closing at 2 m/s would close by more than
    eps/2 within (5.10)'s step: the step becomes the time at which its gap is -eps/4."""
    grid = air_cells()
    g = grid.node_f
    grid.node_i[NI_VAC, 2] = 1
    g[N_XP, 2] = g[N_XM, 2] + 0.1
    g[N_PS, 2] = 0.0
    g[N_USM, 2], g[N_USP, 2] = 1.0, -1.0
    gap = g[N_XP, 2] - g[N_XM, 2]
    dt = step(grid)
    assert dt == pytest.approx((gap - 0.25 * EPS) / 2.0, rel=1e-15)
    assert gap - 2.0 * dt == pytest.approx(0.25 * EPS, rel=1e-9)


def test_an_accelerating_closing_lands_on_its_target_gap():
    """Borders closing at 1 m/s and accelerating towards each other at 20 m/s^2: the gap
    g(s) = gap - s - 10 s^2 reaches eps/4 at s = (-1 + sqrt(1 + 40 (gap - eps/4)))/20;
    the step is that time and the gap after it is eps/4 (the estimate from the mean
    closing speed over the CFL step lands at 0.14 m, where the next step cuts again)."""
    grid = air_cells()
    g = grid.node_f
    grid.node_i[NI_VAC, 2] = 1
    g[N_XP, 2] = g[N_XM, 2] + 0.2
    g[N_PS, 2] = 0.0
    g[N_USM, 2], g[N_USP, 2] = 0.5, -0.5
    g[N_UTM, 2], g[N_UTP, 2] = 10.0, -10.0
    gap = g[N_XP, 2] - g[N_XM, 2]
    exact = (-1.0 + math.sqrt(1.0 + 40.0 * (gap - 0.25 * EPS))) / 20.0
    dt = step(grid)
    assert dt == pytest.approx(exact, rel=1e-12)
    assert gap - dt - 10.0 * dt * dt == pytest.approx(0.25 * EPS, rel=1e-9)


def test_a_vacuum_closing_by_less_than_half_epsilon_keeps_the_step():
    grid = air_cells()
    g = grid.node_f
    grid.node_i[NI_VAC, 2] = 1
    g[N_XP, 2] = g[N_XM, 2] + 0.8 - 0.4 * EPS  # closes by 0.4 eps within dt = 0.4
    g[N_PS, 2] = 0.0
    g[N_USM, 2], g[N_USP, 2] = 1.0, -1.0
    assert step(grid) == CFL / 2.0


def test_an_impossible_step_is_returned_negative():
    """A slab that every positive step crushes: MAX_REDUCTIONS halvings, then -dt."""
    grid = air_cells()
    g = grid.node_f
    g[N_USM, 1] = g[N_USP, 1] = math.inf
    dt = step(grid)
    assert dt == -(CFL / 2.0) / 2.0 ** MAX_REDUCTIONS
