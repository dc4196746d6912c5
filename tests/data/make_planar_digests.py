"""Write tests/data/planar_digests.json: sha256 digests of the final cell and node arrays
of small planar runs (gas, water, the paper's solid, a Mie-Grueneisen solid, spall and
vacuum opening, orders 1 and 2), so ``tests/test_planar_bitwise.py`` can check that the
planar scheme stays bitwise the same.

Run: PYTHONPATH=src python tests/data/make_planar_digests.py
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np

from emuscl.deck import Deck
from emuscl.scheme.driver import StepSettings, advance_to
from emuscl.scheme.timestep import STEP_RULES
from emuscl.simulation import Setup

DIGESTS = Path(__file__).with_name("planar_digests.json")


def _layer(material, x, cells, rho, u, p):
    return {"material": material, "x": list(x), "cells": cells,
            "state": {"rho": rho, "u": u, "p": p}}


def _deck(t_end, layers, left="wall", right="transmissive", order=2, **run):
    return {"title": "planar digest", "run": {"t_end": t_end, "order": order, **run},
            "boundary": {"left": {"type": left}, "right": {"type": right}},
            "layers": layers}


#: name -> deck dictionary (each runs in well under a second once compiled).
DECKS = {
    "sod_order2": _deck(0.15, [_layer("air", (0.0, 0.5), 40, 1.0, 0.0, 1.0),
                               _layer("air", (0.5, 1.0), 40, 0.125, 0.0, 0.1)]),
    "sod_order1": _deck(0.15, [_layer("air", (0.0, 0.5), 40, 1.0, 0.0, 1.0),
                               _layer("air", (0.5, 1.0), 40, 0.125, 0.0, 0.1)], order=1),
    "gas_expansion_vacuum": _deck(0.1, [_layer("air", (0.0, 0.5), 30, 1.0, 0.0, 1.0)],
                                  right="vacuum"),
    "water_cavitation": _deck(2e-4, [_layer("water", (0.0, 0.2), 40, 1000.0, -20.0, 1e5),
                                     _layer("water", (0.2, 0.4), 40, 1000.0, 20.0, 1e5)],
                              left="transmissive"),
    "steel_spall": _deck(3e-6, [_layer("steel", (-0.002, 0.0), 20, 7800.01, 500.0, 101325.0),
                                _layer("steel", (0.0, 0.006), 60, 7800.01, 0.0, 101325.0)],
                         left="vacuum", right="vacuum"),
    "steel_spall_order1": _deck(
        3e-6, [_layer("steel", (-0.002, 0.0), 20, 7800.01, 500.0, 101325.0),
               _layer("steel", (0.0, 0.006), 60, 7800.01, 0.0, 101325.0)],
        left="vacuum", right="vacuum", order=1),
    "copper_mie_gruneisen": _deck(
        2e-6, [_layer("copper", (-0.002, 0.0), 20, 8930.0, 400.0, 0.0),
               _layer("copper", (0.0, 0.004), 40, 8930.0, 0.0, 0.0)],
        left="vacuum", right="vacuum"),
    "water_air_steel": _deck(
        5e-5, [_layer("steel", (0.0, 0.01), 20, 7800.01, 0.0, 1e8),
               _layer("water", (0.01, 0.05), 40, 1000.0, 0.0, 1e5),
               _layer("air", (0.05, 0.1), 20, 1.2, 0.0, 1e5)], right="wall"),
}


def run_deck(data: dict):
    """The grid of ``data`` after its t_end (no output written)."""
    problem = Deck.from_dict(data)
    grid = Setup(problem).grid
    settings = StepSettings(cfl=problem.cfl, order=problem.order,
                            vacuum_epsilon=problem.vacuum_epsilon,
                            step_rule=STEP_RULES[problem.step_rule])
    chunk, steps = advance_to(grid, problem.t_end, settings)
    if chunk.status != 0:
        raise RuntimeError(f"status {chunk.status}")
    return grid, steps


#: Cell float rows of main's grid when the digests were stored; rows added since (the
#: cylindrical hoop shear C_TAU_TZ, ...) come after them and must stay 0 in planar runs
#: (tests/test_planar_bitwise.py checks that).
MAIN_CELL_ROWS = 10


def digest(grid) -> str:
    """sha256 of the final cell and node arrays (the cell rows main had)."""
    h = hashlib.sha256()
    for a in (grid.cell_f[:MAIN_CELL_ROWS], grid.cell_i, grid.node_f, grid.node_i):
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()


def main() -> None:
    out = {}
    for name, data in DECKS.items():
        grid, steps = run_deck(data)
        out[name] = {"digest": digest(grid), "steps": steps}
        print(name, steps, out[name]["digest"][:16])
    DIGESTS.write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    main()
