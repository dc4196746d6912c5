"""Resource guards: what a run will cost, estimated before it starts, and the limits that
stop it.

Before the grid is allocated (:func:`check_before_grid`):

* each layer's grading and smallest cell (:func:`check_cells`): a grading beyond
  :data:`MAX_GRADING` either way, or a smallest cell narrower than
  :data:`MIN_RELATIVE_WIDTH` of its position, is refused;
* the memory (:func:`memory_bytes`), from the cells, the probes and whether frames are
  taken from copies of the grid: refused above :attr:`Limits.memory_cap` (by default
  :data:`MEMORY_FRACTION` of this machine's memory).

On the initial grid (:func:`check_first_step`):

* the first time step, the scheme's own (5.10)-(5.12): one step on a copy of the grid
  (:func:`first_step`), so about t_end / dt0 steps are expected. Above the default
  :data:`DEFAULT_MAX_STEPS` the deck is refused; above a limit set in the deck or on
  the command line it is a warning (the run stops at that limit);
* the work, steps x cells: a warning above :data:`WORK_WARN_CELL_UPDATES`;
* the output (:func:`output_bytes`): frames x (cell and node variables) + steps x step
  variables: a warning above :data:`OUTPUT_WARN_BYTES`.

Before the first write (:func:`check_disk`): refused when the frames alone do not fit
the output's file system, a warning when the file and the copy its final rewrite makes
might not.

While the run steps, :meth:`Limits.reached` says when ``max_steps`` or ``max_wall`` is
hit; the run then stops with :class:`emuscl.errors.RunLimitReached`. ``docs/limits.md``
gives the reason for each number.
"""

from __future__ import annotations

import math
import os
import shutil
import sys
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import InputError, InputWarning
from .problem import Problem
from .scheme import warmup
from .scheme.diagnostics import N_DIAG
from .scheme.driver import PROBE_COLUMNS, STEP_BUFFER, StepSettings, Workspace, advance_until
from .scheme.grid import (
    BK_GEOMETRY, C_DM, CI_LAYER, GEOMETRY_PLANAR, N_CELL_F, N_CELL_I, N_FACE_ROWS, N_NODE_F,
    N_NODE_I, N_XM, N_XP, STEP_OK, Grid,
)
from .scheme.run import REC_DIAG, REC_DT

#: Steps a run may take unless the deck (run.max_steps) or the command line says otherwise.
DEFAULT_MAX_STEPS = 100_000_000
#: The part of this machine's memory a run may be estimated to need (--max-memory).
MEMORY_FRACTION = 0.5
#: An output estimated above this many bytes is warned about.
OUTPUT_WARN_BYTES = 5e9
#: A run estimated above this many cell-updates (steps x cells) is warned about.
WORK_WARN_CELL_UPDATES = 1e11
#: The range of cell-updates per second measured in docs/performance.md (one thread).
CELL_UPDATE_RATES = (2e6, 35e6)
#: The largest ratio of a layer's largest to its smallest cell mass width (grading).
MAX_GRADING = 1e6
#: A cell this many times lighter than the grid's median cell is warned about.
LIGHT_CELL_WARN = 1e6
#: Wall seconds after which a run projects its steps to t_end from its current step.
PROJECTION_SECONDS = 10.0
#: The narrowest cell, as a part of the magnitude of its position in its coordinate:
#: node positions round off at 2.2e-16 of their size, in every step's x += <u> dt (5.7).
MIN_RELATIVE_WIDTH = 1e-12

BYTES = 8  # every float and integer row of the grid and the workspace
#: Bytes a cell of the grid holds (every row of ``Grid``: cell and node floats and ints).
GRID_BYTES_PER_CELL = (N_CELL_F + N_CELL_I + N_NODE_F + N_NODE_I) * BYTES
#: Bytes a cell of a workspace's face rows holds. Its event rows are not counted: they
#: are zero pages that the system backs only where events are written.
FACE_BYTES_PER_CELL = N_FACE_ROWS * BYTES
#: Bytes a cell holds outside the grid: the setup's arrays (r, layer), a frame's output
#: arrays (x, rho, u, p, e, tau, x_minus, x_plus, damage and their temporaries).
OTHER_BYTES_PER_CELL = 20 * BYTES
#: The process itself: Python, NumPy, Numba, h5py, and compiling the kernels.
PROCESS_BYTES = 0.75e9


