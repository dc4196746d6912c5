"""Gas cells next to a vacuum: a uniform part and a centred rarefaction into the vacuum.

The paper treats a gas cell next to a vacuum like any other: its faces come from its
averages (5.2) and its border moves at (3.15) of the face state. In a centred fan into
vacuum the velocity across that cell spans most of the fan, so the decoded
e = E - u^2/2 exceeds the cell average of e by half the velocity variance every step, and
(3.15) of the averages misses the border speed (see docs/theory.md, the gas border).

Here such a cell keeps its entropy (:func:`emuscl.scheme.update.is_free_gas_border`) and
is read as a uniform part next to its inner node and a centred fan of mass fraction f
next to the border. In the fan the Lagrangian sound speed C = rho c falls linearly in
mass to 0 at the border; with a = (gamma - 1)/(gamma + 1), V grows as s^(a - 1) and c
as s^a in the mass fraction s from the border, and the invariant J = u -+ 2c/(gamma - 1)
is uniform. So the cell's mean volume is V_0 (1 - f + f/a), its mean c is
c_0 (1 - f + f/(1 + a)) and its mean velocity u_0 -+ 2(c_avg - c_0)/(gamma - 1), with
(V_0, u_0, P_0) the uniform part on the cell's isentrope. f follows from the cell's V and
an estimate of V_0: the mean V of the neighbour cell across the inner node when it is
the same material (exact while the fan is thinner than the cell; in a fan wider than the
cell it gives f = 1, as it should), else the inner node's V* of the last step; f is at
most 1, and then V_0 = a V.

Both face states of the cell become the uniform part's, with zero slopes: the vacuum
node's problem (3.15) then gives exactly the border velocity J of the fan, and the inner
node sees the gas state next to it, not the cell's mean.

At order 1 the next gas cell inwards (:func:`beside_gas_border_cell`) is reconstructed
linearly as at order 2 (the slopes (5.2c) with the limiter (5.8)): the fan near a vacuum
is self-similar in cell units, so the mean of that cell, taken as the inner node's state,
is an error that does not shrink with the mesh (docs/theory.md, the gas border).
"""

from __future__ import annotations

import math

from numba import njit

from ..jit import INLINE, JIT
from ..materials import GAMMA, GAS, PHASE
from .grid import (
    BC_VACUUM, C_P, C_SP, C_SU, C_SV, C_U, C_V, CI_ROW, F_PL, F_PR, F_UL, F_UR, F_VL, F_VR,
    N_AVG_P, N_VM, N_VP, NI_VAC,
)

# which side of its vacuum node a border cell lies on
CELL_LEFT_OF_VACUUM, CELL_RIGHT_OF_VACUUM = -1.0, 1.0


@njit(**INLINE)
def beside_gas_border_cell(params, cell_i, node_f, j):
    """True for a gas cell j (not at a domain end) whose neighbour of the same material
    is a free border cell (<P> = 0 at that neighbour's other node, ``N_AVG_P`` of the
    current step) while cell j itself has no free border."""
    n = cell_i.shape[1]
    if j <= 0 or j >= n - 1:
        return False
    row = cell_i[CI_ROW, j]
    if int(params[row, PHASE]) != GAS:
        return False
    if node_f[N_AVG_P, j] == 0.0 or node_f[N_AVG_P, j + 1] == 0.0:
        return False
    return ((cell_i[CI_ROW, j - 1] == row and node_f[N_AVG_P, j - 1] == 0.0)
            or (cell_i[CI_ROW, j + 1] == row and node_f[N_AVG_P, j + 2] == 0.0))


@njit(**JIT)
def uniform_part(gamma, V, u, P, v_inner, side):
    """(V_0, u_0, P_0) of a gas cell with averages V, u, P read as a uniform part and a
    centred fan into the vacuum on its ``side`` (CELL_LEFT_OF_VACUUM: the vacuum is on
    the cell's right); ``v_inner`` is the estimate of V_0 (module docstring)."""
    a = (gamma - 1.0) / (gamma + 1.0)
    fan = min(max((V / v_inner - 1.0) / (1.0 / a - 1.0), 0.0), 1.0)
    v_0 = V / (1.0 - fan + fan / a)
    p_0 = P * (V / v_0) ** gamma
    c_0 = math.sqrt(gamma * p_0 * v_0)
    c_avg = c_0 * (1.0 - fan + fan / (1.0 + a))
    # u_avg = J + side 2 c_avg/(gamma - 1) and u_0 = J + side 2 c_0/(gamma - 1)
    u_0 = u + side * 2.0 * (c_0 - c_avg) / (gamma - 1.0)
    return v_0, u_0, p_0


@njit(**JIT)
def _fan_faces(params, cell_f, cell_i, node_f, node_i, faces, j, inner, side):
    """Set the faces of gas cell j next to a vacuum to its uniform part (module
    docstring), if its inner node ``inner`` is a closed interior node."""
    n = cell_f.shape[1]
    row = cell_i[CI_ROW, j]
    if int(params[row, PHASE]) != GAS or inner <= 0 or inner >= n or node_i[NI_VAC, inner] != 0:
        return
    neighbour = j - 1 if side < 0.0 else j + 1
    if cell_i[CI_ROW, neighbour] == row:
        v_inner = cell_f[C_V, neighbour]
    else:
        v_inner = node_f[N_VP, inner] if side < 0.0 else node_f[N_VM, inner]
    if not v_inner > 0.0:
        return
    v_0, u_0, p_0 = uniform_part(params[row, GAMMA], cell_f[C_V, j], cell_f[C_U, j],
                                 cell_f[C_P, j], v_inner, side)
    cell_f[C_SV, j] = 0.0
    cell_f[C_SU, j] = 0.0
    cell_f[C_SP, j] = 0.0
    faces[F_VL, j] = v_0
    faces[F_UL, j] = u_0
    faces[F_PL, j] = p_0
    faces[F_VR, j] = v_0
    faces[F_UR, j] = u_0
    faces[F_PR, j] = p_0


@njit(**INLINE)
def any_open_vacuum(node_i):
    """Whether any node (the two ends included) has an open vacuum (``NI_VAC``)."""
    flags = 0
    for i in range(node_i.shape[1]):
        flags |= node_i[NI_VAC, i]
    return flags != 0


@njit(**JIT)
def gas_border_faces(params, cell_f, cell_i, node_f, node_i, faces, bc_kind):
    """The faces of every gas cell next to an open vacuum (an interior vacuum node, a
    vacuum boundary or a wall the gas has left) at the start of a step; a serial pass in
    node order. A cell between two vacuums keeps its faces.

    A grid without an open vacuum is told apart first by a scan that only ORs the
    vacuum flags (no branch per node, so the compiler vectorises it): the pass runs
    between two parallel loops of every step, on one thread."""
    n = cell_f.shape[1]
    if not (bc_kind[0] == BC_VACUUM or bc_kind[1] == BC_VACUUM or any_open_vacuum(node_i)):
        return
    for i in range(n + 1):
        free = node_i[NI_VAC, i] != 0
        if i == 0 or i == n:
            free = free or bc_kind[0 if i == 0 else 1] == BC_VACUUM
        if not free:
            continue
        if i > 0:
            _fan_faces(params, cell_f, cell_i, node_f, node_i, faces, i - 1, i - 1,
                       CELL_LEFT_OF_VACUUM)
        if i < n:
            _fan_faces(params, cell_f, cell_i, node_f, node_i, faces, i, i + 1,
                       CELL_RIGHT_OF_VACUUM)
