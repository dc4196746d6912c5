"""Time-step restrictions (5.10)-(5.12).

(5.10) no wave from one end of a slab meets one from the other end within the step:
``dt <= CFL dm / (2 max(W_left_end, W_right_end))`` (``STEP_RULE_PAPER``, the default).
``STEP_RULE_GODUNOV`` drops the factor 2: ``dt <= CFL dm / max(W_left_end, W_right_end)``,
no wave crosses the whole slab within the step, which is what keeps the time averages
(5.1d,e) of the node values exact (``[run] step_rule``, ``docs/performance.md``). (5.11) and (5.12) are enforced
exactly, not estimated: with the time-averaged node velocities (which themselves depend
on dt through (5.1d)) every slab must keep a positive width and every open vacuum a gap
above -eps/2 (an overlap below half the vacuum tolerance); the step is shortened until
both hold. A vacuum that would close by more within the step sets the step to the time
at which its faces overlap by eps/4 (:func:`closing_time`). A gas cell must also keep a
positive internal energy.

The node loop takes the minimum of (5.10) over its slab ends as it solves
(:func:`cfl_bound`); :func:`choose_time_step` adds the two domain ends and shortens the
step. Its check of each slab computes the time-averaged node values (5.1d,e) at the
candidate step anyway, so it stores them (:func:`average_node`): after it returns they
belong to the step it returned.
"""

from __future__ import annotations

import math

from numba import njit, prange

from ..jit import INLINE, JIT, loop_kernels, pick_loop
from ..materials import GAS, PHASE
from .fracture import contact_band
from .grid import (
    GEOMETRY_PLANAR, C_DM, C_E, C_U, C_V, CI_ROW, N_AVG_P, N_AVG_U_MINUS, N_AVG_U_PLUS, N_AVG_V_MINUS,
    N_AVG_V_PLUS, N_CM, N_CP, N_PGUESS, N_PS, N_PT, N_USM, N_USP, N_UTM, N_UTP, N_VM, N_VP,
    N_WM, N_WP, N_XM, N_XP, NI_VAC,
)
from .geometry import cell_ends, local_mass
from .update import (
    half_step_average, is_free_gas_border, planar_lambda, planar_weight, updated_cell,
    updated_energy, updated_velocity, updated_volume,
)

MAX_REDUCTIONS = 60

#: The kernels' ``step_rule`` argument: (5.10) as printed, or without its factor 2.
STEP_RULE_PAPER = 0
STEP_RULE_GODUNOV = 1
#: ``[run] step_rule`` names and their codes.
STEP_RULES = {"paper": STEP_RULE_PAPER, "godunov": STEP_RULE_GODUNOV}


@njit(**INLINE)
def cfl_bound(dt, cfl, step_rule, dm, w):
    """min(dt, (5.10) for a slab end of mass dm whose leading wave has speed w); with
    ``STEP_RULE_GODUNOV`` the bound without the factor 2, cfl dm / w."""
    if not w > 0.0:
        return dt
    if step_rule == STEP_RULE_GODUNOV:
        return min(dt, cfl * dm / w)
    return min(dt, cfl * dm / (2.0 * w))


@njit(**INLINE)
def node_cfl_bound(dt, cfl, step_rule, dm_left, w_left, dm_right, w_right):
    """:func:`cfl_bound` of the two slab ends at a node (masses ``dm_left``, ``dm_right``,
    leading wave speeds ``w_left``, ``w_right``). Where both speeds are the same (a quiet
    node) it divides once: cfl dm / w rounds monotonically in dm > 0, so the smaller
    mass gives the smaller of the two bounds, the same number."""
    if w_left == w_right:
        return cfl_bound(dt, cfl, step_rule, min(dm_left, dm_right), w_left)
    return cfl_bound(cfl_bound(dt, cfl, step_rule, dm_left, w_left), cfl, step_rule,
                     dm_right, w_right)


@njit(**INLINE)
def cell_mass(cell_f, node_f, j, geometry):
    """Cell j's mass in the local planar mass coordinate (dm planar), the mass of the
    step bound (5.10) (:func:`emuscl.scheme.geometry.local_mass`)."""
    x_left, x_right = cell_ends(node_f, j)
    return local_mass(geometry, cell_f[C_DM, j], x_left, x_right)


