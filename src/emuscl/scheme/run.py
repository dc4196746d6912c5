"""Many E-MUSCL steps in one kernel call, with the per-step diagnostics.

A call of :func:`emuscl.scheme.step.advance` from Python pays Numba's argument
handling every step; :func:`advance_many` loops in compiled code instead, until a
target time, a full step buffer, a nearly full event buffer, or a failure.

Its arguments stay positional (35 of them, the order of
:meth:`emuscl.scheme.driver.Workspace.kernel_arguments`): the warm-up helper
(:mod:`emuscl.scheme.warmup`) types exactly these arguments, and ``docs/kernels.md``
says why they are not bundled.
"""

from __future__ import annotations

from numba import njit

from ..jit import JIT, pick_loop
from .diagnostics import (
    N_DIAG, first_tangled_node, probe_values, step_diagnostics, step_diagnostics_parallel,
)
from .grid import C_P, C_U, D_INDEX, D_WHAT, E_T, FAILED_NODE, N_XM, N_XP, NI_VAC, STEP_OK, STEP_TANGLED
from .step import advance_from_faces, finish_step, reconstruct_faces, reconstruct_faces_parallel

# Columns of a step record row: t after the step, dt, the N_DIAG diagnostics from
# REC_DIAG on, then u, p, x per probe.
REC_T, REC_DT = 0, 1
REC_DIAG = 2
# Monitor slots: the lowest margin P* - p_v ever at a closed cracked node (its star
# pressure over its threshold: 0, or minus the tension its closed faces hold).
M_CRACKED_MIN_P = 0


@njit(**JIT)
def record_step(params, cell_f, cell_i, node_f, node_i, row, monitor, block_sums, probe_nodes,
                probe_sides, threads):
    """A step's row of ``steps_out`` after t and dt: the diagnostics and probe values,
    and the cracked-node monitor (``block_sums``: the diagnostics' scratch)."""
    diagnostics = pick_loop(threads, step_diagnostics, step_diagnostics_parallel)
    monitor[M_CRACKED_MIN_P] = diagnostics(params, cell_f, cell_i, node_f, node_i, row[REC_DIAG:],
                                           monitor[M_CRACKED_MIN_P], block_sums)
    probe_values(node_f, probe_nodes, probe_sides, row, REC_DIAG + N_DIAG)


@njit(**JIT)
def record_state(cell_f, node_f, node_i, k, t, step, rec_t, rec_step, rec_x_minus, rec_x_plus,
                 rec_vacuum, rec_p, rec_u):
    """Record k of the x-t record (:mod:`emuscl.xt_record`): the state after ``step``
    steps, at t, in the record's dtypes (the values of the run's frames)."""
    rec_t[k] = t
    rec_step[k] = step
    for i in range(node_f.shape[1]):
        rec_x_minus[k, i] = node_f[N_XM, i]
        rec_x_plus[k, i] = node_f[N_XP, i]
        rec_vacuum[k, i] = node_i[NI_VAC, i]
    for j in range(cell_f.shape[1]):
        rec_p[k, j] = cell_f[C_P, j]
        rec_u[k, j] = cell_f[C_U, j]


@njit(**JIT)
def advance_many(params, cell_f, cell_i, node_f, node_i, bc_kind, bc_left, bc_right, faces,
                 t, t_target, cfl, step_rule, order, eps, events, n_events, diag, steps_out,
                 probe_nodes, probe_sides, check_geometry, monitor, block_sums, record_every,
                 record_from, record_count, rec_t, rec_step, rec_x_minus, rec_x_plus, rec_vacuum,
                 rec_p, rec_u, threads):
    """Step from t towards t_target. Returns (status, t, steps taken, events stored).

    ``threads``: None for one thread, else the parallel loops (see :func:`advance`).

    The x-t record (``record_every`` k > 0; 0: none): after every step whose count,
    ``record_from`` plus the steps taken, is a multiple of k, the state goes to record
    ``record_count[0]`` of the ``rec_*`` arrays (:func:`record_state`), which is then
    counted; when they are full the call stops after that step, unrecorded, so that the
    caller thins the record and takes it (:class:`emuscl.xt_record.XtRecorder`).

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
                                                    cfl, step_rule, order, eps, events[n_events:],
                                                    diag, threads)
        if status != STEP_OK:
            break
        if check_geometry:
            bad = first_tangled_node(node_f, 0.5 * eps)
            if bad >= 0:
                diag[D_INDEX] = bad
                diag[D_WHAT] = FAILED_NODE
                status = STEP_TANGLED
                break
        t_new = t_target if dt >= dt_max * (1.0 - 1e-12) else t + dt
        for k in range(n_events, n_events + new_events):
            events[k, E_T] = t_new
        n_events += new_events
        row = steps_out[taken]
        row[REC_T] = t_new
        row[REC_DT] = dt
        record_step(params, cell_f, cell_i, node_f, node_i, row, monitor, block_sums,
                    probe_nodes, probe_sides, threads)
        t = t_new
        taken += 1
        if record_every > 0 and (record_from + taken) % record_every == 0:
            k = record_count[0]
            if k == rec_t.shape[0]:
                break
            record_state(cell_f, node_f, node_i, k, t, record_from + taken, rec_t, rec_step,
                         rec_x_minus, rec_x_plus, rec_vacuum, rec_p, rec_u)
            record_count[0] = k + 1
    return status, t, taken, n_events


@njit(nogil=True, error_model="numpy", forceinline=False, _nrt=False)  # not cached
def compile_other_passes(params, cell_f, cell_i, node_f, node_i, bc_kind, bc_left, bc_right,
                         faces, t, t_target, cfl, step_rule, order, eps, events, n_events, diag,
                         steps_out, probe_nodes, probe_sides, check_geometry, monitor,
                         block_sums, record_every, record_from, record_count, rec_t, rec_step,
                         rec_x_minus, rec_x_plus, rec_vacuum, rec_p, rec_u, threads):
    """Never run. Compiled for :func:`advance_many`'s argument types, it compiles the
    two kernels of a step that do not depend on the node solver,
    :func:`emuscl.scheme.step.finish_step` and :func:`record_step`, with the argument types
    :func:`advance_from_faces` and :func:`advance_many` pass them: a helper process
    compiles them into the cache while the run compiles the node solver
    (:mod:`emuscl.scheme.warmup`; ``tests/test_warmup.py`` checks that the run then loads
    both and compiles neither)."""
    found = diag[D_INDEX]  # an int64, like the event count the node solves return
    status, dt, found = finish_step(params, cell_f, cell_i, node_f, node_i, bc_kind, bc_left,
                                    bc_right, faces, t, cfl, step_rule, order, eps,
                                    events[n_events:], diag, threads, found, t_target - t)
    record_step(params, cell_f, cell_i, node_f, node_i, steps_out[found], monitor, block_sums,
                probe_nodes, probe_sides, threads)
    return status