# --------------------------------------------------------------------------------------
# Limits
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Limits:
    """The limits of one run; None takes the default. ``*_from`` names where a limit was
    set (``run.max_steps``, ``--max-steps``, ...), for the messages."""

    max_steps: int | None = None
    max_wall: float | None = None
    max_memory: float | None = None
    steps_from: str = "max_steps"
    wall_from: str = "max_wall"
    memory_from: str = "max_memory"

    @classmethod
    def for_problem(cls, problem: Problem, *, max_steps: int | None = None,
                    max_wall: float | None = None, max_memory: float | None = None) -> "Limits":
        """The limits of ``problem``: the command line's values (given here) over the
        deck's ``run.max_steps`` and ``run.max_wall`` over the defaults."""
        steps_from, wall_from = "--max-steps", "--max-wall"
        if max_steps is None and problem.max_steps is not None:
            max_steps, steps_from = problem.max_steps, "run.max_steps"
        if max_wall is None and problem.max_wall is not None:
            max_wall, wall_from = problem.max_wall, "run.max_wall"
        return cls(max_steps=max_steps, max_wall=max_wall, max_memory=max_memory,
                   steps_from=steps_from, wall_from=wall_from, memory_from="--max-memory")

    @property
    def step_cap(self) -> int:
        """The steps the run may take."""
        return DEFAULT_MAX_STEPS if self.max_steps is None else int(self.max_steps)

    def step_limit_text(self) -> str:
        """The step limit as the messages name it."""
        if self.max_steps is None:
            return (f"the default step limit, {DEFAULT_MAX_STEPS:.0e} (run.max_steps or "
                    "--max-steps to raise it)")
        return f"{self.steps_from} = {self.max_steps:,}"

    def memory_cap(self) -> tuple[float | None, str]:
        """(bytes a run may need, where that number comes from); (None, "") when this
        machine's memory is unknown and no limit was given."""
        if self.max_memory is not None:
            return float(self.max_memory), self.memory_from
        total = machine_memory()
        if total is None:
            return None, ""
        return (MEMORY_FRACTION * total,
                f"{MEMORY_FRACTION:.0%} of this machine's {size_text(total)}; "
                "--max-memory to change it")

    def reached(self, steps: int, wall_seconds: float) -> str | None:
        """The limit a run at ``steps`` steps and ``wall_seconds`` of wall time has hit,
        as text for the message, or None."""
        if steps >= self.step_cap:
            return self.step_limit_text()
        if self.max_wall is not None and wall_seconds >= self.max_wall:
            return f"{self.wall_from} = {self.max_wall:g} s"
        return None


def machine_memory() -> float | None:
    """Bytes of memory of this machine (or of its cgroup, when that is less); None when
    unknown."""
    total = None
    try:
        total = float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (AttributeError, OSError, ValueError):
        pass
    for path in ("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"):
        try:
            text = Path(path).read_text().strip()
        except OSError:
            continue
        if text.isdigit():
            limit = float(text)
            total = limit if total is None else min(total, limit)
        break
    return total if total and total > 0 else None


def steps_text(steps: float) -> str:
    """A step count in a message: ``69``, ``12,345``, ``1.3e+35``."""
    return f"{math.ceil(steps):,}" if steps < 1e6 else f"{steps:.2g}"


def size_text(nbytes: float) -> str:
    """``nbytes`` in decimal units: ``750 MB``, ``12.9 GB``."""
    for unit, scale in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if nbytes >= scale:
            return f"{nbytes / scale:.3g} {unit}"
    return f"{nbytes:.0f} B"


# --------------------------------------------------------------------------------------
# Before the grid: cells and memory
# --------------------------------------------------------------------------------------


def smallest_cell_fraction(cells: int, grading: float) -> float:
    """The smallest cell's part of its layer (mass widths growing geometrically by
    ``grading`` from the first cell to the last, :func:`emuscl.profiles.mass_edges_for_layer`)."""
    if cells == 1 or grading == 1.0:
        return 1.0 / cells
    lq = abs(math.log(grading)) / (cells - 1)
    try:
        return math.expm1(lq) / math.expm1(cells * lq)
    except OverflowError:
        return 0.0