@njit(**INLINE)
def average_node(node_f, node_i, i, dt):
    """<u>, <P> (5.1d,e) and <V> (V_t = -P_t/C*^2 along the node) on both sides of node i.

    The next step's root-finder starts at a closed interior node from the GRP's
    prediction P* + dt (dP/dt)* of its pressure at the end of this step."""
    if 0 < i < node_f.shape[1] - 1 and node_i[NI_VAC, i] == 0:
        node_f[N_PGUESS, i] = node_f[N_PS, i] + dt * node_f[N_PT, i]
    node_f[N_AVG_U_MINUS, i] = half_step_average(node_f[N_USM, i], node_f[N_UTM, i], dt)
    node_f[N_AVG_U_PLUS, i] = half_step_average(node_f[N_USP, i], node_f[N_UTP, i], dt)
    node_f[N_AVG_P, i] = half_step_average(node_f[N_PS, i], node_f[N_PT, i], dt)
    cm = node_f[N_CM, i]
    cp = node_f[N_CP, i]
    node_f[N_AVG_V_MINUS, i] = node_f[N_VM, i] - (0.5 * dt * node_f[N_PT, i] / (cm * cm) if cm > 0.0 else 0.0)
    node_f[N_AVG_V_PLUS, i] = node_f[N_VP, i] - (0.5 * dt * node_f[N_PT, i] / (cp * cp) if cp > 0.0 else 0.0)


@njit(**INLINE)
def closing_time(node_f, node_i, i, dt, eps, band):
    """(5.12) at node i: inf unless an open vacuum there would overlap by more than eps/2
    at some time within dt; then the time at which its gap first reaches band/4 (or, for
    a gap already below that, the time halfway from it to -eps/2). ``band`` is the gap
    below which the node counts as closed (:func:`emuscl.scheme.fracture.contact_band`).

    Within a step each border follows x(s) = x + s u* + s^2 (du/dt)*/2, the path whose
    mean velocity over the step is (5.1d); the gap g(s) = gap - s a - s^2 b/2 with
    a = u*_- - u*_+ and b = (du/dt)*_- - (du/dt)*_+ is a parabola, and its crossing of the
    target is solved exactly. (Estimating it from the mean closing speed over the
    candidate step lands short of the target when the borders accelerate towards each
    other, and the next step chases the same gap again: steps shrinking geometrically.)"""
    if node_i[NI_VAC, i] == 0:
        return math.inf
    gap = node_f[N_XP, i] - node_f[N_XM, i]
    a = node_f[N_USM, i] - node_f[N_USP, i]
    b = node_f[N_UTM, i] - node_f[N_UTP, i]
    lowest = gap - dt * (a + 0.5 * dt * b)
    if b < 0.0 and 0.0 < -a / b < dt:  # the gap is smallest inside the step
        lowest = gap + 0.5 * a * a / b
    if not lowest < -0.5 * eps:
        return math.inf
    target = 0.25 * band if gap > 0.25 * band else 0.5 * (gap - 0.5 * eps)
    excess = gap - target
    disc = a * a + 2.0 * b * excess
    if disc < 0.0:  # rounding only: the gap reaches -eps/2, so it reaches the target
        disc = 0.0
    root = a + math.sqrt(disc)
    return 2.0 * excess / root if root > 0.0 else dt * 0.5


@njit(**INLINE)
def cell_violation(params, cell_f, cell_i, node_f, node_i, j, n, dt, eps, geometry, gravity):
    """:func:`_violation` at cell j of n (and its left node; the last cell also its right
    one): (the closing time (5.12), inf if none, 1 if the cell breaks (5.11) or its
    energy else 0); ``gravity`` as in :func:`emuscl.scheme.update.updated_cell`.

    Only an open vacuum has a closing time, so the contact band is looked up there only;
    planar, (5.1a) is checked first and (5.1b,c) only for a gas cell, the only phase
    whose energy is checked (docs/kernels.md, "Planar loops")."""
    average_node(node_f, node_i, j, dt)
    shorter = math.inf
    if node_i[NI_VAC, j] != 0:
        band = contact_band(params, cell_f, cell_i, node_i, j, eps)
        shorter = closing_time(node_f, node_i, j, dt, eps, band)
    if j == n - 1:
        average_node(node_f, node_i, n, dt)
        shorter = min(shorter, closing_time(node_f, node_i, n, dt, eps, eps))
    # node j + 1 may be averaged by another thread: recompute, do not read, its averages
    u_left = half_step_average(node_f[N_USP, j], node_f[N_UTP, j], dt)
    u_right = half_step_average(node_f[N_USM, j + 1], node_f[N_UTM, j + 1], dt)
    row = cell_i[CI_ROW, j]
    if geometry == GEOMETRY_PLANAR:
        lam = planar_lambda(cell_f, j, dt)
        if not updated_volume(cell_f[C_V, j], lam, u_left, u_right) > 0.0:
            return shorter, 1
        if int(params[row, PHASE]) != GAS:
            return shorter, 0
        p_left = half_step_average(node_f[N_PS, j], node_f[N_PT, j], dt)
        p_right = half_step_average(node_f[N_PS, j + 1], node_f[N_PT, j + 1], dt)
        weight = planar_weight(cell_f, j) if gravity else 0.0
        u_new = updated_velocity(cell_f[C_U, j], lam, p_left, p_right, weight)
        E_new = updated_energy(cell_f[C_E, j], lam, u_left, u_right, p_left, p_right, weight)
    else:
        p_left = half_step_average(node_f[N_PS, j], node_f[N_PT, j], dt)
        p_right = half_step_average(node_f[N_PS, j + 1], node_f[N_PT, j + 1], dt)
        V_new, u_new, E_new = updated_cell(params, row, cell_f, node_f, j, geometry, gravity,
                                           dt, u_left, u_right, p_left, p_right)
        if not V_new > 0.0:
            return shorter, 1
        if int(params[row, PHASE]) != GAS:
            return shorter, 0
    if not is_free_gas_border(params, row, p_left, p_right) and not E_new - 0.5 * u_new * u_new > 0.0:
        return shorter, 1
    return shorter, 0


