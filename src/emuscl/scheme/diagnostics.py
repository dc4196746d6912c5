"""Per-step diagnostics: SCS (Fig. 10d) by kind, mass, momentum, probe values."""

from __future__ import annotations

from numba import njit, prange

from ..eos import specific_internal_energy
from ..jit import JIT, loop_kernels
from ..materials import PHASE, SOLID
from .grid import (
    C_DM, C_E, C_HG, C_P, C_TAU, C_U, C_V, CI_LAYER, CI_ROW, N_AVG_P, N_AVG_U_MINUS, N_AVG_U_PLUS,
    N_PS, N_PV, N_XM, N_XP, NI_CRACKED, NI_VAC,
)
from .fracture import node_threshold
from .nodekinds import CAVITATION, INTERFACE, SPALL, node_kind

(D_SCS, D_SCS_SOLID, D_SCS_WATER, D_SCS_INTERFACE, D_MASS, D_MOMENTUM) = range(6)
N_DIAG = 6


# Cells (and nodes) per block of the diagnostics' sums; fixed, so that the sums do not
# depend on the number of threads.
DIAG_BLOCK = 4096


def diagnostic_blocks(n_cells: int) -> int:
    """The blocks of ``DIAG_BLOCK`` nodes of a grid of ``n_cells`` cells: the rows of the
    ``block_sums`` scratch of :func:`step_diagnostics`."""
    return n_cells // DIAG_BLOCK + 1


def _step_diagnostics(params, cell_f, cell_i, node_f, node_i, out, lowest, block_sums):
    """Fill ``out[:6]``: SCS = sum (x_plus - x_minus) over open vacuums, split into spall
    (solid on both sides), cavitation (water on both sides) and layer interfaces;
    total mass and momentum. Returns the lower of ``lowest`` and the lowest margin
    P* - p_v of the star pressure over the node's threshold at a closed node cracked
    before this step's solve (p_v 0, phi = 0 in (2.11), or minus the tension its closed
    faces hold, :func:`emuscl.scheme.fracture.contact_tension`): never negative.

    Each block of ``DIAG_BLOCK`` nodes and cells is summed in order into its row of
    ``block_sums`` (scratch of :func:`diagnostic_blocks` rows and N_DIAG columns; the
    kernel allocates nothing, and its cached machine code loads without Numba's array
    module), then the blocks in order: the result is the same for any number of threads
    (and below ``DIAG_BLOCK`` cells the plain sum in node and cell order)."""
    n = cell_f.shape[1]
    n_blocks = n // DIAG_BLOCK + 1  # nodes 0..n
    solids = False  # only a node between solids has a threshold that its crack changes
    for row in range(params.shape[0]):
        solids = solids or int(params[row, PHASE]) == SOLID
    for block in prange(n_blocks):
        if block < 0:  # never (see emuscl.jit.loop_kernels)
            continue
        start = block * DIAG_BLOCK
        scs = scs_solid = scs_water = scs_interface = mass = momentum = 0.0
        for i in range(start, min(start + DIAG_BLOCK, n + 1)):
            if i < n:
                mass += cell_f[C_DM, i]
                momentum += cell_f[C_DM, i] * cell_f[C_U, i]
            if node_i[NI_VAC, i] == 0:
                if solids and node_i[NI_CRACKED, i] != 0 and 0 < i < n:
                    p_v = node_f[N_PV, i]
                    if p_v != node_threshold(params, cell_i[CI_ROW, i - 1], cell_i[CI_ROW, i],
                                             False):  # cracked before this step's solve
                        lowest = min(lowest, node_f[N_PS, i] - p_v)
                continue
            gap = node_f[N_XP, i] - node_f[N_XM, i]
            scs += gap
            if 0 < i < n:
                kind = node_kind(int(params[cell_i[CI_ROW, i - 1], PHASE]),
                                 int(params[cell_i[CI_ROW, i], PHASE]),
                                 cell_i[CI_LAYER, i - 1], cell_i[CI_LAYER, i])
                if kind == INTERFACE:
                    scs_interface += gap
                elif kind == SPALL:
                    scs_solid += gap
                elif kind == CAVITATION:
                    scs_water += gap
        block_sums[block, D_SCS] = scs
        block_sums[block, D_SCS_SOLID] = scs_solid
        block_sums[block, D_SCS_WATER] = scs_water
        block_sums[block, D_SCS_INTERFACE] = scs_interface
        block_sums[block, D_MASS] = mass
        block_sums[block, D_MOMENTUM] = momentum
    for k in range(N_DIAG):
        total = 0.0
        for block in range(n_blocks):
            total += block_sums[block, k]
        out[k] = total
    return lowest


step_diagnostics, step_diagnostics_parallel = loop_kernels(_step_diagnostics)


@njit(**JIT)
def probe_values(node_f, probe_nodes, probe_sides, out, offset):
    """u, p, x of each probe node (side -1: the left slab's end, +1: the right slab's)."""
    for k in range(probe_nodes.shape[0]):
        i = probe_nodes[k]
        if probe_sides[k] < 0:
            out[offset + 3 * k] = node_f[N_AVG_U_MINUS, i]
            out[offset + 3 * k + 1] = node_f[N_AVG_P, i]
            out[offset + 3 * k + 2] = node_f[N_XM, i]
        else:
            out[offset + 3 * k] = node_f[N_AVG_U_PLUS, i]
            out[offset + 3 * k + 1] = node_f[N_AVG_P, i]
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


@njit(**JIT)
def total_energy(cell_f, node_f):
    """Total energy per unit area, J/m^2: sum over the cells of dm (E - g x_c), the
    potential -g x_c of the cell's centre x_c = (x_plus(j) + x_minus(j+1))/2 included
    (g dm = 2 C_HG; 0 without gravity). The update (5.1c) with the body force's work
    (:func:`emuscl.scheme.update.updated_energy`) conserves it between walls."""
    total = 0.0
    for j in range(cell_f.shape[1]):
        total += cell_f[C_DM, j] * cell_f[C_E, j]
        hg = cell_f[C_HG, j]
        if hg != 0.0:
            total -= hg * (node_f[N_XP, j] + node_f[N_XM, j + 1])
    return total
