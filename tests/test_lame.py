"""Thick elastic shells under a suddenly applied inner pressure against Lame's static
solutions, and the spherical shell's elastic limit (docs/theory.md, "Solids in
cylindrical and spherical symmetry", "Verification: Lamé's thick shells").

A shell a <= x <= b (steel-like, p_a = 0, at rest and stress free) has the pressure p_i
prescribed on its inner face from t = 0 and a free outer face. It oscillates about the
static state (the breathing mode hardly damps at 40 cells); the time average of a stress
with a Hann window over ~10 periods removes the oscillation (the window's leakage falls
as the cube of the number of periods) and is compared with Lame at each cell's radius:

    spherical:  sigma_rr = q (1 - b^3/r^3), sigma_tt = q (1 + b^3/(2 r^3)), q = p_i a^3/(b^3 - a^3)
    cylinder (plane strain): sigma_rr = q (1 - b^2/r^2), sigma_tt = q (1 + b^2/r^2), q = p_i a^2/(b^2 - a^2)

(tension positive; emuscl's P = -sigma). Both are independent of the elastic constants.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from emuscl.deck import Deck
from emuscl.scheme.driver import StepSettings, Workspace, advance_until
from emuscl.scheme.grid import C_DM, C_P, C_TAU, C_TAU_TZ, C_U, N_XM, N_XP
from emuscl.simulation import Setup

A, B = 0.1, 0.2  # m
RHO, BULK, SHEAR = 7850.0, 1.6e11, 8.0e10
C_L = math.sqrt((BULK + 4.0 / 3.0 * SHEAR) / RHO)  # longitudinal speed, 5829 m/s
ELASTIC_Y = 1.0e11  # |tau| <= Y/2 far above the stresses here: elastic
CELLS = 40
#: ~10 periods of the breathing mode (1.0e-4 s spherical, 1.0e-4 s cylindrical).
AVERAGE_TIME = 1.0e-3
#: Measured (40 cells): the inner cell's hoop stress within 0.23 % (spherical), 0.11 %
#: (cylindrical), 0.20 % (Mie-Grueneisen, spherical) of Lame, 0.42 % at worst over the
#: shell, while the stress swings by 2.4-3.3 times its static value. The residual is the
#: discretisation (O(h^2)) and the finite strain (~1e-3); the window's leakage is far
#: below it. A uniaxial (planar) deviator fails all three by far more than 1 %.
LAME_TOLERANCE = 0.01


def _deck(geometry, p_i, Y, t_end, material=None):
    material = material or {"model": "solid", "rho_a": RHO, "m": BULK, "beta": 4.0,
                            "G": SHEAR, "Y": Y, "p_v": -1e10, "p_a": 0.0}
    return {"title": "pressurised shell", "run": {"t_end": t_end, "order": 2,
                                                  "geometry": geometry},
            "boundary": {"left": {"type": "pressure", "value": p_i},
                         "right": {"type": "vacuum"}},
            "materials": {"shell": material},
            "layers": [{"material": "shell", "x": [A, B], "cells": CELLS,
                        "state": {"rho": material.get("rho_a", material.get("rho0")),
                                  "u": 0.0, "p": 0.0}}]}


def _stepper(data, table=None):
    """(grid, step): ``step(t)`` advances one step from t and returns the new time."""
    problem = Deck.from_dict(data)
    grid = Setup(problem).grid
    if table is not None:
        grid.bc_left = np.ascontiguousarray(table, dtype=float)
    workspace = Workspace(grid)
    settings = StepSettings(cfl=problem.cfl, order=problem.order,
                            vacuum_epsilon=problem.vacuum_epsilon)

    def step(t):
        chunk = advance_until(grid, workspace, t, problem.t_end, settings, max_steps=1)
        assert chunk.status == 0, chunk
        return chunk.t

    return grid, step


def _radii(grid):
    return 0.5 * (grid.node_f[N_XP, :-1] + grid.node_f[N_XM, 1:])


def _lame(geometry, p_i, r):
    """(P_rr, P_tt) of Lame's static solution (compression positive)."""
    k = 3 if geometry == "spherical" else 2
    q = p_i * A ** k / (B ** k - A ** k)
    ratio = (B / r) ** k
    hoop = 1.0 + ratio / 2.0 if k == 3 else 1.0 + ratio
    return -q * (1.0 - ratio), -q * hoop


