"""The gas-border pass tells a grid without an open vacuum apart by a scan of the vacuum
flags (emuscl.scheme.gasborder.gas_border_faces, docs/kernels.md): a vacuum open at an
end node or at any interior node must still reach the cells beside it, and a grid
without one must be left as it is."""

from pathlib import Path

import numpy as np
import pytest

from emuscl.deck import parse_deck
from emuscl.scheme.gasborder import gas_border_faces
from emuscl.scheme.grid import C_SU, N_FACE_ROWS, NI_VAC
from emuscl.simulation import Simulation

DECK = """
title = "air"
[run]
t_end = 1e-3
[[layers]]
material = "air"
x = [0.0, 1.0]
cells = 12
state = { rho = 1.0, u = 0.0, p = 1e5 }
"""
MARK = 1.0  # a slope the pass zeroes in a border cell


@pytest.fixture(scope="module")
def grid():
    return Simulation(parse_deck(DECK, "air.toml", Path.cwd())).grid


@pytest.mark.parametrize("node", [None, 0, 1, 6, 11, 12])
def test_the_cells_beside_an_open_vacuum_and_no_others(grid, node):
    g = grid.copy()
    n = g.n_cells
    g.node_i[NI_VAC, :] = 0
    if node is not None:
        g.node_i[NI_VAC, node] = 1
    g.cell_f[C_SU, :] = MARK
    faces = np.zeros((N_FACE_ROWS, n))
    gas_border_faces(g.params, g.cell_f, g.cell_i, g.node_f, g.node_i, faces, g.bc_kind)
    # the cells beside it whose other node is a closed interior node
    beside = set() if node is None else {j for j, inner in ((node - 1, node - 1),
                                                            (node, node + 1))
                                         if 0 <= j < n and 0 < inner < n}
    for j in range(n):
        assert (g.cell_f[C_SU, j] == 0.0) == (j in beside), (node, j)
    if node is None:
        assert not faces.any()
