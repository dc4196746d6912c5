"""Many E-MUSCL steps in one kernel call, with the per-step diagnostics.

Calling :func:`emuscl.scheme.step.advance` from Python costs tens of microseconds a
step in argument handling alone; :func:`advance_many` loops in compiled code until a
target time, a full step buffer, a nearly full event buffer, or a failure.
"""

from __future__ import annotations

from numba import njit

from ..eos import JIT, pick_loop
from .diagnostics import (
    N_DIAG, first_tangled_node, probe_values, step_diagnostics, step_diagnostics_parallel,
)
from .grid import STEP_OK, STEP_TANGLED
from .step import (
    D_INDEX, D_WHAT, accumulate_damage, accumulate_damage_parallel, advance_from_faces,
    new_slopes, new_slopes_parallel, reconstruct_faces, reconstruct_faces_parallel,
    solve_boundary, update_cells, update_cells_parallel,
)
from .timestep import choose_time_step

# Columns of a step row: t after the step, dt, the diagnostics, then 3 per probe.
S_T, S_DT = 0, 1
S_DIAG = 2
# Columns of an event row.
E_NODE, E_KIND, E_CAUSE, E_T = range(4)
# Monitor slots: the lowest pressure ever carried by a closed cracked node.
M_CRACKED_MIN_P = 0


@njit(**JIT)
def advance_many(params, cell_f, cell_i, node_f, node_i, bc_kind, bc_left, bc_right, faces,
                 t, t_target, cfl, order, eps, events, n_events, diag, steps_out,
                 probe_nodes, probe_sides, check_geometry, monitor, threads):
    """Step from t towards t_target. Returns (status, t, steps taken, events stored).

    ``threads``: None for one thread, else the parallel loops (see :func:`advance`).

    Stops early when ``steps_out`` is full or fewer than one step's worth of event rows
    remain in ``events``. The returned t is exactly t_target when it was reached.
    """
    n_nodes = node_f.shape[1]
    taken = 0
    status = STEP_OK
    pick_loop(threads, reconstruct_faces, reconstruct_faces_parallel)(
        params, cell_f, cell_i, faces)
    while taken < steps_out.shape[0] and t < t_target:
        if events.shape[0] - n_events < 2 * n_nodes:
            break
        dt_max = t_target - t
        status, dt, new_events = advance_from_faces(params, cell_f, cell_i, node_f, node_i,
                                                    bc_kind, bc_left, bc_right, faces, t, dt_max,
                                                    cfl, order, eps, events[n_events:], diag,
                                                    threads)
        if status != STEP_OK:
            break
        if check_geometry:
            bad = first_tangled_node(node_f, 0.5 * eps)
            if bad >= 0:
                diag[D_INDEX] = bad
                diag[D_WHAT] = 0
                status = STEP_TANGLED
                break
        t_new = t_target if dt >= dt_max * (1.0 - 1e-12) else t + dt
        for k in range(n_events, n_events + new_events):
            events[k, E_T] = t_new
        n_events += new_events
        row = steps_out[taken]
        row[S_T] = t_new
        row[S_DT] = dt
        diagnostics = pick_loop(threads, step_diagnostics, step_diagnostics_parallel)
        monitor[M_CRACKED_MIN_P] = diagnostics(params, cell_f, cell_i, node_f, node_i,
                                               row[S_DIAG:], monitor[M_CRACKED_MIN_P])
        probe_values(node_f, probe_nodes, probe_sides, row, S_DIAG + N_DIAG)
        t = t_new
        taken += 1
    return status, t, taken, n_events


@njit(nogil=True, error_model="numpy", forceinline=False, _nrt=False)  # not cached
def compile_other_passes(params, cell_f, cell_i, node_f, node_i, bc_kind, bc_left, bc_right,
                         faces, t, t_target, cfl, order, eps, events, n_events, diag,
                         steps_out, probe_nodes, probe_sides, check_geometry, monitor, threads):
    """Never run. Compiled for :func:`advance_many`'s argument types, it compiles every
    kernel that :func:`advance_many` and :func:`advance_from_faces` call, except the face
    reconstruction and the node solves, for the argument types those two pass (the same
    expressions, in the same order): a helper process compiles these into the cache while
    the run compiles the node solver (:mod:`emuscl.scheme.warmup`).
    ``tests/test_warmup.py`` checks that :func:`advance_many` then compiles none of them
    again."""
    step_events = events[n_events:]
    found = diag[D_INDEX]  # an int64, like the event count the node solves return
    dt_nodes = t_target - t
    status, found = solve_boundary(params, cell_f, cell_i, node_f, node_i, faces, bc_kind[0],
                                   bc_left, t, eps, 1.0, order, step_events, found)
    status, found = solve_boundary(params, cell_f, cell_i, node_f, node_i, faces, bc_kind[1],
                                   bc_right, t, eps, -1.0, order, step_events, found)
    dt = choose_time_step(params, cell_f, cell_i, node_f, node_i, cfl, dt_nodes, eps, threads)
    pick_loop(threads, accumulate_damage, accumulate_damage_parallel)(
        params, cell_f, cell_i, node_f, node_i, dt)
    status = pick_loop(threads, update_cells, update_cells_parallel)(
        params, cell_f, cell_i, node_f, dt, diag, faces[0])
    pick_loop(threads, new_slopes, new_slopes_parallel)(
        params, cell_f, cell_i, node_i, node_f, dt, order, faces)
    bad = first_tangled_node(node_f, 0.5 * eps)
    row = steps_out[status + bad]
    diagnostics = pick_loop(threads, step_diagnostics, step_diagnostics_parallel)
    monitor[M_CRACKED_MIN_P] = diagnostics(params, cell_f, cell_i, node_f, node_i, row[S_DIAG:],
                                           monitor[M_CRACKED_MIN_P])
    probe_values(node_f, probe_nodes, probe_sides, row, S_DIAG + N_DIAG)
    return found