def _hann_means(geometry, p_i, material=None):
    """Hann-weighted time means of P_rr and P_tt per cell, and the inner cell's P_tt range."""
    grid, step = _stepper(_deck(geometry, p_i, ELASTIC_Y, AVERAGE_TIME, material))
    t, weight = 0.0, 0.0
    mean_rr, mean_tt = np.zeros(CELLS), np.zeros(CELLS)
    lowest, highest = math.inf, -math.inf
    while t < AVERAGE_TIME:
        t_new = step(t)
        w = (t_new - t) * math.sin(math.pi * t_new / AVERAGE_TIME) ** 2
        P = grid.cell_f[C_P]
        P_tt = P - 2.0 * grid.cell_f[C_TAU] - grid.cell_f[C_TAU_TZ]  # deviator.hoop_pressure
        mean_rr += w * P
        mean_tt += w * P_tt
        weight += w
        lowest, highest = min(lowest, P_tt[0]), max(highest, P_tt[0])
        t = t_new
    return _radii(grid), mean_rr / weight, mean_tt / weight, highest - lowest


@pytest.mark.parametrize("geometry", ["spherical", "cylindrical"])
def test_time_averaged_shell_stresses_are_lames(geometry):
    p_i = 1.0e8
    r, mean_rr, mean_tt, swing = _hann_means(geometry, p_i)
    lame_rr, lame_tt = _lame(geometry, p_i, r)
    assert swing > abs(lame_tt[0])  # the shell does oscillate about the static state
    assert abs(mean_tt[0] / lame_tt[0] - 1.0) < LAME_TOLERANCE
    assert np.max(np.abs(mean_tt / lame_tt - 1.0)) < LAME_TOLERANCE
    assert np.max(np.abs(mean_rr - lame_rr)) < LAME_TOLERANCE * p_i


def test_mie_gruneisen_shell_is_lames_too():
    """The Mie-Grueneisen solid (stress from (V, e) with e including the hoop work)."""
    copper = {"model": "mie_gruneisen", "rho0": 8930.0, "c0": 3940.0, "s1": 1.49,
              "gamma0": 1.99, "G": 4.77e10, "Y": 1.0e11, "p_v": -1e10}
    p_i = 1.0e8
    r, mean_rr, mean_tt, _ = _hann_means("spherical", p_i, copper)
    lame_rr, lame_tt = _lame("spherical", p_i, r)
    assert abs(mean_tt[0] / lame_tt[0] - 1.0) < LAME_TOLERANCE


Y_SHELL = 6.0e8
#: Lame's first yield of a spherical shell at its inner face: p = (2Y/3)(1 - a^3/b^3).
P_STATIC_YIELD = 2.0 * Y_SHELL / 3.0 * (1.0 - A ** 3 / B ** 3)


def _first_yield(p_i, t_end, table=None):
    """(time, yielded cells) of the first step that puts a cell on the Mises surface
    (|tau| = Y/2: the return clips exactly), or (None, None)."""
    grid, step = _stepper(_deck("spherical", p_i, Y_SHELL, t_end), table)
    t = 0.0
    while t < t_end:
        t = step(t)
        on_surface = np.nonzero(np.abs(grid.cell_f[C_TAU]) >= 0.5 * Y_SHELL)[0]
        if on_surface.size:
            return t, on_surface, grid
    return None, None, grid


def test_spherical_shell_first_yields_at_its_inner_face_at_lames_pressure():
    """A slow ramp p_i = 2 p_s t/t_r (t_r = 40 breathing periods, quasi-static): the first
    cell to yield is the innermost, at the pressure Lame gives for its centre radius r_0,
    p = (2Y/3)(b^3 - a^3) r_0^3/(a^3 b^3) (measured within 0.3 %; at the face itself,
    r = a, it is p_s = (2Y/3)(1 - a^3/b^3), 3.8 % lower)."""
    ramp = 4.0e-3
    t, cells, grid = _first_yield(0.0, ramp, table=[[0.0, 0.0], [ramp, 2.0 * P_STATIC_YIELD]])
    assert t is not None and list(cells) == [0]
    r0 = 0.5 * (A + A + (B - A) / CELLS)
    expected = 2.0 * Y_SHELL / 3.0 * (B ** 3 - A ** 3) * r0 ** 3 / (A ** 3 * B ** 3)
    assert 2.0 * P_STATIC_YIELD * t / ramp == pytest.approx(expected, rel=0.01)


