"""The run file off planar: the units of the mass coordinate and of the budgets per
geometry (docs/output.md, "Global attributes")."""

from __future__ import annotations

import numpy as np
import pytest

from emuscl import cli
from emuscl.errors import OK

DECK = ('title = "ball"\n[run]\nt_end = 0.02\n[boundary]\nleft = { type = "wall" }\n'
        '[[layers]]\nmaterial = "air"\nx = [0.0, 1.0]\ncells = 10\n'
        'state = { rho = 1.0, u = 0.0, p = 1.0 }\n')

UNITS = {
    "planar": {"r": "m", "dr": "m", "mass": "kg m-2", "momentum": "kg m-1 s-1"},
    "cylindrical": {"r": "m2 rad-1", "dr": "m2 rad-1", "mass": "kg m-1 rad-1",
                    "momentum": "kg s-1 rad-1"},
    "spherical": {"r": "m3 sr-1", "dr": "m3 sr-1", "mass": "kg sr-1",
                  "momentum": "kg m s-1 sr-1"},
}


@pytest.mark.parametrize("geometry", ["planar", "cylindrical", "spherical"])
def test_mass_coordinate_and_budget_units_follow_the_geometry(tmp_path, capsys, geometry):
    from emuscl.output import open_run

    deck = tmp_path / "ball.toml"
    deck.write_text(DECK)
    out = tmp_path / "ball.nc"
    assert cli.main(["run", str(deck), "-o", str(out), "--quiet", "--geometry",
                     geometry]) == OK
    with open_run(out) as ds:
        for name, units in UNITS[geometry].items():
            assert ds[name].attrs["units"] == units, name
        if geometry != "planar":
            assert "not conserved" in ds["momentum"].attrs["long_name"]
            # the mass per radian and metre / per steradian of a unit-density ball
            n = 2 if geometry == "spherical" else 1
            assert float(ds["mass"][0]) == pytest.approx(1.0 / (n + 1), rel=1e-12)


SHELL = ('title = "shell"\n[run]\nt_end = 2e-5\ngeometry = "{geometry}"\n'
         'frames = {{ count = 2 }}\n'
         '[boundary]\nleft = {{ type = "wall" }}\nright = {{ type = "vacuum" }}\n'
         '[[layers]]\nmaterial = "air"\nx = [0.0, 0.05]\ncells = 10\n'
         'state = {{ rho = 200.0, u = 0.0, p = 1.0e8 }}\n'
         '[[layers]]\nmaterial = "steel"\nx = [0.05, 0.06]\ncells = 8\n'
         'state = {{ rho = 7800.0, u = 0.0, p = 101325.0 }}\n')


@pytest.mark.parametrize("geometry", ["planar", "cylindrical", "spherical"])
def test_hoop_axial_shear_is_written_in_cylindrical_files_only(tmp_path, capsys, geometry):
    """A steel shell around a gas at 100 MPa: the cylindrical file holds tau_tz (Pa), the
    grid's value in every frame (0 in the gas, not 0 in the loaded steel); planar and
    spherical files have no such variable."""
    from emuscl.output import open_run
    from emuscl.scheme.grid import C_TAU_TZ
    from emuscl.simulation import Simulation

    deck = tmp_path / "shell.toml"
    deck.write_text(SHELL.format(geometry=geometry))
    out = tmp_path / "shell.nc"
    sim = Simulation.from_deck(deck)
    sim.run(out, dataset=False)
    with open_run(out) as ds:
        if geometry != "cylindrical":
            assert "tau_tz" not in ds.variables
            return
        assert ds["tau_tz"].attrs["units"] == "Pa"
        assert ds["tau_tz"].dims == ("time", "cell")
        last = ds["tau_tz"][-1].values
    assert np.array_equal(last, sim.grid.cell_f[C_TAU_TZ])
    assert np.all(last[:10] == 0.0) and np.any(last[10:] != 0.0)
