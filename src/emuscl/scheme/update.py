"""The conservative update (5.1) of the cells with the time-averaged node values (5.1d,e).

Its one home: :func:`update_cells` applies it at the end of a step, and the step
check of :mod:`emuscl.scheme.timestep` (5.11) evaluates it at a candidate step with the
same helpers, so both see the same numbers.
"""

from __future__ import annotations

import math

from numba import njit, prange

from ..eos import cell_pressure, gas_energy, gas_isentropic_pressure
from ..jit import INLINE, loop_kernels
from ..deviator import solid_stress_update
from ..materials import GAS, PHASE, SOLID
from .geometry import cell_ends, cell_hoop_strain, geometric_update, hoop_pressure
from .grid import (
    GEOMETRY_CYLINDRICAL, GEOMETRY_PLANAR, C_DM, C_E, C_HG, C_P, C_TAU, C_TAU_TZ, C_U, C_V,
    CI_ROW, D_INDEX, D_WHAT, FAILED_CELL, N_AVG_P, N_AVG_U_MINUS, N_AVG_U_PLUS, STEP_NONFINITE,
    STEP_OK,
)


@njit(**INLINE)
def half_step_average(value, rate, dt):
    """The mean over a step of a star value that changes at ``rate`` (5.1d,e)."""
    return value + 0.5 * dt * rate


@njit(**INLINE)
def updated_volume(V, lam, u_left, u_right):
    """(5.1a): V + (dt/dm) (<u>_right - <u>_left); ``lam`` is dt/dm."""
    return V + lam * (u_right - u_left)


@njit(**INLINE)
def updated_velocity(u, lam, p_left, p_right, weight):
    """(5.1b) with the body force: u - (dt/dm) (<P>_right - <P>_left - g dm); ``weight``
    is the cell's g dm (``2 C_HG``, 0 without gravity: then (5.1b) as written).
    docs/theory.md, "Gravity"."""
    if weight == 0.0:
        return u - lam * (p_right - p_left)
    return u - lam * (p_right - p_left - weight)


@njit(**INLINE)
def updated_energy(E, lam, u_left, u_right, p_left, p_right, weight):
    """(5.1c): E - (dt/dm) (<u P>_right - <u P>_left) with <u P> = <u><P>, and with the
    body force's work g dm (<u>_left + <u>_right)/2 (the rate at which the cell's
    centre x_c = (x_left + x_right)/2 moves: E - g x_c summed over the cells is then
    conserved between walls, :func:`emuscl.scheme.diagnostics.total_energy`)."""
    if weight == 0.0:
        return E - lam * (u_right * p_right - u_left * p_left)
    return E - lam * (u_right * p_right - u_left * p_left - 0.5 * weight * (u_left + u_right))


@njit(**INLINE)
def is_free_gas_border(params, row, p_left, p_right):
    """True for a gas cell with a free border: <P> = 0 at one of its nodes (a vacuum's
    border (3.15), a vacuum boundary or a wall the gas has left). Such a cell is updated
    on its isentrope (:func:`_update_cells`)."""
    return int(params[row, PHASE]) == GAS and (p_left == 0.0 or p_right == 0.0)


@njit(**INLINE)
def planar_lambda(cell_f, j, dt):
    """dt/dm of cell j, the factor of the planar update (5.1)."""
    return dt / cell_f[C_DM, j]


@njit(**INLINE)
def planar_weight(cell_f, j):
    """The body force g dm of cell j in (5.1b,c) (``2 C_HG``, 0 without gravity)."""
    return 2.0 * cell_f[C_HG, j]


@njit(**INLINE)
def updated_cell(params, row, cell_f, node_f, j, geometry, gravity, dt, u_left, u_right,
                 p_left, p_right):
    """(V, u, E) of cell j after the step: (5.1) planar, the area-weighted update of
    :func:`emuscl.scheme.geometry.geometric_update` off planar. ``gravity`` False: the
    grid has none (``Grid.bc_kind[BK_GRAVITY]``), so C_HG is not read."""
    V = cell_f[C_V, j]
    if geometry == GEOMETRY_PLANAR:
        lam = planar_lambda(cell_f, j, dt)
        weight = planar_weight(cell_f, j) if gravity else 0.0
        return (updated_volume(V, lam, u_left, u_right),
                updated_velocity(cell_f[C_U, j], lam, p_left, p_right, weight),
                updated_energy(cell_f[C_E, j], lam, u_left, u_right, p_left, p_right, weight))
    x_left, x_right = cell_ends(node_f, j)
    p_hoop = hoop_pressure(params, row, cell_f, j, geometry, dt, x_left, x_right, u_left,
                           u_right, p_left, p_right)
    return geometric_update(geometry, V, cell_f[C_U, j], cell_f[C_E, j], dt, cell_f[C_DM, j],
                            x_left, x_right, u_left, u_right, p_left, p_right, p_hoop)