def check_cells(problem: Problem) -> None:
    """InputError for a layer graded beyond MAX_GRADING, or whose smallest cell is
    narrower than MIN_RELATIVE_WIDTH of its position (or not a normal number)."""
    src = problem.deck_path or "deck"
    for i, layer in enumerate(problem.layers):
        g = layer.grading
        ratio = max(g, 1.0 / g)
        if layer.cells > 1 and not ratio <= MAX_GRADING:
            big, small = ("last", "first") if g > 1.0 else ("first", "last")
            raise InputError(
                f"{src}: layers[{i}].grading: grading = {g:.6g} makes the layer's {big} cell "
                f"{ratio:.3g} times as wide (in mass) as its {small}; the limit is "
                f"{MAX_GRADING:.0e} either way: the smallest cell sets the time step (5.10) "
                "(grade less, or split the layer)")
        coord, (a, b) = ("x", layer.x) if layer.x is not None else ("r", layer.r)
        width = smallest_cell_fraction(layer.cells, g) * (b - a)
        position = max(abs(a), abs(b))
        if not (width >= sys.float_info.min and width >= MIN_RELATIVE_WIDTH * position):
            field = "grading" if g != 1.0 else "cells"
            raise InputError(
                f"{src}: layers[{i}].{field}: the smallest of the layer's {layer.cells:,} "
                f"cells would be {width:.3g} m wide in {coord}, {width / position:.2g} of its "
                f"position {coord} = {position:.6g} m; the limit is {MIN_RELATIVE_WIDTH:.0e}: "
                "positions round off at 2.2e-16 of their size (fewer cells, less grading, "
                "or a thicker layer)")


def bytes_per_cell(problem: Problem) -> float:
    """Bytes a cell of ``problem`` needs at the run's peak: the grid and its workspace,
    the arrays of the setup and of a frame, and two more grids and a workspace when a
    frame lies before t_end (the grid at a chunk's start and the copy stepped to the
    frame)."""
    per_cell = GRID_BYTES_PER_CELL + FACE_BYTES_PER_CELL + OTHER_BYTES_PER_CELL
    if any(0.0 < t < problem.t_end for t in problem.frames):
        per_cell += 2 * GRID_BYTES_PER_CELL + FACE_BYTES_PER_CELL
    return float(per_cell)


def probe_bytes(problem: Problem) -> float:
    """Bytes of the step records: the workspace's rows and the copy each flush writes,
    with three columns per probe."""
    columns = REC_DIAG + N_DIAG + PROBE_COLUMNS * len(problem.probes)
    return float(2 * STEP_BUFFER * columns * BYTES)


def memory_bytes(problem: Problem) -> float:
    """Bytes the run of ``problem`` is estimated to need at its peak: the process, the
    cells (:func:`bytes_per_cell`) and the step records (:func:`probe_bytes`)."""
    return PROCESS_BYTES + problem.total_cells * bytes_per_cell(problem) + probe_bytes(problem)


def check_before_grid(problem: Problem, limits: Limits) -> float:
    """:func:`check_cells`, then the memory against ``limits``; returns the memory
    estimate (bytes). Nothing is allocated."""
    check_cells(problem)
    memory = memory_bytes(problem)
    cap, why = limits.memory_cap()
    if cap is not None and memory > cap:
        src = problem.deck_path or "deck"
        n = problem.total_cells
        per_cell = bytes_per_cell(problem)
        if probe_bytes(problem) > n * per_cell:
            what = f"probes: {len(problem.probes):,} probes"
        else:
            what = f"layers: {n:,} cells ({per_cell:.0f} bytes a cell)"
        raise InputError(f"{src}: {what} need about {size_text(memory)} of memory; the "
                         f"limit is {size_text(cap)} ({why})")
    return memory


def out_of_memory(problem: Problem, memory: float) -> InputError:
    """The one-line error of a grid the system would not allocate although its
    estimate passed the limit (other processes hold the memory)."""
    return InputError(f"{problem.deck_path or 'deck'}: layers: {problem.total_cells:,} cells: "
                      f"out of memory while building the grid (about {size_text(memory)} "
                      "estimated); free memory or use fewer cells")


# --------------------------------------------------------------------------------------
# On the initial grid: the first step, the steps, the work and the output
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Estimate:
    """What a run is expected to cost (see the module docstring)."""

    memory: float
    dt0: float | None  # s; None when the first step fails (the run then reports it)
    steps: float | None
    cells: int
    frames: int
    frame_bytes: float  # the frames and the cell variables written once
    step_bytes: float  # the expected step rows

    @property
    def output_bytes(self) -> float:
        return self.frame_bytes + self.step_bytes

    def summary(self) -> str:
        """One line: the first step, the steps, the output and the memory."""
        if self.steps is None:
            steps = "the first step fails (the run reports where)"
        else:
            steps = f"about {steps_text(self.steps)} steps (dt0 = {self.dt0:.3g} s)"
        return (f"{steps}, {self.frames:,} frames, output about "
                f"{size_text(self.output_bytes)}, memory about {size_text(self.memory)}")


