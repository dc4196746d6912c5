"""Velocity and pressure boundaries (:mod:`emuscl.scheme.boundary`) run through
:class:`~emuscl.simulation.Simulation` against exact solutions from ``riemann.solve``.

A piston moving at u_p into material at rest drives the same shock as the symmetric
collision of (rho, 2 u_p, p) with (rho, 0, p) (the mirror image about the piston): its
star state is (p*, u_p) and its Lagrangian speed W puts the shock at x = W t / rho in
the undisturbed material. A pressure boundary held at that p* must drive the same shock.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from emuscl import materials as mats
from emuscl.deck import parse_deck
from emuscl.riemann.solution import solve
from emuscl.scheme.grid import (
    C_P, C_U, C_V, CAUSE_RIEMANN, EVENT_OPEN, N_PS, N_USM, N_USP, N_XM, N_XP, NI_VAC,
)
from emuscl.simulation import Simulation

ROOT = Path(__file__).resolve().parents[1]
CELLS = 400
T_END_FRACTION = 0.6  # of the time the shock needs to cross the slab

DECK = """
title = "boundary test"
[run]
t_end = {t_end!r}
cfl = 0.8
[boundary]
left = {{ type = "{kind}", value = {value!r} }}
right = {{ type = "transmissive" }}
[[layers]]
material = "{material}"
x = [0.0, 1.0]
cells = {cells}
state = {{ {state} }}
"""

# material, deck state of the undisturbed material, its density, its pressure, piston u
CASES = {
    "air": ("air", "rho = 1.0, u = 0.0, p = 1.0e5", 1.0, 1.0e5, 150.0),
    "water": ("water", "u = 0.0, p = 1.0e5", None, 1.0e5, 50.0),
}


def exact_piston(name):
    """(density at rest or None, p*, u_p, W) of the piston shock from riemann.solve."""
    material, _, rho, p0, u_p = CASES[name]
    state = {"u": 0.0, "p": p0} if rho is None else {"rho": rho, "u": 0.0, "p": p0}
    moving = dict(state, u=2.0 * u_p)
    exact = solve((mats.LIBRARY[material], moving), (mats.LIBRARY[material], state))
    assert exact.u_star == pytest.approx(u_p, rel=1e-12)
    (shock,) = [w for w in exact.waves if w["side"] == "right"]
    assert shock["kind"] == "shock"
    return rho, exact.p_star, u_p, shock["speed"]


def rest_density(name):
    """The undisturbed density (water: its Tait density at p0, as the deck resolves it)."""
    rho = CASES[name][2]
    if rho is None:
        text = DECK.format(t_end=1e-6, kind="wall", value=0.0, material=CASES[name][0],
                           cells=4, state=CASES[name][1]).replace(", value = 0.0", "")
        rho = 1.0 / float(Simulation(parse_deck(text, "rest.toml", ROOT)).grid.cell_f[C_V, 0])
    return rho


def run(name, kind, value, t_end):
    material, state, *_ = CASES[name]
    text = DECK.format(t_end=t_end, kind=kind, value=float(value), material=material,
                       cells=CELLS, state=state)
    sim = Simulation(parse_deck(text, f"{kind}.toml", ROOT))
    sim.run(None, progress=False)
    return sim


def cell_centres(grid):
    return 0.5 * (grid.node_f[N_XP, :-1] + grid.node_f[N_XM, 1:])


def shock_position(grid, p0, p_star):
    """Where the pressure crosses the middle of the jump (first from the right)."""
    x = cell_centres(grid)
    p = grid.cell_f[C_P]
    above = np.nonzero(p > 0.5 * (p0 + p_star))[0]
    k = above[-1]
    frac = (p[k] - 0.5 * (p0 + p_star)) / (p[k] - p[k + 1])
    return x[k] + frac * (x[k + 1] - x[k])


def check_shock(sim, name, t_end):
    _, p_star, u_p, W = exact_piston(name)
    rho = rest_density(name)
    p0 = CASES[name][3]
    g = sim.grid
    x_shock = shock_position(g, p0, p_star)
    assert x_shock == pytest.approx(W * t_end / rho, rel=0.01)
    x = cell_centres(g)
    plateau = (x > g.node_f[N_XP, 0] + 0.2 * (x_shock - g.node_f[N_XP, 0])) & (x < 0.8 * x_shock)
    assert plateau.sum() > 20
    assert np.median(g.cell_f[C_P][plateau]) == pytest.approx(p_star, rel=2e-3)
    assert np.median(g.cell_f[C_U][plateau]) == pytest.approx(u_p, rel=2e-3)
    return p_star, u_p


@pytest.mark.parametrize("name", sorted(CASES))
def test_velocity_boundary_drives_the_exact_piston_shock(name):
    _, p_star, u_p, W = exact_piston(name)
    t_end = T_END_FRACTION * rest_density(name) / W
    sim = run(name, "velocity", u_p, t_end)
    check_shock(sim, name, t_end)
    g = sim.grid
    # the boundary node moves with the piston, exactly at its velocity
    assert g.node_f[N_USP, 0] == u_p and g.node_f[N_USM, 0] == u_p
    assert g.node_f[N_XP, 0] == pytest.approx(u_p * t_end, rel=1e-12)
    assert g.node_i[NI_VAC, 0] == 0


@pytest.mark.parametrize("name", sorted(CASES))
def test_pressure_boundary_at_the_piston_pressure_drives_the_same_shock(name):
    _, p_star, u_p, W = exact_piston(name)
    t_end = T_END_FRACTION * rest_density(name) / W
    sim = run(name, "pressure", p_star, t_end)
    check_shock(sim, name, t_end)
    g = sim.grid
    # the boundary node carries the prescribed pressure and moves at the piston's speed
    assert g.node_f[N_PS, 0] == p_star
    assert g.node_f[N_XP, 0] == pytest.approx(u_p * t_end, rel=2e-3)


def test_a_piston_withdrawn_faster_than_the_escape_speed_leaves_a_vacuum():
    """Air withdrawn at more than its escape speed 2 c/(gamma - 1): the boundary node opens
    at once (one open event at node 0, caused by the local Riemann problem), the gas's
    border starts at exactly that escape speed (3.15) and the piston's side of the node
    keeps the prescribed velocity for the whole run."""
    air = mats.LIBRARY["air"]
    c0 = (air.gamma * 1.0e5 / 1.0) ** 0.5
    escape = 2.0 * c0 / (air.gamma - 1.0)
    piston = -1.5 * escape
    first = run("air", "velocity", piston, 1e-6)  # one step (the CFL step is ~2.7e-6 s)
    assert first.steps == 1
    g = first.grid
    assert g.node_i[NI_VAC, 0] == 1
    assert g.node_f[N_USP, 0] == pytest.approx(-escape, rel=1e-12)
    assert g.node_f[N_USM, 0] == piston
    assert g.node_f[N_XP, 0] - g.node_f[N_XM, 0] == pytest.approx(0.5 * escape * 1e-6, rel=1e-9)
    assert first.events == [(1e-6, 0, EVENT_OPEN, CAUSE_RIEMANN)]

    t_end = 2e-4
    sim = run("air", "velocity", piston, t_end)
    g = sim.grid
    assert g.node_i[NI_VAC, 0] == 1
    assert g.node_f[N_USM, 0] == piston
    assert g.node_f[N_XM, 0] == pytest.approx(piston * t_end, rel=1e-12)
    assert g.node_f[N_XP, 0] - g.node_f[N_XM, 0] > 0.1 * escape * t_end
    assert [(node, kind) for t, node, kind, cause in sim.events] == [(0, EVENT_OPEN)]
