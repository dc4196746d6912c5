"""Per-step diagnostics: SCS (Fig. 10d) by kind, mass, momentum, probe values."""

from __future__ import annotations

from numba import njit

from ..eos import JIT, specific_internal_energy
from ..materials import PHASE, SOLID, WATER
from .grid import (
    C_DM, C_E, C_P, C_TAU, C_U, C_V, CI_LAYER, CI_ROW, N_AP, N_AUM, N_AUP,
    N_XM, N_XP, NI_VAC,
)

(D_SCS, D_SCS_SOLID, D_SCS_WATER, D_SCS_INTERFACE, D_MASS, D_MOMENTUM) = range(6)
N_DIAG = 6


@njit(**JIT)
def step_diagnostics(params, cell_f, cell_i, node_f, node_i, out):
    """Fill ``out[:6]``: SCS = sum (x_plus - x_minus) over open vacuums, split into spall
    (solid on both sides), cavitation (water on both sides) and layer interfaces;
    total mass and momentum."""
    for k in range(N_DIAG):
        out[k] = 0.0
    n = cell_f.shape[1]
    for i in range(n + 1):
        if node_i[NI_VAC, i] == 0:
            continue
        gap = node_f[N_XP, i] - node_f[N_XM, i]
        out[D_SCS] += gap
        if 0 < i < n:
            phase_l = int(params[cell_i[CI_ROW, i - 1], PHASE])
            phase_r = int(params[cell_i[CI_ROW, i], PHASE])
            if cell_i[CI_LAYER, i - 1] != cell_i[CI_LAYER, i]:
                out[D_SCS_INTERFACE] += gap
            elif phase_l == SOLID and phase_r == SOLID:
                out[D_SCS_SOLID] += gap
            elif phase_l == WATER and phase_r == WATER:
                out[D_SCS_WATER] += gap
    for j in range(n):
        out[D_MASS] += cell_f[C_DM, j]
        out[D_MOMENTUM] += cell_f[C_DM, j] * cell_f[C_U, j]


@njit(**JIT)
def probe_values(node_f, probe_nodes, probe_sides, out, offset):
    """u, p, x of each probe node (side -1: the left slab's end, +1: the right slab's)."""
    for k in range(probe_nodes.shape[0]):
        i = probe_nodes[k]
        if probe_sides[k] < 0:
            out[offset + 3 * k] = node_f[N_AUM, i]
            out[offset + 3 * k + 1] = node_f[N_AP, i]
            out[offset + 3 * k + 2] = node_f[N_XM, i]
        else:
            out[offset + 3 * k] = node_f[N_AUP, i]
            out[offset + 3 * k + 1] = node_f[N_AP, i]
            out[offset + 3 * k + 2] = node_f[N_XP, i]


@njit(**JIT)
def cell_output(params, cell_f, cell_i, node_f, x, rho, u, p, e, tau):
    """Physical cell values for a frame (SI)."""
    for j in range(cell_f.shape[1]):
        row = cell_i[CI_ROW, j]
        x[j] = 0.5 * (node_f[N_XP, j] + node_f[N_XM, j + 1])
        rho[j] = 1.0 / cell_f[C_V, j]
        u[j] = cell_f[C_U, j]
        p[j] = cell_f[C_P, j]
        tau[j] = cell_f[C_TAU, j]
        e[j] = specific_internal_energy(params, row, cell_f[C_V, j], cell_f[C_P, j],
                                        cell_f[C_TAU, j], cell_f[C_U, j], cell_f[C_E, j])


@njit(**JIT)
def first_tangled_node(node_f, tolerance):
    """-1 if x_minus <= x_plus at every node and x_plus(i) <= x_minus(i+1) for every
    slab; else the first offending node (debug check of (5.11), (5.12))."""
    n_nodes = node_f.shape[1]
    for i in range(n_nodes):
        if node_f[N_XP, i] - node_f[N_XM, i] < -tolerance:
            return i
        if i + 1 < n_nodes and not node_f[N_XM, i + 1] - node_f[N_XP, i] > 0.0:
            return i
    return -1
