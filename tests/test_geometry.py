"""Cylindrical and spherical symmetry (docs/theory.md, "Cylindrical and spherical
symmetry"): rest stays rest, conservation in weighted form, Noh's implosion, the order
of a smooth spherical acoustic pulse against its exact linear solution, the refusals."""

from __future__ import annotations

import numpy as np
import pytest

from emuscl import cli
from emuscl import materials as mats
from emuscl.deck import Deck
from emuscl.errors import BAD_INPUT, OK
from emuscl.scheme.diagnostics import total_energy
from emuscl.scheme.driver import StepSettings, advance_to
from emuscl.scheme.grid import (
    BC_WALL, C_DM, C_P, C_U, C_V, GEOMETRY_CYLINDRICAL, GEOMETRY_SPHERICAL, N_XM, N_XP, build_grid,
)
from emuscl.simulation import Setup

GAMMA = 1.4


def _gas_deck(geometry, layers, left="wall", right="wall", t_end=0.05, order=2,
              materials=None):
    data = {"title": "geometry", "run": {"t_end": t_end, "geometry": geometry, "order": order,
                                         "cfl": 0.9},
            "boundary": {"left": {"type": left} if isinstance(left, str) else left,
                         "right": {"type": right} if isinstance(right, str) else right},
            "layers": layers}
    if materials:
        data["materials"] = materials
    return data


def _layer(x, cells, rho, u, p, material="air"):
    return {"material": material, "x": list(x), "cells": cells,
            "state": {"rho": rho, "u": u, "p": p}}


def _run(data):
    problem = Deck.from_dict(data)
    grid = Setup(problem).grid
    chunk, steps = advance_to(grid, problem.t_end,
                              StepSettings(cfl=problem.cfl, order=problem.order,
                                           vacuum_epsilon=problem.vacuum_epsilon))
    assert chunk.status == 0
    return grid, steps


def _centres(grid):
    return 0.5 * (grid.node_f[N_XP, :-1] + grid.node_f[N_XM, 1:])


@pytest.mark.parametrize("geometry", ["cylindrical", "spherical"])
@pytest.mark.parametrize("x0", [0.0, 0.2])
def test_uniform_gas_at_rest_stays_at_rest_exactly(geometry, x0):
    """Both layers of one uniform state between walls (from the centre, or from a wall
    at x0 > 0): every cell keeps u = 0, p and every node its position, bit for bit."""
    data = _gas_deck(geometry, [_layer((x0, 0.5), 15, 1.0, 0.0, 1.0),
                                _layer((0.5, 1.0), 15, 1.0, 0.0, 1.0)])
    problem = Deck.from_dict(data)
    x_start = Setup(problem).grid.node_f[N_XM].copy()
    grid, steps = _run(data)
    assert steps > 5
    assert np.all(grid.cell_f[C_U] == 0.0)
    assert np.all(grid.cell_f[C_P] == 1.0)
    assert np.array_equal(grid.node_f[N_XM], x_start)


def test_closed_spherical_gas_conserves_mass_volume_and_energy():
    """A spherical shock tube between the centre and a wall: total energy sum dm E to
    round-off, the mass exact, and sum V dm the volume x_n^3/3 of the sphere (geometric
    conservation), while the gas has moved."""
    data = _gas_deck("spherical", [_layer((0.0, 0.4), 30, 1.0, 0.0, 1.0),
                                   _layer((0.4, 1.0), 30, 0.125, 0.0, 0.1)], t_end=0.25)
    problem = Deck.from_dict(data)
    start = Setup(problem).grid
    e0 = total_energy(start.cell_f, start.node_f)
    grid, _ = _run(data)
    assert np.max(np.abs(grid.cell_f[C_U])) > 0.1
    assert np.sum(grid.cell_f[C_DM]) == np.sum(start.cell_f[C_DM])
    assert abs(total_energy(grid.cell_f, grid.node_f) - e0) <= 1e-13 * abs(e0)
    volume = np.sum(grid.cell_f[C_V] * grid.cell_f[C_DM])
    assert abs(volume - grid.node_f[N_XM, -1] ** 3 / 3.0) <= 1e-13 * volume
    inner = grid.node_f[N_XM, 1:] ** 3 - grid.node_f[N_XP, :-1] ** 3
    assert np.allclose(grid.cell_f[C_V] * grid.cell_f[C_DM], inner / 3.0, rtol=1e-11)