def test_step_load_yields_dynamically_below_the_static_limit():
    """A sudden p_i overshoots the static state: the shell yields (at its inner face,
    after the release wave from the free outer face has come back, t ~ 2(b-a)/c_L)
    already at 0.7 p_s, not at 0.55 p_s (measured threshold between 0.6 and 0.7 p_s, the
    textbook 'about half' of a one-degree-of-freedom step response being its lower
    bound)."""
    t, cells, _ = _first_yield(0.55 * P_STATIC_YIELD, 4.0e-4)
    assert t is None
    transit = (B - A) / C_L
    for fraction in (0.7, 1.0):
        t, cells, _ = _first_yield(fraction * P_STATIC_YIELD, 4.0e-4)
        assert t is not None and cells[0] == 0
        assert transit < t < 3.0 * transit


def _pulse_run(cells, t_end=2.5e-5, p0=1.0e7, width=1.0e-5):
    """(u, P, dm) per cell of the shell after a smooth inner pressure pulse p0 sin^2."""
    times = np.linspace(0.0, width, 201)
    table = np.vstack([np.column_stack([times, p0 * np.sin(np.pi * times / width) ** 2]),
                       [[1.0, 0.0]]])
    data = _deck("spherical", 0.0, ELASTIC_Y, t_end)
    data["layers"][0]["cells"] = cells
    grid, step = _stepper(data, table)
    t = 0.0
    while t < t_end:
        t = step(t)
    return grid.cell_f[C_U].copy(), grid.cell_f[C_P].copy(), grid.cell_f[C_DM].copy()


def test_elastic_pulse_in_a_spherical_shell_is_second_order():
    """A smooth elastic wave from the inner face (the GRP with the solid's geometric
    sources, docs/theory.md): L1 differences from a 320-cell run, per mass, converge at
    order ~2 (measured 1.87 in u and 2.03 in P from 40 to 80 cells; planar 1.86, 1.79)."""
    u_ref, p_ref, dm_ref = _pulse_run(320)
    errors = []
    for cells in (40, 80):
        u, p, dm = _pulse_run(cells)
        k = 320 // cells
        weights = dm_ref.reshape(-1, k)
        u_mean = (u_ref.reshape(-1, k) * weights).sum(1) / weights.sum(1)
        p_mean = (p_ref.reshape(-1, k) * weights).sum(1) / weights.sum(1)
        errors.append((np.sum(np.abs(u - u_mean) * dm), np.sum(np.abs(p - p_mean) * dm)))
    orders = np.log2(np.array(errors[0]) / np.array(errors[1]))
    assert np.all(orders > 1.7), orders


def test_plastic_cylinder_stays_within_the_mises_surface():
    """A cylinder loaded beyond its elastic limit (p_i = Y): the hoop-axial shear grows
    (measured max |tau_tz| = 0.40 Y), cells reach the surface, none leaves it; a sphere
    keeps tau_tz = 0."""
    for geometry in ("cylindrical", "spherical"):
        grid, step = _stepper(_deck(geometry, Y_SHELL, Y_SHELL, 1.5e-4))
        t, worst, shear_tz, on_surface = 0.0, 0.0, 0.0, 0
        while t < 1.5e-4:
            t = step(t)
            tau, tau_tz = grid.cell_f[C_TAU], grid.cell_f[C_TAU_TZ]
            f = np.sqrt(4.0 * tau * tau + 3.0 * tau_tz * tau_tz)
            worst = max(worst, f.max())
            shear_tz = max(shear_tz, np.abs(tau_tz).max())
            on_surface = max(on_surface, int(np.sum(f >= Y_SHELL * (1.0 - 1e-12))))
        assert worst <= Y_SHELL * (1.0 + 1e-12) and on_surface > 5
        if geometry == "cylindrical":
            assert shear_tz > 0.1 * Y_SHELL
        else:
            assert shear_tz == 0.0
