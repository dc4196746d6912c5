"""The run file off planar: the units of the mass coordinate and of the budgets per
geometry (docs/output.md, "Global attributes")."""

from __future__ import annotations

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
