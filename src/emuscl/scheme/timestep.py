"""Time-step restrictions (5.10)-(5.12).

(5.10) no wave from one end of a slab meets one from the other end within the step:
``dt <= CFL dm / (2 max(W_left_end, W_right_end))``. (5.11) and (5.12) are enforced
exactly, not estimated: with the time-averaged node velocities (which themselves depend
on dt through (5.1d)) every slab must keep a positive width and every open vacuum a
non-negative gap; the step is shortened until both hold. A vacuum that would close
within the step sets the step to its closing time (5.12). A gas cell must also keep a
positive internal energy.
"""

from __future__ import annotations

from numba import njit, prange

from ..eos import JIT, loop_kernels
from ..materials import GAS, PHASE
from .grid import (
    C_DM, C_E, C_U, C_V, CI_ROW, N_APM, N_APP, N_USM, N_USP, N_UTM, N_UTP,
    N_PSM, N_PSP, N_PTM, N_PTP, N_WM, N_WP, N_XM, N_XP, NI_VAC,
)

MAX_REDUCTIONS = 60


def _cfl_time_step(cell_f, node_f, cfl, dt_max):
    """(5.10) over all cells."""
    dt = dt_max
    for j in prange(cell_f.shape[1]):
        w = max(node_f[N_WP, j], node_f[N_WM, j + 1])
        if w > 0.0:
            dt = min(dt, cfl * cell_f[C_DM, j] / (2.0 * w))
    return dt


cfl_time_step, cfl_time_step_parallel = loop_kernels(_cfl_time_step)


def _violation(params, cell_f, cell_i, node_f, node_i, dt, eps):
    """0 if dt is admissible; otherwise a shorter candidate step (> 0) or -1 to halve.

    Both reductions (a count and a minimum) are exact in any order."""
    shorter = dt
    bad = 0
    n = cell_f.shape[1]
    for j in prange(n):
        u_left = node_f[N_USP, j] + 0.5 * dt * node_f[N_UTP, j]
        u_right = node_f[N_USM, j + 1] + 0.5 * dt * node_f[N_UTM, j + 1]
        lam = dt / cell_f[C_DM, j]
        V_new = cell_f[C_V, j] + lam * (u_right - u_left)
        if not V_new > 0.0:
            bad += 1
        elif int(params[cell_i[CI_ROW, j], PHASE]) == GAS:
            p_left = node_f[N_PSP, j] + 0.5 * dt * node_f[N_PTP, j]
            p_right = node_f[N_PSM, j + 1] + 0.5 * dt * node_f[N_PTM, j + 1]
            u_new = cell_f[C_U, j] - lam * (p_right - p_left)
            E_new = cell_f[C_E, j] - lam * (u_right * p_right - u_left * p_left)
            if not E_new - 0.5 * u_new * u_new > 0.0:
                bad += 1
    for i in prange(node_f.shape[1]):
        if node_i[NI_VAC, i] != 0:
            gap = node_f[N_XP, i] - node_f[N_XM, i]
            u_minus = node_f[N_USM, i] + 0.5 * dt * node_f[N_UTM, i]
            u_plus = node_f[N_USP, i] + 0.5 * dt * node_f[N_UTP, i]
            closing = u_minus - u_plus
            if closing > 0.0 and gap - closing * dt < -0.5 * eps:
                shorter = min(shorter, (gap + 0.25 * eps) / closing)
    if bad > 0:
        return -1.0
    if shorter < dt:
        return shorter
    return 0.0


violation, violation_parallel = loop_kernels(_violation)


@njit(**JIT)
def choose_time_step(params, cell_f, cell_i, node_f, node_i, cfl, dt_max, eps, threads):
    """The step: (5.10), then shortened until (5.11) and (5.12) hold exactly.

    ``threads`` as in :func:`emuscl.scheme.step.advance`: None for the serial loops."""
    if threads is None:
        dt = cfl_time_step(cell_f, node_f, cfl, dt_max)
    else:
        dt = cfl_time_step_parallel(cell_f, node_f, cfl, dt_max)
    for _ in range(MAX_REDUCTIONS):
        if threads is None:
            verdict = violation(params, cell_f, cell_i, node_f, node_i, dt, eps)
        else:
            verdict = violation_parallel(params, cell_f, cell_i, node_f, node_i, dt, eps)
        if verdict == 0.0:
            return dt
        if verdict < 0.0:
            dt *= 0.5
        else:
            dt = verdict
    return -dt