@njit(**INLINE)
def update_cell(params, cell_f, cell_i, node_f, j, dt, geometry, gravity):
    """:func:`_update_cells` at cell j; returns 1 if the cell would leave its EOS (then
    it is kept), else 0."""
    row = cell_i[CI_ROW, j]
    u_left = node_f[N_AVG_U_PLUS, j]
    u_right = node_f[N_AVG_U_MINUS, j + 1]
    p_left = node_f[N_AVG_P, j]
    p_right = node_f[N_AVG_P, j + 1]
    V_old = cell_f[C_V, j]
    tau_tz_new = 0.0
    V_new, u_new, E_new = updated_cell(params, row, cell_f, node_f, j, geometry, gravity, dt,
                                       u_left, u_right, p_left, p_right)
    phase = int(params[row, PHASE])
    if is_free_gas_border(params, row, p_left, p_right):
        # on the isentrope (3.19b), as water and solids: decoding e = E - u^2/2 from
        # the average of a fan into vacuum would add half its velocity variance to e
        P_new = gas_isentropic_pressure(params, row, V_old, cell_f[C_P, j], V_new)
        E_new = gas_energy(params, row, V_new, u_new, P_new)
        tau_new = 0.0
    elif geometry == GEOMETRY_PLANAR or phase != SOLID:
        P_new, tau_new = cell_pressure(params, row, V_old, cell_f[C_TAU, j], V_new, u_new,
                                       E_new)
    else:
        x_left, x_right = cell_ends(node_f, j)
        P_new, tau_new, tau_tz_new = solid_stress_update(
            params, row, V_old, cell_f[C_TAU, j], cell_f[C_TAU_TZ, j], V_new, u_new, E_new,
            cell_hoop_strain(dt, x_left, x_right, u_left, u_right), geometry)
    if not (V_new > 0.0 and math.isfinite(P_new) and math.isfinite(u_new)):
        return 1
    cell_f[C_V, j] = V_new
    cell_f[C_U, j] = u_new
    cell_f[C_E, j] = E_new
    cell_f[C_P, j] = P_new
    if phase == SOLID:  # a fluid's tau is 0 from the start (build_grid) and stays 0
        cell_f[C_TAU, j] = tau_new
    if geometry == GEOMETRY_CYLINDRICAL:
        cell_f[C_TAU_TZ, j] = tau_tz_new
    return 0


def _update_cells(params, cell_f, cell_i, node_f, dt, diag, geometry, gravity):
    """Conservative update (5.1) and cell pressures (5.4)-(5.6) (off planar the
    area-weighted update, :func:`updated_cell`); the nodes move (5.7) in
    the next pass (:func:`emuscl.scheme.step.new_slopes`), so that they stay where they
    were when a cell fails.

    Off planar a solid's shear follows the deviator update with its hoop strain
    (:func:`emuscl.deviator.solid_stress_update`: tau, and in a cylinder tau_tz, row
    ``C_TAU_TZ``); planar cells and fluids use (5.4)-(5.6) as written.

    A gas cell with a free border (:func:`is_free_gas_border`) keeps its entropy: its
    pressure follows the isentrope through its state at the step's start and E is
    reset to match (it loses the kinetic energy of its sub-cell velocity spread).

    A cell that would leave its EOS is kept; the first such cell is reported (a minimum
    over the cells, exact in any order). ``gravity``: ``Grid.bc_kind[BK_GRAVITY]``.

    The planar loops are copies of their own (:func:`update_cell` inlined with the
    constant ``GEOMETRY_PLANAR``, so the compiler drops the geometric branches from them,
    and one of them without gravity: docs/kernels.md, "Planar loops")."""
    n = cell_f.shape[1]
    first = n
    if geometry == GEOMETRY_PLANAR and gravity == 0:
        for j in prange(n):
            if j < 0:  # never (see emuscl.jit.loop_kernels)
                continue
            if update_cell(params, cell_f, cell_i, node_f, j, dt, GEOMETRY_PLANAR, False) != 0:
                first = min(first, j)
    elif geometry == GEOMETRY_PLANAR:
        for j in prange(n):
            if j < 0:  # never (see emuscl.jit.loop_kernels)
                continue
            if update_cell(params, cell_f, cell_i, node_f, j, dt, GEOMETRY_PLANAR, True) != 0:
                first = min(first, j)
    else:
        for j in prange(n):
            if j < 0:  # never (see emuscl.jit.loop_kernels)
                continue
            if update_cell(params, cell_f, cell_i, node_f, j, dt, geometry, True) != 0:
                first = min(first, j)
    if first < n:
        diag[D_INDEX] = first
        diag[D_WHAT] = FAILED_CELL
        return STEP_NONFINITE
    return STEP_OK


update_cells, update_cells_parallel = loop_kernels(_update_cells)
