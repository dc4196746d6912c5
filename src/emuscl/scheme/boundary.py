"""Boundary nodes: vacuum (free surface), rigid wall, transmissive, velocity u(t),
pressure p(t); :func:`solve_boundary` solves node 0 or node n of a step.

The material lies on side ``sign`` of the boundary node (MATERIAL_RIGHT: the domain's
left end; MATERIAL_LEFT: the domain's right end). A wall or piston that the material would have
to pull is left behind: the boundary node opens like an interior vacuum node (its
``x`` on the outer side follows the wall) and closes again when the material returns.
"""

from __future__ import annotations

import math

from numba import njit

from ..eos import lagrangian_sound_speed
from ..jit import INLINE, JIT
from ..materials import PHASE, SOLID
from ..riemann.exact import (
    INVALID_STATE,
    OK,
    free_border,
    solve_side_given_pressure,
    solve_side_given_velocity,
    state_is_valid,
)
from ..riemann.grp import (
    acoustic_row,
    border_pressure_derivative,
    border_velocity_derivative,
    border_velocity_given_pressure,
)
from ..riemann.wavecurves import side_state
from .events import record_event
from .fracture import node_threshold
from .geometry import area, border_pressure_source, border_velocity_source, side_shear
from .grid import (
    BC_PRESSURE, BC_TRANSMISSIVE, BC_VACUUM, C_DM, GEOMETRY_PLANAR, C_SP, C_SU, CAUSE_RIEMANN, CI_ROW,
    EVENT_CLOSE, EVENT_OPEN, F_PL, F_PR, F_TL, F_TR, F_UL, F_UR, F_VL, F_VR, N_CM, N_CP,
    N_PS, N_PT, N_USM, N_USP, N_UTM, N_UTP, N_VM, N_VP, N_WM, N_WP, N_XM, N_XP, NI_VAC,
    STEP_OK, STEP_RIEMANN_FAILED,
)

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
def free_surface(params, row, V, u, P, tau, sign):
    """The material's border next to a vacuum (3.15): (status, u*, V*, C*, W, GRP row).

    ``sign`` (float) is MATERIAL_RIGHT (+1.0) when the material lies right of the node,
    MATERIAL_LEFT (-1.0) left."""
    if not state_is_valid(params, row, V, u, P, tau):
        nan = math.nan
        return INVALID_STATE, nan, nan, nan, nan, (nan, nan, nan, nan)
    u_star, v_star, c_star, w, kind, grp_row = free_border(side_state(params, row, V, P, tau), u,
                                                           sign)
    return OK, u_star, v_star, c_star, w, grp_row


@njit(**JIT)
def boundary_node(params, kind, table, t, row, V, u, P, tau, sign, separated, gap, eps,
                  p_floor):
    """Solve a boundary node.

    Returns (status, separated, u_material, u_outside, P*, dP/dt prescribed,
    du/dt prescribed, V*, C*, W, GRP row (4.4a), mode) with mode one of ``BORDER_*``.
    """
    if kind == BC_VACUUM:
        status, u_b, v_star, c_star, w, grp_row = free_surface(params, row, V, u, P, tau, sign)
        return status, 0, u_b, u_b, 0.0, 0.0, 0.0, v_star, c_star, w, grp_row, BORDER_FREE
    if kind == BC_TRANSMISSIVE:
        c = lagrangian_sound_speed(params, row, V, P, tau)
        return OK, 0, u, u, P, 0.0, 0.0, V, c, c, acoustic_row(c), BORDER_TRANSMISSIVE
    value, rate = table_value(table, t)
    if kind == BC_PRESSURE:
        status, u_b, v_star, c_star, w, grp_row = solve_side_given_pressure(params, row, V, u, P, tau,
                                                                           value, sign)
        return (status, 0, u_b, u_b, value, rate, 0.0, v_star, c_star, w, grp_row,
                BORDER_PRESSURE)
    # wall (value 0) or prescribed velocity
    if separated and gap > eps:
        status, u_b, v_star, c_star, w, grp_row = free_surface(params, row, V, u, P, tau, sign)
        return status, 1, u_b, value, 0.0, 0.0, rate, v_star, c_star, w, grp_row, BORDER_FREE
    status, p_star, u_b, v_star, c_star, w, its, grp_row = solve_side_given_velocity(
        params, row, V, u, P, tau, value, sign, p_floor)
    if status != OK:
        return (status, 0, math.nan, value, math.nan, 0.0, rate, math.nan, math.nan, math.nan,
                grp_row, BORDER_VELOCITY)
    if math.isnan(p_star):  # the material moves away faster than the wall: it separates
        return OK, 1, u_b, value, 0.0, 0.0, rate, v_star, c_star, w, grp_row, BORDER_FREE
    return OK, 0, value, value, p_star, 0.0, rate, v_star, c_star, w, grp_row, BORDER_VELOCITY