def first_step(grid: Grid, workspace: Workspace, settings: StepSettings,
               t_end: float) -> float | None:
    """The run's first time step: one step of the scheme from t = 0 towards ``t_end``
    on a copy of ``grid`` (``workspace`` is scratch; its monitor is kept). None when the
    step fails. A cold Numba cache is compiled here with the helper process of
    :mod:`emuscl.scheme.warmup`, as the run itself would."""
    trial = grid.copy()
    monitor = workspace.monitor.copy()
    helper = warmup.start(workspace.kernel_arguments(trial, 0.0, t_end, settings,
                                                     workspace.steps[:1]))
    try:
        chunk = advance_until(trial, workspace, 0.0, t_end, settings, max_steps=1)
    finally:
        warmup.stop(helper)
        workspace.monitor[...] = monitor
    if chunk.status != STEP_OK or chunk.steps != 1:
        return None
    return float(workspace.steps[0, REC_DT])


def frame_count(problem: Problem) -> int:
    """Frames a run writes: t = 0, the deck's frames and t_end."""
    return 2 + len({t for t in problem.frames if 0.0 < t < problem.t_end})


def output_bytes(problem: Problem, steps: float) -> tuple[float, float]:
    """(bytes of the frames and the per-cell variables, bytes of ``steps`` step rows) of
    the output file (the layout of :mod:`emuscl.output.schema`; events not counted)."""
    from .output.schema import CELL_STATIC, CELL_VARS, META, NODE_VARS, STEP_VARS

    n = problem.total_cells
    frame = (sum(META[v][0].itemsize for v in CELL_VARS) * n
             + sum(META[v][0].itemsize for v in NODE_VARS) * (n + 1) + META["time"][0].itemsize)
    static = sum(META[v][0].itemsize for v in CELL_STATIC) * n
    step = (len(STEP_VARS) + len(problem.probes) * PROBE_COLUMNS) * BYTES
    return static + frame_count(problem) * frame, steps * step


#: What the mass in the light-cell warning is, planar and off planar.
_LOCAL_NOTE = ("", " in the local planar mass coordinate dm / max(A_left, A_right)")


def _step_masses(grid: Grid) -> np.ndarray:
    """Every cell's mass in the local planar mass coordinate (kg/m^2), the mass of the
    step bound (5.10): dm planar, dm / max(A_left, A_right) off planar
    (:func:`emuscl.scheme.geometry.local_mass`)."""
    dm = grid.cell_f[C_DM]
    n = int(grid.bc_kind[BK_GEOMETRY])
    if n == GEOMETRY_PLANAR:
        return dm
    area = np.maximum(grid.node_f[N_XP, :-1], grid.node_f[N_XM, 1:]) ** n
    return dm / area


def _lightest_cell(problem: Problem, grid: Grid) -> tuple[int, float, float]:
    """(its layer, the lightest cell's mass width in the local planar mass coordinate
    (kg/m^2, :func:`_step_masses`), the grid's median over it)."""
    dm = _step_masses(grid)
    j = int(dm.argmin())
    return int(grid.cell_i[CI_LAYER, j]), float(dm[j]), float(np.median(dm) / dm[j])


def _lightest_text(problem: Problem, grid: Grid) -> str:
    layer, dm, _ = _lightest_cell(problem, grid)
    return (f"the lightest cell is in layers[{layer}] ({problem.layers[layer].material}, "
            f"{dm:.3g} kg/m^2{_LOCAL_NOTE[int(grid.bc_kind[BK_GEOMETRY]) != GEOMETRY_PLANAR]})")