@pytest.mark.parametrize("geometry, n", [("cylindrical", 1), ("spherical", 2)])
def test_noh_plateau_and_shock(geometry, n):
    """Noh's implosion (gamma = 5/3, rho = 1, u = -1, p = 1e-6, inflow u = -1 at x = 1),
    100 cells, t = 0.6: the shock near r = 0.2, density near 4^(n+1) (16, 64) behind it
    (below, near the centre, the wall heating) and (1 + t/r)^n ahead of it."""
    data = _gas_deck(geometry, [_layer((0.0, 1.0), 100, 1.0, -1.0, 1e-6, "g53")],
                     right={"type": "velocity", "value": -1.0}, t_end=0.6,
                     materials={"g53": {"model": "gas", "gamma": 5.0 / 3.0}})
    grid, _ = _run(data)
    x = _centres(grid)
    rho = 1.0 / grid.cell_f[C_V]
    plateau = rho[(x > 0.1) & (x < 0.18)].mean()
    assert abs(plateau / 4.0 ** (n + 1) - 1.0) < 0.08
    half = 0.5 * (plateau + 4.0 ** n)
    shock = x[np.nonzero(rho > half)[0].max()]
    assert abs(shock - 0.2) < 0.015
    ahead = (x > 0.3) & (x < 0.9)
    assert np.allclose(rho[ahead], (1.0 + 0.6 / x[ahead]) ** n, rtol=0.01)


# The smooth pulse: p' = 2 G(r) at rest, G even, in air with c = 1; the exact linear
# solution regular at the centre is r p'(r, t) = F(r - t) - F(-r - t), F(s) = s G(s).
P0 = 1.0 / GAMMA
AMPLITUDE = 1e-6
PULSE_AT, PULSE_WIDTH, LENGTH, T_PULSE = 0.5, 0.1, 1.5, 0.7


def _pulse_g(s):
    return AMPLITUDE * P0 * (np.exp(-((s - PULSE_AT) / PULSE_WIDTH) ** 2)
                             + np.exp(-((s + PULSE_AT) / PULSE_WIDTH) ** 2))


def _pulse_exact(r, t):
    return ((r - t) * _pulse_g(r - t) - (-r - t) * _pulse_g(-r - t)) / r


def _pulse_run(n, geometry):
    """The grid of the pulse on n cells of [0, LENGTH] between walls at T_PULSE (the
    inward half has passed the centre)."""
    params = mats.pack([mats.IdealGas(gamma=GAMMA)])
    edges = np.linspace(0.0, LENGTH, n + 1)
    centres = 0.5 * (edges[1:] + edges[:-1])
    p = P0 + 2.0 * _pulse_g(centres)
    rho = (p / P0) ** (1.0 / GAMMA)
    k = geometry + 1
    dm = rho * (edges[1:] ** k - edges[:-1] ** k) / k
    zero = np.zeros(n)
    grid = build_grid(params, zero.astype(int), zero.astype(int), dm, 1.0 / rho, zero, None, p,
                      0.0, [BC_WALL, BC_WALL], np.zeros((1, 2)), np.zeros((1, 2)),
                      geometry=geometry)
    chunk, _ = advance_to(grid, T_PULSE, StepSettings(cfl=0.9, order=2, vacuum_epsilon=1e-9))
    assert chunk.status == 0
    return grid


def _pulse_error(n):
    """L1 error of the spherical p' against the exact solution, relative to the
    amplitude."""
    grid = _pulse_run(n, GEOMETRY_SPHERICAL)
    error = grid.cell_f[C_P] - P0 - _pulse_exact(_centres(grid), T_PULSE)
    return np.sum(np.abs(error)) * LENGTH / n / (AMPLITUDE * P0)


def test_spherical_acoustic_pulse_is_second_order():
    errors = [_pulse_error(n) for n in (100, 200, 400)]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(orders >= 1.8), (errors, orders)


def test_cylindrical_acoustic_pulse_converges_at_second_order():
    """The same pulse in cylindrical symmetry (no closed-form solution): the L1
    differences of p' between N and 2N cells (the fine cells' mass-weighted pairs)
    shrink at order >= 1.8 for N = 100, 200, 400."""
    pressures = {}
    for n in (100, 200, 400, 800):
        grid = _pulse_run(n, GEOMETRY_CYLINDRICAL)
        pressures[n] = (grid.cell_f[C_P] - P0) / (AMPLITUDE * P0), grid.cell_f[C_DM]
    differences = []
    for n in (100, 200, 400):
        fine, dm = pressures[2 * n]
        paired = (fine[0::2] * dm[0::2] + fine[1::2] * dm[1::2]) / (dm[0::2] + dm[1::2])
        differences.append(np.sum(np.abs(pressures[n][0] - paired)) * LENGTH / n)
    orders = np.log2(np.array(differences[:-1]) / np.array(differences[1:]))
    assert np.all(orders >= 1.8), (differences, orders)


BAD_DECKS = {
    "negative_radius": ('[[layers]]\nmaterial = "air"\nx = [-0.1, 1.0]\ncells = 10\n'
                        'state = { rho = 1.0, u = 0.0, p = 1.0 }\n', "layers[0].x"),
    "centre_without_wall": ('[[layers]]\nmaterial = "air"\nx = [0.0, 1.0]\ncells = 10\n'
                            'state = { rho = 1.0, u = 0.0, p = 1.0 }\n', "boundary.left.type"),
    "gap": ('[[layers]]\nmaterial = "air"\nx = [0.1, 0.5]\ncells = 10\n'
            'state = { rho = 1.0, u = 0.0, p = 1.0 }\n[[layers]]\nmaterial = "air"\n'
            'x = [0.6, 1.0]\ncells = 10\nstate = { rho = 1.0, u = 0.0, p = 1.0 }\n',
            "layers[1].x"),
}