@njit(**INLINE)
def _boundary_face(faces, n, right_end):
    """(node, cell, V, u, P, tau): the boundary node and the face state of its cell."""
    if right_end:
        j = n - 1
        return n, j, faces[F_VR, j], faces[F_UR, j], faces[F_PR, j], faces[F_TR, j]
    return 0, 0, faces[F_VL, 0], faces[F_UL, 0], faces[F_PL, 0], faces[F_TL, 0]


@njit(**INLINE)
def _boundary_separation(node_f, node_i, i, separated, right_end, events, n_events):
    """Store whether the material has left the wall or piston at node i; an opening or
    closing is an event (cause CAUSE_RIEMANN). On closing, the outer position joins the
    material's end. Returns the number of events."""
    was = node_i[NI_VAC, i]
    node_i[NI_VAC, i] = separated
    if separated != was:
        if separated == 0:
            if right_end:
                node_f[N_XM, i] = node_f[N_XP, i]
            else:
                node_f[N_XP, i] = node_f[N_XM, i]
        kind = EVENT_OPEN if separated != 0 else EVENT_CLOSE
        n_events = record_event(events, n_events, i, kind, CAUSE_RIEMANN)
    return n_events


@njit(**INLINE)
def _boundary_derivatives(order, mode, separated, grp_row, du_dr, dp_dr, sign, p_rate,
                          u_rate):
    """(du/dt of the material's border, dP/dt, du/dt of the outer side) of a boundary
    node: the GRP relations (4.6), (4.7) for a free border, (4.4a) on the material's
    side with the prescribed velocity or pressure rate otherwise (order 2; order 1 keeps
    the material's zero and only moves a wall or piston left behind at its own rate).
    Where the material touches the wall or piston both sides move together."""
    ut_mat = 0.0
    pt_mat = 0.0
    ut_out = u_rate if order == 2 else 0.0
    if order == 2:
        if mode == BORDER_FREE:
            ut_mat = border_velocity_derivative(grp_row, du_dr, dp_dr, sign)
        elif mode == BORDER_VELOCITY:
            ut_mat = u_rate
            pt_mat = border_pressure_derivative(grp_row, du_dr, dp_dr, sign, u_rate)
        elif mode == BORDER_PRESSURE:
            pt_mat = p_rate
            ut_mat = border_velocity_given_pressure(grp_row, du_dr, dp_dr, sign, p_rate)
            ut_out = ut_mat
        if separated == 0 and mode != BORDER_FREE:
            ut_out = ut_mat
    if separated == 0 and mode == BORDER_FREE:
        ut_out = ut_mat
    return ut_mat, pt_mat, ut_out


@njit(**INLINE)
def _geometric_sources(geometry, mode, separated, sign, x, c_star, v_star, u_mat, ut_mat,
                       pt_mat, ut_out, shear_g, hoop_shear):
    """(du/dt of the material's border, dP/dt, du/dt of the outer side) of a boundary
    node with the geometric sources (that of the pressure equation and, for a solid
    with shear modulus ``shear_g`` and radial-hoop difference ``hoop_shear``, the hoop
    acceleration): at a prescribed velocity they move P_t
    (:func:`emuscl.scheme.geometry.border_pressure_source`); where the pressure is held
    (free border, pressure boundary) they move u_t
    (:func:`emuscl.scheme.geometry.border_velocity_source`). Transmissive ends stay
    without derivatives."""
    if mode == BORDER_VELOCITY:
        pt_mat += border_pressure_source(geometry, x, c_star, v_star, u_mat, sign, shear_g,
                                         hoop_shear)
    elif mode == BORDER_FREE or mode == BORDER_PRESSURE:
        ut_mat += border_velocity_source(geometry, x, c_star, v_star, u_mat, sign, shear_g,
                                         hoop_shear)
        if separated == 0 or mode == BORDER_PRESSURE:
            ut_out = ut_mat
    return ut_mat, pt_mat, ut_out


