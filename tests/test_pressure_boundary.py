"""A steel slab driven by a smooth pressure pulse p(t) = p0 sin^2(pi t / T) through a
`pressure` boundary (docs/theory.md, "Pressure boundaries").

The cell next to the boundary takes a one-sided limited slope: with zero slopes there
the node behind it saw no incoming gradient from the boundary side, and the GRP rates
(du/dt)* of nodes 0-2 zigzagged in x and flipped sign from step to step."""

from __future__ import annotations

import numpy as np
import pytest

from emuscl.scheme.driver import advance_until
from emuscl.scheme.grid import N_PS, N_UTM, N_UTP
from emuscl.simulation import Simulation

PULSE = 1.0e-6  # T, s
STEEL_RHO = 7800.0
STEEL_M = 2.225e11  # the library steel's Murnaghan m (its bulk modulus at ambient), Pa
STEEL_G = 8.53e10
#: longitudinal (elastic) speed of the library steel, sqrt((m + 4G/3)/rho), m/s
C_L = np.sqrt((STEEL_M + 4.0 * STEEL_G / 3.0) / STEEL_RHO)


def _deck(tmp_path, p0, cells, length, t_end, probe):
    t = np.linspace(0.0, PULSE, 2001)
    p = p0 * np.sin(np.pi * t / PULSE) ** 2
    rows = "".join(f"{float(a)!r},{float(b)!r}\n" for a, b in zip(t, p))
    (tmp_path / "pulse.csv").write_text("t,value\n" + rows)
    deck = tmp_path / "pulse.toml"
    deck.write_text(f"""title = "sin^2 pressure pulse on steel"
[run]
t_end = {t_end!r}
[boundary]
left = {{ type = "pressure", table = "pulse.csv" }}
right = {{ type = "transmissive" }}
[[layers]]
material = "steel"
x = [0.0, {length!r}]
cells = {cells}
state = {{ rho = 7800.0, u = 0.0, p = 101325.0 }}
[[probes]]
name = "inside"
at = {{ x = {probe!r} }}
""")
    return Simulation.from_deck(deck)


def _node_rates(sim, t_stop, nodes=4):
    """(du/dt)* on the material's side of nodes 0..nodes-1 after every step, and the
    step's P* at node 0."""
    grid, work, settings = sim.grid, sim.workspace, sim.settings
    t, rates, p_node = 0.0, [], []
    while t < t_stop:
        chunk = advance_until(grid, work, t, t_stop, settings, max_steps=1)
        assert chunk.status == 0, chunk
        t = chunk.t
        rates.append(np.r_[grid.node_f[N_UTP, 0], grid.node_f[N_UTM, 1:nodes]])
        p_node.append(grid.node_f[N_PS, 0])
    return np.array(rates), np.array(p_node)


def test_plastic_pulse_node_rates_are_smooth_next_to_the_boundary(tmp_path):
    """3 GPa (above the elastic limit, about 1.9 GPa): the rates at nodes 0-3 follow the
    pulse smoothly in x (node 1 between its neighbours, not a zigzag) and keep their
    sign through the rise."""
    sim = _deck(tmp_path, 3.0e9, 160, 0.012, 1.0e-6, 0.006)
    rates, _ = _node_rates(sim, 0.6e-6)
    zigzag = np.abs(rates[:, 0] - 2.0 * rates[:, 1] + rates[:, 2]).sum() / np.abs(rates[:, 1]).sum()
    rising = rates[: len(rates) * 2 // 3, 1]  # the pulse rises until T/2 = 0.5 us
    flips = int(np.sum(np.diff(np.sign(rising)) != 0))
    assert zigzag < 0.5, zigzag
    assert flips <= 3, flips


def test_elastic_pulse_travels_at_the_longitudinal_speed(tmp_path):
    """1 GPa stays elastic: the stress at depth x is the boundary history p(t - x/c_L)."""
    depth = 0.003
    sim = _deck(tmp_path, 1.0e9, 160, 0.006, 1.5e-6, depth)
    out = sim.run(None, dataset=True)
    t = out.t_step.values
    stress = out["probe_inside_p"].values
    x = float(out["probe_inside_x"].values[0])
    assert x == pytest.approx(depth, abs=1e-9)
    arrival = t - x / C_L
    expected = np.where((arrival > 0.0) & (arrival < PULSE),
                        1.0e9 * np.sin(np.pi * np.clip(arrival, 0.0, PULSE) / PULSE) ** 2, 0.0)
    error = np.abs(stress - expected).max() / 1.0e9
    assert error < 0.015, error
    assert stress.max() == pytest.approx(1.0e9, rel=0.01)
