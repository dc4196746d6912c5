"""Table profiles off planar: x is the radius, the cells hold the mass averages in the
mass per radian and metre / per steradian (docs/deck_reference.md, profiles; theory.md,
"Cylindrical and spherical symmetry")."""

from __future__ import annotations

import numpy as np
import pytest

from emuscl.deck import parse_deck
from emuscl.errors import InputError
from emuscl.scheme.grid import C_DM, C_P, C_U, C_V, N_XM
from emuscl.simulation import Setup

DECK = """
[run]
t_end = 1e-3
geometry = "{geometry}"
[boundary]
left = {{ type = "wall" }}
right = {{ type = "wall" }}
[materials.gas]
model = "gas"
gamma = 1.4
[[layers]]
material = "gas"
x = [{x0}, 0.5]
cells = 25
{what}
"""


def _setup(tmp_path, geometry, what, x0=0.0):
    text = DECK.format(geometry=geometry, what=what, x0=x0)
    return Setup(parse_deck(text, str(tmp_path / "deck.toml"), tmp_path))


@pytest.mark.parametrize("geometry", ["cylindrical", "spherical"])
@pytest.mark.parametrize("x0", [0.0, 0.1])
def test_a_uniform_table_gives_the_uniform_layer(tmp_path, geometry, x0):
    (tmp_path / "flat.csv").write_text("x,rho,u,p\n0.0,1.5,0,2e5\n0.3,1.5,0,2e5\n0.5,1.5,0,2e5\n")
    table = _setup(tmp_path, geometry, 'profile = { kind = "table", file = "flat.csv" }', x0)
    state = _setup(tmp_path, geometry, "state = { rho = 1.5, u = 0.0, p = 2e5 }", x0)
    for row in (C_DM, C_V, C_P, C_U):
        np.testing.assert_allclose(table.grid.cell_f[row], state.grid.cell_f[row],
                                   rtol=1e-12, atol=0.0)


def test_spherical_table_holds_the_mass_averages_per_steradian(tmp_path):
    """rho = 1 + x, u = 100 x, p = 1e5 on [0, 0.5]: the layer's mass per steradian is
    int (1 + x) x^2 dx = 1/24 + 1/64, and its momentum int (1 + x) 100 x^3 dx
    (the piecewise-linear table holds these exactly)."""
    x = np.linspace(0.0, 0.5, 11)
    rows = [f"{xi:.17g},{1 + xi:.17g},{100 * xi:.17g},1e5" for xi in x]
    (tmp_path / "ramp.csv").write_text("x,rho,u,p\n" + "\n".join(rows) + "\n")
    setup = _setup(tmp_path, "spherical", 'profile = { kind = "table", file = "ramp.csv" }')
    cf = setup.grid.cell_f
    mass = 0.5 ** 3 / 3 + 0.5 ** 4 / 4
    assert cf[C_DM].sum() == pytest.approx(mass, rel=1e-13)
    momentum = 100 * (0.5 ** 4 / 4 + 0.5 ** 5 / 5)
    assert (cf[C_DM] * cf[C_U]).sum() == pytest.approx(momentum, rel=1e-12)
    assert (cf[C_DM] * cf[C_V]).sum() == pytest.approx(0.5 ** 3 / 3, rel=1e-13)
    # the widths as in planar geometry: equal int rho dx = (x + x^2/2) per cell
    x_nodes = setup.grid.node_f[N_XM]
    planar = np.diff(x_nodes + 0.5 * x_nodes ** 2)
    np.testing.assert_allclose(planar, (0.5 + 0.125) / 25, rtol=1e-9)


def test_cj_taylor_wave_and_r_tables_are_refused_off_planar(tmp_path):
    (tmp_path / "r.csv").write_text("r,rho,u,p\n0.0,1.5,0,2e5\n1.0,1.5,0,2e5\n")
    with pytest.raises(InputError, match="no closed form"):
        _setup(tmp_path, "spherical",
               'profile = { kind = "cj_taylor_wave", rho0 = 1630.0, D = 6930.0 }')
    with pytest.raises(InputError, match="given in x"):
        _setup(tmp_path, "cylindrical", 'profile = { kind = "table", file = "r.csv" }')