@njit(**INLINE)
def _store_boundary(node_f, i, right_end, u_mat, u_out, p_star, ut_mat, ut_out, pt_mat,
                    v_star, c_star, w):
    """The star values of a boundary node: the material's end gets its border values
    and the leading wave speed W (for (5.10)); the outer end its own velocity, the same
    V* and C*, and W = 0."""
    if right_end:
        node_f[N_USM, i] = u_mat
        node_f[N_USP, i] = u_out
        node_f[N_PS, i] = p_star
        node_f[N_UTM, i] = ut_mat
        node_f[N_UTP, i] = ut_out
        node_f[N_PT, i] = pt_mat
        node_f[N_VM, i] = v_star
        node_f[N_CM, i] = c_star
        node_f[N_WM, i] = w
        node_f[N_VP, i] = v_star
        node_f[N_CP, i] = c_star
        node_f[N_WP, i] = 0.0
    else:
        node_f[N_USP, i] = u_mat
        node_f[N_USM, i] = u_out
        node_f[N_PS, i] = p_star
        node_f[N_UTP, i] = ut_mat
        node_f[N_UTM, i] = ut_out
        node_f[N_PT, i] = pt_mat
        node_f[N_VP, i] = v_star
        node_f[N_CP, i] = c_star
        node_f[N_WP, i] = w
        node_f[N_VM, i] = v_star
        node_f[N_CM, i] = c_star
        node_f[N_WM, i] = 0.0


@njit(**JIT)
def solve_boundary(params, cell_f, cell_i, node_f, node_i, faces, kind, table, t, eps,
                   sign, order, events, n_events, geometry):
    """Solve node 0 (``sign`` MATERIAL_RIGHT) or node n (MATERIAL_LEFT): the boundary
    problem (:func:`boundary_node`), the separation from a wall
    or piston, the time derivatives and the node's star values. Returns (status,
    number of events). Off planar (``geometry``) the material's slopes are taken in the
    local planar mass coordinate and the geometric sources added
    (:func:`_geometric_sources`); a wall at x = 0 is the centre (no source)."""
    right_end = sign < 0.0
    i, j, V, u, P, tau = _boundary_face(faces, cell_f.shape[1], right_end)
    row = cell_i[CI_ROW, j]
    gap = node_f[N_XP, i] - node_f[N_XM, i]
    p_floor = node_threshold(params, row, row, False)
    if int(params[row, PHASE]) == SOLID:
        p_floor = 0.0
    (status, separated, u_mat, u_out, p_star, p_rate, u_rate, v_star, c_star, w, grp_row,
     mode) = boundary_node(params, kind, table, t, row, V, u, P, tau, sign,
                           node_i[NI_VAC, i] != 0, gap, eps, p_floor)
    if status != OK:
        return STEP_RIEMANN_FAILED, n_events
    n_events = _boundary_separation(node_f, node_i, i, separated, right_end, events, n_events)
    x_mat = node_f[N_XM, i] if right_end else node_f[N_XP, i]
    scale = area(geometry, x_mat)
    du_dr = scale * cell_f[C_SU, j] / cell_f[C_DM, j]
    dp_dr = scale * cell_f[C_SP, j] / cell_f[C_DM, j]
    ut_mat, pt_mat, ut_out = _boundary_derivatives(order, mode, separated, grp_row, du_dr,
                                                   dp_dr, sign, p_rate, u_rate)
    if order == 2 and geometry != GEOMETRY_PLANAR:
        shear_g, hoop_shear = side_shear(params, row, cell_f, j)
        ut_mat, pt_mat, ut_out = _geometric_sources(geometry, mode, separated, sign, x_mat,
                                                    c_star, v_star, u_mat, ut_mat, pt_mat,
                                                    ut_out, shear_g, hoop_shear)
    _store_boundary(node_f, i, right_end, u_mat, u_out, p_star, ut_mat, ut_out, pt_mat,
                    v_star, c_star, w)
    return STEP_OK, n_events
