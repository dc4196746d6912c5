"""The one step driver: advance a grid towards a target time in compiled chunks.

:class:`Workspace` owns a run's scratch arrays (face states, event rows, the failure
index, the per-step record rows and the cracked-node monitor); :func:`advance_until`
calls :func:`emuscl.scheme.run.advance_many` once and returns where it stopped. The
simulation's loop (frames, checkpoints, signals) and the verification's output-free
runs (:func:`advance_to`) both step through it, so both take the same steps.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .diagnostics import N_DIAG, diagnostic_blocks
from .grid import (
    E_CAUSE, E_KIND, E_NODE, E_T, N_EVENT_COLUMNS, N_FACE_ROWS, N_FAILURE_SLOTS, STEP_OK, Grid,
)
from .run import M_CRACKED_MIN_P, REC_DIAG, advance_many
from .timestep import STEP_RULE_PAPER

#: Rows of the per-step record buffer: the most steps one call of advance_until takes.
STEP_BUFFER = 1024
#: Event rows per node kept free: a step opens or closes at most two events per node.
EVENT_ROWS_PER_NODE = 8
MIN_EVENT_ROWS = 4096
#: Smaller grids step on one thread (``EMUSCL_THREADS`` overrides).
PARALLEL_THRESHOLD = 20_000
#: The OpenMP threading layer's settings unless the user sets them (docs/kernels.md,
#: "Threads on a shared machine"): a thread waiting for the other one sleeps at once
#: rather than spinning (GNU OpenMP's default spins for 300,000 rounds, so between the
#: passes of a step it never sleeps).
THREAD_POOL_DEFAULTS = {"OMP_WAIT_POLICY": "PASSIVE"}
#: The user's own waiting settings: with any of them set, the layer reads only those.
WAIT_SETTINGS = ("OMP_WAIT_POLICY", "GOMP_SPINCOUNT")
#: Columns of a step record per probe: u, p, x.
PROBE_COLUMNS = 3


def threads_for(n_cells: int) -> int:
    """Threads for a grid: all of Numba's above PARALLEL_THRESHOLD cells, else one.

    The parallel loops are over independent nodes and cells, and every reduction is
    done serially in a fixed order, so results are bitwise the same for any count."""
    import numba

    wanted = os.environ.get("EMUSCL_THREADS")
    if wanted:
        return max(1, min(int(wanted), numba.config.NUMBA_NUM_THREADS))
    return numba.config.NUMBA_NUM_THREADS if n_cells >= PARALLEL_THRESHOLD else 1


def use_threads(n_cells: int):
    """Set Numba's thread count for a grid (:func:`threads_for`) and return the kernels'
    ``threads`` argument: None for one thread (the serial loops), else the count.

    The first call starts Numba's threading layer with :data:`THREAD_POOL_DEFAULTS`
    (:func:`start_thread_pool`)."""
    threads = threads_for(n_cells)
    try:
        import numba

        start_thread_pool(numba, threads)
    except Exception:  # pragma: no cover - NUMBA_DISABLE_JIT or no threading layer
        return None
    return threads if threads > 1 else None


def start_thread_pool(numba, threads: int) -> None:
    """``numba.set_num_threads(threads)``; the call that loads Numba's threading layer
    sees :data:`THREAD_POOL_DEFAULTS` in the environment unless the user set one of
    :data:`WAIT_SETTINGS`.

    The OpenMP layer reads its settings once, when it loads; the variables are set only
    around that call, so the process's environment (and a child's) stays the user's. A
    program that loaded the layer before keeps its own settings."""
    if any(name in os.environ for name in WAIT_SETTINGS):
        numba.set_num_threads(threads)
        return
    os.environ.update(THREAD_POOL_DEFAULTS)
    try:
        numba.set_num_threads(threads)
    finally:
        for name in THREAD_POOL_DEFAULTS:
            os.environ.pop(name, None)


@dataclass(frozen=True)
class StepSettings:
    """What every step of a run is computed with."""

    cfl: float
    order: int
    vacuum_epsilon: float
    check_geometry: bool = False
    step_rule: int = STEP_RULE_PAPER  # emuscl.scheme.timestep.STEP_RULE_*


class Chunk(NamedTuple):
    """Where :func:`advance_until` stopped: its status (``grid.STEP_*``), the time
    reached (exactly the target when it was reached), the steps taken (their records
    are ``workspace.steps[:steps]``) and the events stored (``workspace.events[:n_events]``)."""

    status: int
    t: float
    steps: int
    n_events: int


class Workspace:
    """The scratch arrays of stepping one grid (see the module docstring).

    ``steps`` has one row per step: t after the step, dt, the N_DIAG diagnostics of
    :func:`emuscl.scheme.diagnostics.step_diagnostics`, then u, p, x per probe
    (``emuscl.scheme.run.REC_*``)."""

    def __init__(self, grid: Grid, probe_nodes=(), probe_sides=(), step_rows: int = STEP_BUFFER):
        n = grid.n_cells
        self.faces = np.zeros((N_FACE_ROWS, n))
        self.events = np.zeros((max(EVENT_ROWS_PER_NODE * (n + 1), MIN_EVENT_ROWS), N_EVENT_COLUMNS))
        self.failure = np.zeros(N_FAILURE_SLOTS, dtype=np.int64)
        self.probe_nodes = np.asarray(probe_nodes, dtype=np.int64)
        self.probe_sides = np.asarray(probe_sides, dtype=np.int64)
        self.steps = np.zeros((step_rows, REC_DIAG + N_DIAG + PROBE_COLUMNS * len(self.probe_nodes)))
        self.monitor = np.array([np.inf])  # slot M_CRACKED_MIN_P
        self.block_sums = np.zeros((diagnostic_blocks(n), N_DIAG))  # the diagnostics' scratch
        self.threads = use_threads(n)
        self.no_record = no_record(n)

    @property
    def cracked_min_pressure(self) -> float:
        """The lowest margin P* - p_v ever at a closed cracked node (never negative)."""
        return float(self.monitor[M_CRACKED_MIN_P])

    def kernel_arguments(self, grid: Grid, t: float, t_target: float, settings: StepSettings,
                         steps_out: np.ndarray, record: tuple | None = None) -> tuple:
        """The arguments of :func:`emuscl.scheme.run.advance_many` (also what the
        compile helper of :mod:`emuscl.scheme.warmup` types them from); ``record`` its
        x-t record arguments (:meth:`emuscl.xt_record.XtRecorder.kernel_record`), None
        for none."""
        return (grid.params, grid.cell_f, grid.cell_i, grid.node_f, grid.node_i, grid.bc_kind,
                grid.bc_left, grid.bc_right, self.faces, t, t_target, settings.cfl,
                settings.step_rule, settings.order, settings.vacuum_epsilon, self.events, 0,
                self.failure, steps_out, self.probe_nodes, self.probe_sides, settings.check_geometry,
                self.monitor, self.block_sums, *(self.no_record if record is None else record),
                self.threads)

    def event_rows(self, n_events: int) -> list[tuple[float, int, int, int]]:
        """The first ``n_events`` event rows as (t, node, kind, cause) tuples."""
        ev = self.events
        return [(ev[k, E_T], int(ev[k, E_NODE]), int(ev[k, E_KIND]), int(ev[k, E_CAUSE]))
                for k in range(n_events)]


def no_record(n_cells: int) -> tuple:
    """:func:`emuscl.scheme.run.advance_many`'s x-t record arguments for none (k = 0),
    of the types of a record's (:meth:`emuscl.xt_record.XtRecorder.kernel_record`)."""
    nodes = np.zeros((0, n_cells + 1), dtype=np.float32)
    cells = np.zeros((0, n_cells), dtype=np.float32)
    return (0, 0, np.zeros(1, dtype=np.int64), np.zeros(0), np.zeros(0, dtype=np.int64), nodes,
            nodes, np.zeros((0, n_cells + 1), dtype=np.int8), cells, cells)


