"""How much a transmissive end reflects off planar: a diverging acoustic pulse.

A Gaussian pressure bump (amplitude 1e-4 p0, width w, centred at r = 0.5) at rest in an
ideal gas (gamma = 1.4, rho = 1, c = 1) splits; its outgoing half reaches the
transmissive end at x = 1 at t = 0.5. The same deck on [0, 3] (a wall far away) is the
reference: in x < 0.95 the difference of the two pressures at t = 0.7 and 0.8 is what
the end sent back, and it is quoted against the outgoing pulse's peak p' near x = 1.
docs/theory.md, section 7 "Boundaries", tables the numbers.

    python examples/transmissive_reflection.py spherical [dx] [width]
"""

from __future__ import annotations

import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np

from emuscl.deck import parse_deck
from emuscl.scheme.driver import StepSettings, advance_to
from emuscl.scheme.grid import C_P, N_XM, N_XP
from emuscl.simulation import Setup

GAMMA, RHO0, P0, AMPLITUDE, CENTRE = 1.4, 1.0, 1.0 / 1.4, 1e-4, 0.5
DECK = """
[run]
t_end = 1.0
geometry = "{geometry}"
[boundary]
left = {{ type = "wall" }}
right = {{ type = "{right}" }}
[materials.gas]
model = "gas"
gamma = 1.4
[[layers]]
material = "gas"
x = [0.0, {length}]
cells = {cells}
profile = {{ kind = "table", file = "pulse.csv" }}
"""


def pressure_at(folder, geometry, dx, length, right, t):
    """(cell centres, p - p0) at t of the pulse on [0, length]."""
    text = DECK.format(geometry=geometry, right=right, length=length,
                       cells=int(round(length / dx)))
    problem = parse_deck(text, str(folder / "pulse.toml"), folder)
    grid = Setup(problem).grid
    chunk, _ = advance_to(grid, t, StepSettings(cfl=0.9, order=2,
                                                 vacuum_epsilon=problem.vacuum_epsilon))
    assert chunk.status == 0, chunk
    centres = 0.5 * (grid.node_f[N_XP, :-1] + grid.node_f[N_XM, 1:])
    return centres, grid.cell_f[C_P] - P0


def main(geometry="spherical", dx=0.0025, width=0.05):
    warnings.simplefilter("ignore")
    with tempfile.TemporaryDirectory() as name:
        folder = Path(name)
        x = np.linspace(0.0, 4.0, 16001)
        dp = AMPLITUDE * P0 * np.exp(-((x - CENTRE) / width) ** 2)
        rho = RHO0 * (1.0 + dp / P0) ** (1.0 / GAMMA)  # on the isentrope
        rows = [f"{a:.17g},{r:.17g},0,{P0 + d:.17g}" for a, r, d in zip(x, rho, dp)]
        (folder / "pulse.csv").write_text("x,rho,u,p\n" + "\n".join(rows) + "\n")
        xs, ps = pressure_at(folder, geometry, dx, 3.0, "wall", 0.5)
        peak = np.max(np.abs(ps[(xs > 0.8) & (xs < 1.2)]))
        for t in (0.7, 0.8):
            xs, ps = pressure_at(folder, geometry, dx, 1.0, "transmissive", t)
            _, reference = pressure_at(folder, geometry, dx, 3.0, "wall", t)
            back = np.max(np.abs(ps - reference[:ps.size])[xs < 0.95])
            print(f"{geometry} dx = {dx} w = {width} t = {t}: outgoing peak {peak:.4e} Pa, "
                  f"returned {back:.4e} Pa, ratio {back / peak:.4f}")


if __name__ == "__main__":
    args = sys.argv[1:]
    main(args[0] if args else "spherical", *(float(a) for a in args[1:3]))