def check_first_step(problem: Problem, grid: Grid, workspace: Workspace,
                     settings: StepSettings, limits: Limits, memory: float) -> Estimate:
    """The first step, the expected steps, work and output of ``problem`` on its initial
    ``grid``: an InputError beyond the default step limit, warnings beyond the others."""
    src = problem.deck_path or "deck"
    dt0 = first_step(grid, workspace, settings, problem.t_end)
    steps = None if dt0 is None else max(1.0, problem.t_end / dt0)
    taken = 0.0 if steps is None else min(steps, limits.step_cap)  # the run stops at the cap
    frame_b, step_b = output_bytes(problem, taken)
    estimate = Estimate(memory=memory, dt0=dt0, steps=steps, cells=grid.n_cells,
                        frames=frame_count(problem), frame_bytes=frame_b, step_bytes=step_b)
    if steps is None:
        return estimate
    if steps > limits.step_cap:
        text = (f"{src}: run.t_end: about {steps_text(steps)} steps expected (dt0 = {dt0:.3g} s to "
                f"t_end = {problem.t_end:.6g} s; {_lightest_text(problem, grid)})")
        if limits.max_steps is None:
            raise InputError(f"{text}; the limit is {DEFAULT_MAX_STEPS:.0e} (run.max_steps "
                             "or --max-steps to raise it)")
        warnings.warn(f"{text}; the run stops at step {limits.max_steps:,} "
                      f"({limits.steps_from})", InputWarning, stacklevel=3)
    layer, dm, ratio = _lightest_cell(problem, grid)
    if ratio > LIGHT_CELL_WARN:
        warnings.warn(f"{src}: layers[{layer}]: its lightest cell ({problem.layers[layer].material}, "
                      f"{dm:.3g} kg/m^2{_LOCAL_NOTE[int(grid.bc_kind[BK_GEOMETRY]) != GEOMETRY_PLANAR]}) "
                      f"is {ratio:.2g} times lighter than the grid's median "
                      "cell: the time step (5.10) follows it, and shrinks further while "
                      f"heavier layers compress it (about {steps_text(steps)} steps expected from the "
                      f"first step, dt0 = {dt0:.3g} s)", InputWarning, stacklevel=3)
    work = taken * grid.n_cells
    if work > WORK_WARN_CELL_UPDATES:
        slow, fast = (work / rate / 3600.0 for rate in CELL_UPDATE_RATES)
        warnings.warn(f"{src}: layers: about {work:.2g} cell-updates expected "
                      f"({steps_text(taken)} steps x {grid.n_cells:,} cells): "
                      f"{fast:.2g} to {slow:.2g} hours at the 2-35 million cell-updates/s of "
                      "docs/performance.md", InputWarning, stacklevel=3)
    if estimate.output_bytes > OUTPUT_WARN_BYTES:
        field = "run.frames" if frame_b >= step_b else "run.t_end"
        warnings.warn(f"{src}: {field}: the output will be about "
                      f"{size_text(estimate.output_bytes)} ({estimate.frames:,} frames of "
                      f"{grid.n_cells:,} cells: {size_text(frame_b)}; about {steps_text(taken)} steps: "
                      f"{size_text(step_b)}), above {size_text(OUTPUT_WARN_BYTES)}",
                      InputWarning, stacklevel=3)
    return estimate


def projected_steps(problem: Problem, limits: Limits, steps: int, t: float,
                    dt: float) -> str | None:
    """A warning text when a run at ``steps`` steps and time ``t`` with its current step
    ``dt`` would need more steps to t_end than its limit allows (None otherwise)."""
    if not dt > 0.0:
        return None
    projected = steps + (problem.t_end - t) / dt
    if projected <= limits.step_cap:
        return None
    return (f"{problem.deck_path or 'deck'}: run.t_end: at t = {t:.3e} s the step is "
            f"{dt:.3g} s: about {steps_text(projected)} steps to t_end = {problem.t_end:.6g} s; the "
            f"run stops at step {limits.step_cap:,}: {limits.step_limit_text()}")


def check_disk(estimate: Estimate, output: Path, src: str) -> None:
    """InputError when the frames alone do not fit the free space where ``output`` goes;
    a warning when the whole file and the copy of its final rewrite might not."""
    try:
        free = shutil.disk_usage(Path(output).resolve().parent).free
    except OSError:
        return
    if estimate.frame_bytes > free:
        raise InputError(f"{src}: run.frames: the {estimate.frames:,} frames need about "
                         f"{size_text(estimate.frame_bytes)}, but {output} has "
                         f"{size_text(free)} free")
    if 2.0 * estimate.output_bytes > free:
        warnings.warn(f"{src}: the output needs about {size_text(estimate.output_bytes)} and "
                      f"as much again for its final rewrite; {output} has {size_text(free)} "
                      "free", InputWarning, stacklevel=3)