def advance_until(grid: Grid, workspace: Workspace, t: float, t_target: float,
                  settings: StepSettings, max_steps: int | None = None,
                  record: tuple | None = None) -> Chunk:
    """Step ``grid`` from ``t`` towards ``t_target`` in one compiled call, taking the x-t
    record's steps on the way (``record``: :meth:`emuscl.xt_record.XtRecorder.kernel_record`;
    None for none).

    Stops at the target, after ``max_steps`` (at most the workspace's step rows), when
    the event rows are nearly full, when the x-t record is full, or at a failure
    (``Chunk.status`` not STEP_OK; the failing node or cell is in ``workspace.failure``)."""
    rows = workspace.steps.shape[0] if max_steps is None else min(max_steps, workspace.steps.shape[0])
    steps_out = workspace.steps[:rows]
    status, t_new, taken, n_events = advance_many(
        *workspace.kernel_arguments(grid, t, t_target, settings, steps_out, record))
    return Chunk(int(status), float(t_new), int(taken), int(n_events))


def advance_to(grid: Grid, t_end: float, settings: StepSettings, t: float = 0.0) -> tuple[Chunk, int]:
    """Step ``grid`` to ``t_end`` with no output; returns the last chunk and the number
    of steps taken. A failure stops at once (``chunk.status`` not STEP_OK)."""
    workspace = Workspace(grid)
    steps = 0
    while True:
        chunk = advance_until(grid, workspace, t, t_end, settings)
        steps += chunk.steps
        t = chunk.t
        if chunk.status != STEP_OK or t >= t_end:
            return chunk, steps