@pytest.mark.parametrize("name", sorted(BAD_DECKS))
def test_bad_radial_decks_exit_2(name, tmp_path, capsys):
    layers, field = BAD_DECKS[name]
    deck = tmp_path / f"{name}.toml"
    deck.write_text('title = "bad"\n[run]\nt_end = 1e-3\ngeometry = "spherical"\n'
                    '[boundary]\nleft = { type = "transmissive" }\n' + layers)
    code = cli.main(["run", str(deck), "-o", str(tmp_path / "out.nc"), "--quiet"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == BAD_INPUT
    assert len(err) == 1 and str(deck) in err[0] and field in err[0], err
    assert not (tmp_path / "out.nc").exists()


def test_layers_in_r_have_equal_mass_cells_and_radii_from_the_mass():
    """In every geometry r = m/rho_ref: a spherical layer r = [0, 1/3] of rho = 1 is the
    unit ball (mass 1/3 per steradian) in cells of equal mass; a layer after it in x
    starts where it ends."""
    data = _gas_deck("spherical", [{"material": "air", "r": [0.0, 1.0 / 3.0], "cells": 8,
                                    "state": {"rho": 1.0, "u": 0.0, "p": 1.0}},
                                   _layer((1.0, 2.0), 4, 1.0, 0.0, 1.0)])
    grid = Setup(Deck.from_dict(data)).grid
    dm = grid.cell_f[C_DM]
    assert np.allclose(dm[:8], 1.0 / 24.0, rtol=1e-14)
    assert np.allclose(grid.node_f[N_XM, :9], (np.arange(9) / 8.0) ** (1.0 / 3.0), rtol=1e-14)
    assert np.allclose(grid.node_f[N_XM, 8:], [1.0, 1.25, 1.5, 1.75, 2.0], rtol=1e-14)


def test_geometry_option_and_run_file_attribute(tmp_path, capsys):
    """``emuscl run --geometry spherical`` on a planar deck runs it spherical, and the
    run file records the geometry."""
    from emuscl.output import open_run

    deck = tmp_path / "ball.toml"
    deck.write_text('title = "ball"\n[run]\nt_end = 0.02\n[boundary]\nleft = { type = "wall" }\n'
                    '[[layers]]\nmaterial = "air"\nx = [0.0, 1.0]\ncells = 10\n'
                    'state = { rho = 1.0, u = 0.0, p = 1.0 }\n')
    out = tmp_path / "ball.nc"
    assert cli.main(["run", str(deck), "-o", str(out), "--quiet", "--geometry",
                     "spherical"]) == OK
    with open_run(out) as ds:
        assert ds.attrs["geometry"] == "spherical"
        assert float(ds["x"][0, -1]) > 0.5


def test_spherical_resume_is_bitwise_and_keeps_the_geometry(tmp_path, capsys):
    """A spherical run stopped by --max-steps resumes from its checkpoint to the
    uninterrupted run's final state bit for bit; resuming it as planar is refused."""
    from emuscl.errors import NUMERICAL
    from emuscl.output import open_run

    deck = tmp_path / "ball.toml"
    deck.write_text('title = "ball"\n[run]\nt_end = 0.3\ngeometry = "spherical"\n'
                    '[boundary]\nleft = { type = "wall" }\n'
                    '[[layers]]\nmaterial = "air"\nx = [0.0, 0.5]\ncells = 10\n'
                    'state = { rho = 1.0, u = 0.0, p = 1.0 }\n'
                    '[[layers]]\nmaterial = "air"\nx = [0.5, 1.0]\ncells = 10\n'
                    'state = { rho = 0.125, u = 0.0, p = 0.1 }\n')
    full, part = tmp_path / "full.nc", tmp_path / "part.nc"
    assert cli.main(["run", str(deck), "-o", str(full), "--quiet"]) == OK
    assert cli.main(["run", str(deck), "-o", str(part), "--quiet", "--checkpoint-every", "5",
                     "--max-steps", "12"]) == NUMERICAL
    assert cli.main(["run", str(deck), "-o", str(part), "--quiet", "--resume",
                     "--geometry", "planar"]) == BAD_INPUT
    assert "geometry" in capsys.readouterr().err
    assert cli.main(["run", str(deck), "-o", str(part), "--quiet", "--resume"]) == OK
    with open_run(full) as a, open_run(part) as b:
        assert b.attrs["geometry"] == "spherical"
        for name in ("x", "rho", "u", "p"):
            assert np.array_equal(a[name][-1].values, b[name][-1].values)
