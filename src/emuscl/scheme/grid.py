"""The Lagrangian state: a struct of arrays over cells and nodes.

Cells are ``j = 0 .. n-1``, nodes ``i = 0 .. n`` (node ``j`` is the left end of cell
``j``). Float data live in two 2-D arrays whose rows are the quantities below, so the
kernels take few arguments (``cell_f[C_V, j]`` is the specific volume of cell ``j``).
Every material boundary is a node; a node carries two positions ``x_minus`` (the
left slab's end) and ``x_plus`` (the right slab's end), equal unless a vacuum sits there.

Internally V = 1/rho (m^3/kg), P = p (Pa), and the mass coordinate mu is in kg/m^2
(``dm`` the cell's mass per unit area); the user's r = mu/rho_ref.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# Cell float rows.
(C_V, C_U, C_E, C_P, C_TAU, C_DM, C_SV, C_SU, C_SP) = range(9)
N_CELL_F = 9
# Cell int rows.
CI_ROW, CI_LAYER = range(2)
N_CELL_I = 2

# Node float rows. A suffix M is the left slab's end (x_minus), P the right slab's;
# the star pressure, its time derivative and its time average are one value for both
# ends (P* at a closed node, 0 on both borders of a vacuum). W_M, W_P (leading wave
# speeds) are kept for the domain's two end nodes only: interior nodes fold theirs into
# the step bound (5.10) as they are solved.
(N_XM, N_XP, N_DAMAGE, N_PGUESS, N_PV,
 N_USM, N_USP, N_PS, N_UTM, N_UTP, N_PT,
 N_CM, N_CP, N_VM, N_VP, N_WM, N_WP,
 N_AUM, N_AUP, N_AP, N_AVM, N_AVP) = range(22)
N_NODE_F = 22
# Node int rows.
(NI_VAC, NI_CRACKED, NI_ITER, NI_TB, NI_STATUS, NI_EVENT, NI_CAUSE) = range(7)
N_NODE_I = 7

# Boundary kinds.
BC_VACUUM, BC_WALL, BC_TRANSMISSIVE, BC_VELOCITY, BC_PRESSURE = range(5)
BC_NAMES = {"vacuum": BC_VACUUM, "wall": BC_WALL, "transmissive": BC_TRANSMISSIVE,
            "velocity": BC_VELOCITY, "pressure": BC_PRESSURE}

# Step kernel status codes.
STEP_OK = 0
STEP_RIEMANN_FAILED = 1
STEP_NONFINITE = 2
STEP_DT_COLLAPSED = 3
STEP_TANGLED = 4


@dataclass
class Grid:
    """All arrays of a run; ``params`` is the material table of :func:`materials.pack`."""

    params: np.ndarray
    cell_f: np.ndarray
    cell_i: np.ndarray
    node_f: np.ndarray
    node_i: np.ndarray
    bc_kind: np.ndarray  # (2,) int64: left, right
    bc_left: np.ndarray  # (n, 2) table t, value (one row for a constant)
    bc_right: np.ndarray

    @property
    def n_cells(self) -> int:
        return self.cell_f.shape[1]

    @classmethod
    def empty(cls, params, n_cells: int) -> "Grid":
        node_f = np.zeros((N_NODE_F, n_cells + 1))
        node_f[N_PGUESS] = np.nan
        return cls(
            params=params,
            cell_f=np.zeros((N_CELL_F, n_cells)),
            cell_i=np.zeros((N_CELL_I, n_cells), dtype=np.int64),
            node_f=node_f,
            node_i=np.zeros((N_NODE_I, n_cells + 1), dtype=np.int64),
            bc_kind=np.array([BC_TRANSMISSIVE, BC_TRANSMISSIVE], dtype=np.int64),
            bc_left=np.zeros((1, 2)),
            bc_right=np.zeros((1, 2)),
        )

    def copy(self) -> "Grid":
        return Grid(*(np.array(a, copy=True) for a in (
            self.params, self.cell_f, self.cell_i, self.node_f, self.node_i,
            self.bc_kind, self.bc_left, self.bc_right)))


def build_grid(params, rows, layers, dm, V, u, E_or_none, P, x_left, bc_kind, bc_left, bc_right) -> Grid:
    """A grid from per-cell arrays (rows: material rows; layers: deck layer index).

    ``P`` is the cell pressure for solid and water; for gas cells ``E_or_none`` holds
    the conserved energy averages (P then follows from V, u, E by (5.6)) or, where it
    is nan, E is formed from P."""
    from ..eos import clipped_tau, gas_energy, gas_pressure
    from ..materials import GAS, PHASE, SOLID

    n = len(dm)
    grid = Grid.empty(params, n)
    grid.cell_i[CI_ROW] = rows
    grid.cell_i[CI_LAYER] = layers
    grid.cell_f[C_DM] = dm
    grid.cell_f[C_V] = V
    grid.cell_f[C_U] = u
    grid.cell_f[C_P] = P
    E = np.full(n, np.nan) if E_or_none is None else np.asarray(E_or_none, dtype=float)
    for j in range(n):
        row = int(rows[j])
        phase = int(params[row, PHASE])
        if phase == GAS:
            if np.isnan(E[j]):
                E[j] = gas_energy(params, row, V[j], u[j], P[j])
            grid.cell_f[C_P, j] = gas_pressure(params, row, V[j], u[j], E[j])
        elif phase == SOLID:
            grid.cell_f[C_TAU, j] = clipped_tau(params, row, V[j], P[j])
        grid.cell_f[C_E, j] = E[j] if phase == GAS else 0.5 * u[j] ** 2
    x = x_left + np.concatenate([[0.0], np.cumsum(np.asarray(V) * np.asarray(dm))])
    grid.node_f[N_XM] = x
    grid.node_f[N_XP] = x
    grid.bc_kind[:] = bc_kind
    grid.bc_left = np.ascontiguousarray(bc_left, dtype=float).reshape(-1, 2)
    grid.bc_right = np.ascontiguousarray(bc_right, dtype=float).reshape(-1, 2)
    return grid
