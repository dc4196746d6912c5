"""Boundary nodes: vacuum (free surface), rigid wall, transmissive, velocity u(t),
pressure p(t).

The material lies on side ``sign`` of the boundary node (+1: right, the domain's left
end; -1: left, the domain's right end). A wall or piston that the material would have
to pull is left behind: the boundary node opens like an interior vacuum node (its
``x`` on the outer side follows the wall) and closes again when the material returns.
"""

from __future__ import annotations

import math

from numba import njit

from ..eos import lagrangian_sound_speed
from ..jit import JIT
from ..riemann.exact import (
    INVALID_STATE,
    OK,
    free_border,
    solve_side_given_pressure,
    solve_side_given_velocity,
    state_is_valid,
)
from ..riemann.wavecurves import NO_WAVE, SHOCK, side_state
from .grid import BC_PRESSURE, BC_TRANSMISSIVE, BC_VACUUM

# How a boundary node's border is held (the ``mode`` of :func:`boundary_node`): free,
# P* = 0 (a vacuum, or a wall or piston the material has left, (4.7)); at a prescribed
# velocity; at a prescribed pressure; transmissive (no time derivatives).
BORDER_FREE, BORDER_VELOCITY, BORDER_PRESSURE, BORDER_TRANSMISSIVE = range(4)


@njit(**JIT)
def table_value(table, t):
    """Prescribed value and its time derivative at t (piecewise linear, held outside)."""
    n = table.shape[0]
    if n == 1 or t <= table[0, 0]:
        return table[0, 1], 0.0
    if t >= table[n - 1, 0]:
        return table[n - 1, 1], 0.0
    lo = 0
    hi = n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if table[mid, 0] <= t:
            lo = mid
        else:
            hi = mid
    slope = (table[hi, 1] - table[lo, 1]) / (table[hi, 0] - table[lo, 0])
    return table[lo, 1] + slope * (t - table[lo, 0]), slope


@njit(**JIT)
def free_surface(params, row, V, u, P, sign):
    """The material's border next to a vacuum (3.15): (status, u*, V*, C*, W, kind).

    ``sign`` (float) is MATERIAL_RIGHT (+1.0) when the material lies right of the node,
    MATERIAL_LEFT (-1.0) left."""
    if not state_is_valid(params, row, V, u, P):
        return INVALID_STATE, math.nan, math.nan, math.nan, math.nan, NO_WAVE
    u_star, v_star, c_star, w, kind = free_border(side_state(params, row, V, P), u, sign)
    return OK, u_star, v_star, c_star, w, kind


@njit(**JIT)
def boundary_node(params, kind, table, t, row, V, u, P, sign, separated, gap, eps, p_floor):
    """Solve a boundary node.

    Returns (status, separated, u_material, u_outside, P*, dP/dt prescribed,
    du/dt prescribed, V*, C*, W, wave kind, mode) with mode one of ``BORDER_*``.
    """
    if kind == BC_VACUUM:
        status, u_b, v_star, c_star, w, wave = free_surface(params, row, V, u, P, sign)
        return status, 0, u_b, u_b, 0.0, 0.0, 0.0, v_star, c_star, w, wave, BORDER_FREE
    if kind == BC_TRANSMISSIVE:
        c = lagrangian_sound_speed(params, row, V, P)
        return OK, 0, u, u, P, 0.0, 0.0, V, c, c, NO_WAVE, BORDER_TRANSMISSIVE
    value, rate = table_value(table, t)
    if kind == BC_PRESSURE:
        status, u_b, v_star, c_star, w = solve_side_given_pressure(params, row, V, u, P, value, sign)
        return status, 0, u_b, u_b, value, rate, 0.0, v_star, c_star, w, SHOCK, BORDER_PRESSURE
    # wall (value 0) or prescribed velocity
    if separated and gap > eps:
        status, u_b, v_star, c_star, w, wave = free_surface(params, row, V, u, P, sign)
        return status, 1, u_b, value, 0.0, 0.0, rate, v_star, c_star, w, wave, BORDER_FREE
    status, p_star, u_b, v_star, c_star, w, its = solve_side_given_velocity(
        params, row, V, u, P, value, sign, p_floor)
    if status != OK:
        return (status, 0, math.nan, value, math.nan, 0.0, rate, math.nan, math.nan, math.nan,
                NO_WAVE, BORDER_VELOCITY)
    if math.isnan(p_star):  # the material moves away faster than the wall: it separates
        return OK, 1, u_b, value, 0.0, 0.0, rate, v_star, c_star, w, SHOCK, BORDER_FREE
    return OK, 0, value, value, p_star, 0.0, rate, v_star, c_star, w, SHOCK, BORDER_VELOCITY