def _violation(params, cell_f, cell_i, node_f, node_i, dt, eps, geometry, gravity):
    """0 if dt is admissible; otherwise a shorter candidate step (> 0) or -1 to halve.
    Stores every node's time averages at dt (:func:`average_node`).

    Both reductions (a count and a minimum) are exact in any order. The planar loops are
    copies of their own (:func:`cell_violation` inlined with the constant
    ``GEOMETRY_PLANAR``, one of them without gravity: docs/kernels.md, "Planar loops")."""
    shorter = dt
    bad = 0
    n = cell_f.shape[1]
    if geometry == GEOMETRY_PLANAR and gravity == 0:
        for j in prange(n):
            if j < 0:  # never (see emuscl.jit.loop_kernels)
                continue
            closing, broken = cell_violation(params, cell_f, cell_i, node_f, node_i, j, n, dt,
                                             eps, GEOMETRY_PLANAR, False)
            shorter = min(shorter, closing)
            bad += broken
    elif geometry == GEOMETRY_PLANAR:
        for j in prange(n):
            if j < 0:  # never (see emuscl.jit.loop_kernels)
                continue
            closing, broken = cell_violation(params, cell_f, cell_i, node_f, node_i, j, n, dt,
                                             eps, GEOMETRY_PLANAR, True)
            shorter = min(shorter, closing)
            bad += broken
    else:
        for j in prange(n):
            if j < 0:  # never (see emuscl.jit.loop_kernels)
                continue
            closing, broken = cell_violation(params, cell_f, cell_i, node_f, node_i, j, n, dt,
                                             eps, geometry, True)
            shorter = min(shorter, closing)
            bad += broken
    if bad > 0:
        return -1.0
    if shorter < dt:
        return shorter
    return 0.0


violation, violation_parallel = loop_kernels(_violation)


@njit(**JIT)
def choose_time_step(params, cell_f, cell_i, node_f, node_i, cfl, step_rule, dt_nodes, eps,
                     threads, geometry, gravity):
    """The step: (5.10) from ``dt_nodes`` (the interior nodes' bound, see
    :func:`cfl_bound`) and the domain's end nodes, then shortened until (5.11) and (5.12)
    hold exactly. Leaves the time averages at the returned step in ``node_f``.

    ``step_rule`` is ``STEP_RULE_PAPER`` or ``STEP_RULE_GODUNOV`` (:func:`cfl_bound`);
    ``threads`` as in :func:`emuscl.scheme.step.advance`: None for the serial loops;
    ``geometry`` and ``gravity`` are ``Grid.bc_kind[BK_GEOMETRY]`` and
    ``Grid.bc_kind[BK_GRAVITY]``."""
    n = cell_f.shape[1]
    dt = cfl_bound(dt_nodes, cfl, step_rule, cell_mass(cell_f, node_f, 0, geometry),
                   node_f[N_WP, 0])
    dt = cfl_bound(dt, cfl, step_rule, cell_mass(cell_f, node_f, n - 1, geometry),
                   node_f[N_WM, n])
    for _ in range(MAX_REDUCTIONS):
        verdict = pick_loop(threads, violation, violation_parallel)(
            params, cell_f, cell_i, node_f, node_i, dt, eps, geometry, gravity)
        if verdict == 0.0:
            return dt
        if verdict < 0.0:
            dt *= 0.5
        else:
            dt = verdict
    return -dt
