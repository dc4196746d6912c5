"""The centre off planar: a strongly expanding spherical gas ball whose products open a
vacuum near x = 0 (docs/theory.md, "Cylindrical and spherical symmetry", "A gas's free
border off planar")."""

from __future__ import annotations

import math

from emuscl.deck import Deck
from emuscl.scheme.driver import StepSettings, advance_to
from emuscl.scheme.geometry import border_velocity_source, pressure_source
from emuscl.scheme.grid import C_V, GEOMETRY_SPHERICAL, NI_VAC
from emuscl.simulation import Setup

#: gamma = 3 products at the TNT charge's density and about its energy in Tait water: they
#: overexpand at the centre and open a vacuum between the second and third cells
#: at t = 49 us, where the planar free-surface star state is C* = 0, V* = inf.
BALL = {
    "title": "gas ball", "run": {"t_end": 8.0e-5, "geometry": "spherical", "cfl": 0.9},
    "boundary": {"left": {"type": "wall"}, "right": {"type": "transmissive"}},
    "materials": {"products": {"model": "gas", "gamma": 3.0}},
    "layers": [
        {"material": "products", "x": [0.0, 0.05], "cells": 20,
         "state": {"rho": 1630.0, "u": 0.0, "p": 1.36e10}},
        {"material": "water", "x": [0.05, 0.5], "cells": 60, "state": {"u": 0.0, "p": 101325.0}},
    ],
}


def test_geometric_sources_vanish_at_a_gas_free_border():
    """At a gas's free border C* = 0 and V* = inf: rho c^2 = C*^2 V* and c = C* V* are 0,
    so are the sources (not 0 * inf = nan)."""
    assert border_velocity_source(GEOMETRY_SPHERICAL, 0.02, 0.0, math.inf, 500.0, 1, 0.0,
                                  0.0) == 0.0
    assert pressure_source(GEOMETRY_SPHERICAL, 0.0, math.inf, 500.0, 0.02, 0.0) == 0.0


def test_expanding_spherical_gas_ball_opens_and_closes_a_vacuum_near_the_centre():
    """The ball runs to t_end (the time step collapsed at t = 48.7 us before the free
    border's source was guarded) with the centre thinned below 10 kg/m^3."""
    problem = Deck.from_dict(BALL)
    grid = Setup(problem).grid
    settings = StepSettings(cfl=problem.cfl, order=problem.order,
                            vacuum_epsilon=problem.vacuum_epsilon)
    chunk, _ = advance_to(grid, 5.0e-5, settings)
    assert chunk.status == 0
    assert grid.node_i[NI_VAC, 2] == 1  # the vacuum in the products is open
    chunk, _ = advance_to(grid, problem.t_end, settings, t=5.0e-5)
    assert chunk.status == 0
    assert 1.0 / grid.cell_f[C_V, 0] < 10.0
    assert not grid.node_i[NI_VAC].any()
