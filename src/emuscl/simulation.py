"""Simulation: build the grid from a Problem, run the step loop, write frames and steps.

Python API::

    sim = Simulation.from_deck("examples/riemann_I.toml")
    ds = sim.run("out.nc")          # xarray.Dataset of the output file

The steps are taken by the one step driver :func:`emuscl.scheme.driver.advance_until`;
this module only prepares arrays, decides when frames are due, buffers step
diagnostics and reports.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
import time
import warnings
from dataclasses import asdict
from pathlib import Path

import numpy as np

from . import budget
from . import materials as mats
from . import profiles
from .deck import load_deck
from .errors import InputError, InputWarning, NumericalFailure, RunLimitReached, package_version
from .hydrostatic import hydrostatic_pressures
from .problem import (
    GEOMETRY_EXPONENTS, Bond, CJTaylorWave, Coordinate, ProbeSide, Problem, TableProfile,
)
from .scheme.diagnostics import cell_output
from .scheme.grid import (
    BC_NAMES, BK_GEOMETRY, BK_LIMITER, GEOMETRY_NAMES, GEOMETRY_PLANAR, C_DM, C_P, C_TAU, C_TAU_TZ, C_U, C_V, CI_ROW, D_INDEX, D_WHAT, F_PL, F_PR, F_TL, F_TR,
    F_UL, F_UR, F_VL, F_VR, FAILED_NODE, N_DAMAGE, N_PV, N_XM, N_XP, NI_CRACKED, NI_VAC,
    STEP_DT_COLLAPSED,
    STEP_NONFINITE, STEP_OK, STEP_RIEMANN_FAILED, STEP_TANGLED, Grid, build_grid, unbond_nodes,
)
from .scheme import warmup
from .scheme.driver import STEP_BUFFER, StepSettings, Workspace, advance_until
from .scheme.run import REC_DT, REC_T
from .run_control import CheckpointSchedule, Interrupted, StopFlag, progress_bar
from .scheme.limiter import LIMITER_PAPER, LIMITERS
from .scheme.timestep import STEP_RULES
from .xt_record import RECORD_GROUP, XtRecorder

CHUNK_SECONDS = 0.1  # the loop returns to Python (frames, signals, limits) about this often
#: The queued step rows go to the file this often (wall time), or once this many queue.
HISTORY_WRITE_SECONDS = 1.0
HISTORY_QUEUE_ROWS = 64 * STEP_BUFFER
#: A chunk of at most this many steps has its step times checked in Python (cheaper
#: than numpy's there).
FEW_STEPS = 16
#: Seconds a step of one cell is assumed to take until the first chunk has been timed.
FIRST_CELL_STEP_SECONDS = 1e-7


STATUS_TEXT = {
    STEP_RIEMANN_FAILED: "the local Riemann problem could not be solved",
    STEP_NONFINITE: "a cell state became non-finite or left its EOS",
    STEP_DT_COLLAPSED: "the time step collapsed (zones would tangle)",
    STEP_TANGLED: "zones tangled (x_minus > x_plus or a slab of non-positive width)",
}


class Setup:
    """The grid of a problem plus what the output needs to label it."""

    def __init__(self, problem: Problem):
        self.problem = problem
        names = []
        for layer in problem.layers:
            if layer.material not in names:
                names.append(layer.material)
        self.material_names = names
        self.params = mats.pack([problem.materials[n] for n in names])
        rows, layer_ids, dm, V, u, E, P, tau, edges = [], [], [], [], [], [], [], [], []
        mu = 0.0
        x_left = None
        self.layer_nodes = []
        n_cells = 0
        for index, layer in enumerate(problem.layers):
            material = problem.materials[layer.material]
            row = names.index(layer.material)
            cells = self._layer_cells(layer, material, mu, problem.ref_density, index,
                                      GEOMETRY_EXPONENTS[problem.geometry])
            if x_left is None:
                x_left = cells.pop("x_left")
            else:
                cells.pop("x_left")
            mu_edges = cells.pop("mu_edges")
            edges.append(mu_edges)
            mu = mu_edges[-1]
            k = len(mu_edges) - 1
            rows.append(np.full(k, row))
            layer_ids.append(np.full(k, index))
            dm.append(np.diff(mu_edges))
            V.append(cells["V"])
            u.append(cells["u"])
            E.append(cells["E"])
            P.append(cells["P"])
            tau.append(cells.get("tau", np.full(k, np.nan)))
            self.layer_nodes.append((n_cells, n_cells + k))
            n_cells += k
        if any(lay.state is not None and lay.state.hydrostatic for lay in problem.layers):
            hydrostatic_pressures(problem.gravity, problem.layers, self.params,
                                  [r[0] for r in rows], edges, V, P)
        left, right = problem.boundary_left, problem.boundary_right
        self.grid = build_grid(
            self.params, np.concatenate(rows), np.concatenate(layer_ids), np.concatenate(dm),
            np.concatenate(V), np.concatenate(u), np.concatenate(E), np.concatenate(P),
            x_left, [BC_NAMES[left.kind], BC_NAMES[right.kind]], _bc_table(left), _bc_table(right),
            tau=np.concatenate(tau), gravity=problem.gravity,
            geometry=GEOMETRY_NAMES[problem.geometry], limiter=LIMITERS[problem.limiter])
        self._open_gaps()
        unbond_nodes(self.grid, [first for (first, _), layer
                                 in zip(self.layer_nodes, problem.layers)
                                 if layer.bond == Bond.UNBONDED])
        self.layer_of_cell = np.concatenate(layer_ids)
        self.r = (np.cumsum(self.grid.cell_f[C_DM]) - 0.5 * self.grid.cell_f[C_DM]) / problem.ref_density
        self.probe_nodes, self.probe_sides = self._probes()

    def _open_gaps(self) -> None:
        """Open a vacuum at the first node of every layer with a gap before it: the node's
        right face and every node after it move right by the gap (``x_minus`` stays the
        left layer's end). Between two solids the node is an unbonded contact
        (:func:`emuscl.scheme.grid.unbond_nodes`): it closes when the faces meet (within
        ``vacuum_epsilon``), carries no tension and opens again as soon as the contact
        pressure would go negative, as a deck's ``bond = "unbonded"``."""
        g = self.grid
        for index, layer in enumerate(self.problem.layers):
            if layer.gap_before <= 0.0:
                continue
            node = self.layer_nodes[index][0]
            g.node_f[N_XP, node:] = g.node_f[N_XP, node:] + layer.gap_before
            g.node_f[N_XM, node + 1:] = g.node_f[N_XM, node + 1:] + layer.gap_before
            g.node_i[NI_VAC, node] = 1
            phases = g.params[g.cell_i[CI_ROW, node - 1:node + 1], mats.PHASE]
            if np.all(phases == mats.SOLID):
                unbond_nodes(g, [node])

    @staticmethod
    def _layer_cells(layer, material, mu_start, rho_ref, index, exponent=0) -> dict:
        if layer.state is not None:
            rho, u, p = layer.state.rho, layer.state.u, layer.state.p
            mu_edges = profiles.mass_edges_for_layer(
                x=layer.x, r=layer.r, cells=layer.cells, grading=layer.grading, rho=rho,
                rho_ref=rho_ref, mu_start=mu_start)
            if exponent != 0 and layer.x is not None:
                mu_edges = profiles.radial_mass_edges(mu_edges, layer.x, rho, exponent)
            k = layer.cells
            x_left = layer.x[0] if layer.x is not None else 0.0
            shear = layer.state.tau if layer.state.tau is not None else np.nan
            return dict(mu_edges=mu_edges, V=np.full(k, 1.0 / rho), u=np.full(k, u),
                        E=np.full(k, np.nan), P=np.full(k, p), tau=np.full(k, shear),
                        x_left=x_left)
        prof = layer.profile
        if isinstance(prof, CJTaylorWave):
            gamma = material.gamma
            if layer.r is not None:
                mass = rho_ref * (layer.r[1] - layer.r[0])
            else:
                mass = prof.rho0 * (layer.x[1] - layer.x[0]) * (gamma - 1.0) / gamma
            mu_edges = profiles.mass_edges_for_layer(
                r=(0.0, mass / rho_ref), cells=layer.cells, grading=layer.grading,
                rho_ref=rho_ref, mu_start=mu_start)
            cj = profiles.cj_taylor_wave(mu_edges, rho0=prof.rho0, D=prof.D, gamma=gamma)
            x_left = layer.x[0] if layer.x is not None else 0.0
            k = layer.cells
            return dict(mu_edges=mu_edges, V=cj["V"], u=cj["u"], E=cj["E"],
                        P=np.full(k, np.nan), x_left=x_left)
        if isinstance(prof, TableProfile):
            coord = prof.coord
            columns = prof.columns()
            if exponent != 0:  # coord x and x extents (emuscl.deck.geometry)
                mass = profiles.table_layer_mass(columns, coord, *layer.x, rho_ref=rho_ref)
                planar = profiles.mass_edges_for_layer(
                    x=layer.x, cells=layer.cells, grading=layer.grading, mass=mass,
                    rho_ref=rho_ref, mu_start=0.0)
                gamma = material.gamma if isinstance(material, mats.IdealGas) else None
                tab = profiles.radial_table_profile(planar, columns, layer.x[0], exponent,
                                                    mu_start=mu_start, phase_gamma=gamma)
                return Setup._table_cells(material, tab, tab["mu_edges"], layer.x[0],
                                          layer.cells)
            if layer.x is not None:
                mass = profiles.table_layer_mass(columns, coord, *layer.x, rho_ref=rho_ref) \
                    if coord == Coordinate.X else None
                mu_edges = profiles.mass_edges_for_layer(
                    x=layer.x, cells=layer.cells, grading=layer.grading, mass=mass,
                    rho_ref=rho_ref, mu_start=mu_start)
                x_left = layer.x[0]
            else:
                mu_edges = profiles.mass_edges_for_layer(
                    r=layer.r, cells=layer.cells, grading=layer.grading, rho_ref=rho_ref,
                    mu_start=mu_start)
                x_left = 0.0
            gamma = material.gamma if isinstance(material, mats.IdealGas) else None
            local = mu_edges - mu_edges[0] + (rho_ref * layer.r[0] if layer.r is not None else 0.0)
            tab = profiles.table_profile(local, columns, coord, rho_ref=rho_ref,
                                         x_left=x_left, phase_gamma=gamma)
            return Setup._table_cells(material, tab, mu_edges, x_left, layer.cells)
        raise InputError(f"layers[{index}].profile: not a profile: {type(prof).__name__}")

    @staticmethod
    def _table_cells(material, tab, mu_edges, x_left, k) -> dict:
        """A table layer's cells from its mass averages ``tab`` (water: P on the Tait
        curve at the mean V; a gas: E; otherwise the mass-averaged p)."""
        E = tab["E"] if tab["E"] is not None else np.full(k, np.nan)
        P = np.asarray(tab["p_avg"], dtype=float)
        if isinstance(material, mats.Water):
            params = mats.pack([material])
            P = np.array([_tait_p(params, v) for v in tab["V"]])
        return dict(mu_edges=mu_edges, V=tab["V"], u=tab["u"], E=E, P=P, x_left=x_left)

    def _probes(self):
        nodes, sides = [], []
        x0 = self.grid.node_f[N_XM]
        for probe in self.problem.probes:
            if probe.layer is not None:
                first, last = self.layer_nodes[probe.layer]
                if probe.side == ProbeSide.LEFT:
                    nodes.append(first)
                    sides.append(1)
                else:
                    nodes.append(last)
                    sides.append(-1)
            else:
                i = int(np.argmin(np.abs(x0 - probe.x)))
                nodes.append(i)
                sides.append(1 if i < len(x0) - 1 else -1)
        return np.array(nodes, dtype=np.int64), np.array(sides, dtype=np.int64)


def _tait_p(params, V):
    from .eos import water_pressure

    return water_pressure(params, 0, V)


def _bc_table(spec) -> np.ndarray:
    if spec.table is not None:
        return np.ascontiguousarray(spec.table, dtype=float)
    return np.array([[0.0, spec.value if spec.value is not None else 0.0]])


def _material_table(problem: Problem) -> str:
    return json.dumps({name: {k: v for k, v in asdict(m).items()}
                       for name, m in problem.materials.items()}, default=str)


class Simulation:
    """A run of one problem (see the module docstring).

    ``limits`` (:class:`emuscl.budget.Limits`; default: the deck's ``run.max_steps`` and
    ``run.max_wall``) are checked here, before and after the grid is built (an
    :class:`InputError` or an :class:`InputWarning`; the estimates are kept in
    ``estimate``), and stop the run (:class:`RunLimitReached`)."""

    def __init__(self, problem: Problem, check_geometry: bool | None = None,
                 limits: budget.Limits | None = None):
        self.problem = problem
        if text := problem.step_rule_warning():
            warnings.warn(text, InputWarning, stacklevel=2)
        if check_geometry is None:
            check_geometry = os.environ.get("EMUSCL_DEBUG", "") not in ("", "0")
        self.check_geometry = check_geometry
        self.limits = budget.Limits.for_problem(problem) if limits is None else limits
        memory = budget.check_before_grid(problem, self.limits)
        try:
            self.setup = Setup(problem)
            self.workspace = Workspace(self.setup.grid, self.setup.probe_nodes,
                                       self.setup.probe_sides)
        except MemoryError:
            raise budget.out_of_memory(problem, memory) from None
        self.grid: Grid = self.setup.grid
        self.t = 0.0
        self.steps = 0
        self.events: list[tuple[float, int, int, int]] = []
        self.monitor = self.workspace.monitor  # lowest P* - p_v ever at a closed cracked node
        self.settings = StepSettings(cfl=problem.cfl, order=problem.order,
                                     vacuum_epsilon=problem.vacuum_epsilon,
                                     check_geometry=check_geometry,
                                     step_rule=STEP_RULES[problem.step_rule])
        started = time.perf_counter()
        self.estimate = budget.check_first_step(problem, self.grid, self.workspace,
                                                self.settings, self.limits, memory)
        # the trial of the first step compiles the kernels (or loads them from the cache)
        self.trial_step_time = time.perf_counter() - started
        self.first_frame_time = self.first_step_time = 0.0  # measured by run()
        expected = self.estimate.steps
        self.xt_record = XtRecorder(self.grid.n_cells, None if expected is None
                                    else min(expected, self.limits.step_cap))

    @classmethod
    def from_deck(cls, path, overrides: dict | None = None) -> "Simulation":
        return cls(load_deck(path, overrides))

    # -- frames --------------------------------------------------------------------

    def frame_arrays(self, grid: Grid | None = None):
        g = self.grid if grid is None else grid
        n = g.n_cells
        x, rho, u, p, e, tau = (np.empty(n) for _ in range(6))
        cell_output(g.params, g.cell_f, g.cell_i, g.node_f, x, rho, u, p, e, tau)
        damage = g.node_f[N_DAMAGE].copy()
        rows = g.cell_i[CI_ROW]
        k_values = np.where(g.params[rows, mats.PHASE] == mats.SOLID, g.params[rows, mats.TB_K], np.inf)
        node_k = np.concatenate([[np.inf], k_values[:-1], [np.inf]])
        finite = np.isfinite(node_k) & (node_k > 0.0)
        damage = np.divide(damage, node_k, out=np.zeros_like(damage), where=finite)
        cells = dict(x=x, rho=rho, u=u, p=p, e=e, tau=tau, tau_tz=g.cell_f[C_TAU_TZ].copy())
        nodes = dict(x_minus=g.node_f[N_XM].copy(), x_plus=g.node_f[N_XP].copy(),
                     vacuum=g.node_i[NI_VAC].astype(np.int8),
                     cracked=g.node_i[NI_CRACKED].astype(np.int8), damage=damage)
        return cells, nodes

    def record_arrays(self):
        """The x-t record's variables of the current state (:data:`emuscl.xt_record.RECORD_VARIABLES`):
        the values :meth:`frame_arrays` gives them, as views of the grid rather than a
        whole frame computed (the record copies them, :meth:`XtRecorder.add`)."""
        g = self.grid
        cells = dict(p=g.cell_f[C_P], u=g.cell_f[C_U])
        nodes = dict(x_minus=g.node_f[N_XM], x_plus=g.node_f[N_XP], vacuum=g.node_i[NI_VAC])
        return cells, nodes

    def _frame_times(self):
        times = sorted({float(f) for f in self.problem.frames if 0.0 < f < self.problem.t_end})
        return times + [self.problem.t_end]

    # -- running -------------------------------------------------------------------

    def run(self, output=None, *, progress: bool | None = None, max_steps: int | None = None,
            max_wall: float | None = None,
            checkpoint_every: "CheckpointSchedule | None" = None, resume: bool = False,
            handle_signals: bool = False, dataset: bool = True):
        """Run to t_end, writing ``output`` (NetCDF); returns the output as a Dataset
        (``dataset=False``, with an ``output``: None, and xarray is not imported).

        With ``output=None`` the file goes to a temporary directory and the Dataset is
        loaded into memory. ``max_steps`` stops early (the last state is still a frame),
        and so does ``max_wall``: seconds of wall time from this call, checked between
        chunks of steps (about every ``CHUNK_SECONDS``); ``self.t < t_end`` tells. The
        limits of ``self.limits`` instead stop the run with :class:`RunLimitReached`
        (after a frame and a checkpoint, as an interrupt does).
        ``checkpoint_every`` stores the whole state in the file's ``checkpoint`` group on
        a step or wall-time schedule; ``resume`` continues an existing file from its
        checkpoint (the result is bitwise the uninterrupted one). With
        ``handle_signals`` SIGINT and SIGTERM stop the run after the current step, write
        a frame and a checkpoint, and raise :class:`Interrupted`; from the creation of
        the file to its close, so a signal during the final rewrite of a finished run
        lets it finish. Without ``checkpoint_every`` a run that reaches t_end removes the
        checkpoint an interruption left. The output is locked for the run
        (:mod:`emuscl.output.lock`).
        """
        from .output import open_run
        from .output.lock import hold_output

        deadline = None if max_wall is None else time.perf_counter() + max_wall
        temp_dir = None
        if output is None:
            if resume:
                raise InputError("resume: needs the output file of the interrupted run (-o)")
            temp_dir = tempfile.TemporaryDirectory(prefix="emuscl-")
            output = Path(temp_dir.name) / "run.nc"
        output = Path(output)
        if output.parent and not output.parent.exists():
            output.parent.mkdir(parents=True, exist_ok=True)
        self.output = output
        with StopFlag(handle_signals) as stop, hold_output(output):
            if resume:
                writer = self._resume_writer(output)
            else:
                budget.check_disk(self.estimate, output, self.problem.deck_path or "deck")
                writer = self._new_writer(output)
            try:
                self._loop(writer, progress, max_steps, deadline, checkpoint_every, stop)
                if checkpoint_every is None and self._reached_end:
                    writer.remove_group("checkpoint")  # left by an interruption
            finally:
                # a temporary file is read once and deleted: no canonical rewrite for it
                writer.close(canonical=temp_dir is None)
        if not dataset and temp_dir is None:
            return None
        ds = open_run(output)
        if temp_dir is not None:
            from .output import read_group
            from .xt_record import attach_record

            ds = ds.load()
            ds.close()
            ds = attach_record(ds, read_group(output, RECORD_GROUP))
            temp_dir.cleanup()
        return ds

    def _new_writer(self, output):
        from .output import RunWriter

        problem = self.problem
        g = self.grid
        setup = self.setup
        return RunWriter(
            output, n_cells=g.n_cells,
            cell_static=dict(r=setup.r, dr=g.cell_f[C_DM] / problem.ref_density,
                             layer=setup.layer_of_cell.astype(np.int32),
                             phase=g.params[g.cell_i[CI_ROW], mats.PHASE].astype(np.int8)),
            attrs=dict(title=problem.title, deck=problem.deck_text, emuscl_version=package_version(),
                       order=problem.order, cfl=problem.cfl, step_rule=problem.step_rule,
                       limiter=problem.limiter,
                       geometry=problem.geometry, t_end=problem.t_end, ref_density=problem.ref_density,
                       materials=_material_table(problem)),
            probe_names=[p.name for p in problem.probes],
            layer_materials=[layer.material for layer in problem.layers])

    # -- checkpoints ---------------------------------------------------------------

    def _checkpoint(self, writer, next_frame):
        self._flush_steps(writer, None, 0, force=True)  # n_steps below counts every step
        g = self.grid
        writer.write_group("checkpoint", dict(
            cell_f=g.cell_f, cell_i=g.cell_i, node_f=g.node_f, node_i=g.node_i,
            monitor=self.monitor, t=float(self.t), steps=int(self.steps),
            next_frame=int(next_frame), n_frames=int(self._frames_written),
            n_steps=int(writer.n_steps), n_events=int(writer.n_events),
            order=int(self.problem.order), cfl=float(self.problem.cfl),
            step_rule=int(self.settings.step_rule), n_cells=int(g.n_cells),
            geometry=int(g.bc_kind[BK_GEOMETRY]), limiter=int(g.bc_kind[BK_LIMITER])))
        self._write_xt_record(writer)
        self._last_checkpoint_wall = time.perf_counter()

    def _resume_writer(self, output):
        from .output import RunWriter, read_group, repair_run

        if not output.is_file():
            raise InputError(f"{output}: --resume: no such output file")
        repair_run(output)  # a kill in the middle of a write leaves torn rows: trim them
        ckpt = read_group(output, "checkpoint")
        if ckpt is None:
            raise InputError(f"{output}: --resume: the file holds no checkpoint "
                             "(run with --checkpoint-every, or start afresh without --resume)")
        g = self.grid
        if (int(ckpt["n_cells"]) != g.n_cells or int(ckpt["order"]) != self.problem.order
                or float(ckpt["cfl"]) != self.problem.cfl
                or int(ckpt.get("step_rule", STEP_RULES["paper"])) != self.settings.step_rule
                or int(ckpt.get("geometry", GEOMETRY_PLANAR)) != int(g.bc_kind[BK_GEOMETRY])
                or int(ckpt.get("limiter", LIMITER_PAPER)) != int(g.bc_kind[BK_LIMITER])):
            raise InputError(f"{output}: --resume: the checkpoint was written with other "
                             "settings (cells, order, cfl, step rule, limiter or geometry "
                             "differ from this command's)")
        from .output import open_run

        with open_run(output) as stored:
            stored_deck = stored.attrs.get("deck")
        if stored_deck is not None and stored_deck != self.problem.deck_text:
            raise InputError(f"{output}: --resume: the file was written from a different deck")
        writer = RunWriter.reopen(output)
        for name in ("cell_f", "cell_i", "node_f", "node_i"):
            target = getattr(g, name)
            stored_array = np.asarray(ckpt[name], dtype=target.dtype)
            if stored_array.shape != target.shape:
                raise InputError(f"{output}: --resume: checkpoint.{name} has shape "
                                 f"{stored_array.shape}, this emuscl's grid {target.shape}: the "
                                 "checkpoint was written by another version; start afresh")
            target[...] = stored_array
        self.monitor[...] = np.asarray(ckpt["monitor"], dtype=float)
        self.t = float(ckpt["t"])
        self.steps = int(ckpt["steps"])
        self._resume_frame = int(ckpt["next_frame"])
        writer.truncate(n_frames=int(ckpt["n_frames"]), n_steps=int(ckpt["n_steps"]),
                        n_events=int(ckpt["n_events"]))
        self._frames_written = int(ckpt["n_frames"])
        self._events_written = 0
        self.xt_record.restore(read_group(output, RECORD_GROUP), self.steps)
        return writer

    # -- the loop ------------------------------------------------------------------

    def _loop(self, writer, progress, max_steps, deadline, checkpoint_every, stop):
        problem = self.problem
        g = self.grid
        work = self.workspace
        frames = self._frame_times()
        self._reached_end = False
        self._pending_steps, self._pending_rows = [], 0
        self._steps_written_wall = time.perf_counter()
        resumed = getattr(self, "_resume_frame", None)
        started = time.perf_counter()
        if resumed is None:
            cells, nodes = self.frame_arrays()
            writer.write_frame(0.0, cells, nodes)
            self._frames_written = 1
            self.xt_record.add(0, 0.0, cells, nodes)
            next_frame = 0
        else:
            next_frame = resumed
        bar = progress_bar(problem.t_end, progress)
        wall = time.perf_counter()
        self.first_frame_time = wall - started  # compiles the frame's kernel, cold
        self._last_checkpoint_wall = wall
        seconds_per_step = max(1e-4, FIRST_CELL_STEP_SECONDS * g.n_cells)
        projected = False  # warned that the steps to t_end pass the limit
        self.first_step_time = None  # the first chunk: one step, compiling the kernels
        t = self.t
        helper = warmup.start(work.kernel_arguments(g, t, frames[-1], self.settings, work.steps))
        try:
            t_end = frames[-1]
            while next_frame < len(frames):
                hit = self.limits.reached(self.steps, time.perf_counter() - wall)
                if hit is not None:
                    self._checkpoint(writer, next_frame)
                    if next_frame == 0 or frames[next_frame - 1] != t:
                        cells, nodes = self.frame_arrays()
                        writer.write_frame(t, cells, nodes)
                    raise RunLimitReached(
                        f"{self.output}: stopped by {hit} at t = {t:.6e} s (step "
                        f"{self.steps:,}) of t_end = {t_end:.6g} s; every frame so far is "
                        "kept, with a last frame at the stop and a checkpoint: continue "
                        "with --resume and a higher limit")
                limit = max(1, min(STEP_BUFFER, int(CHUNK_SECONDS / seconds_per_step)))
                first = self.first_step_time is None
                if first:
                    limit = 1
                if max_steps is not None:
                    limit = min(limit, max_steps - self.steps)
                limit = min(limit, self.limits.step_cap - self.steps)
                if checkpoint_every is not None and checkpoint_every.steps:
                    limit = min(limit, checkpoint_every.steps - self.steps % checkpoint_every.steps)
                # the run steps towards t_end; an earlier frame comes from a copy
                frame_due = frames[next_frame] < t_end
                if frame_due:
                    limit = min(limit, self._steps_to_frame(frames[next_frame] - t))
                    before = (t, g.copy())
                chunk_start = time.perf_counter()
                chunk = advance_until(g, work, t, t_end, self.settings, max_steps=limit,
                                      record=self.xt_record.kernel_record(self.steps))
                if first:
                    self.first_step_time = time.perf_counter() - chunk_start
                elif chunk.steps:
                    seconds_per_step = max((time.perf_counter() - chunk_start) / chunk.steps, 1e-7)
                    self._dt_recent = float(np.max(work.steps[:chunk.steps, REC_DT]))
                    if not projected and time.perf_counter() - wall > budget.PROJECTION_SECONDS:
                        projected = self._warn_projection(self.steps + chunk.steps, chunk.t)
                self.steps += chunk.steps
                self.events.extend(work.event_rows(chunk.n_events))
                self._flush_steps(writer, work.steps, chunk.steps, t)
                if bar is not None:
                    bar.update(chunk.t - t)
                    rate = self.steps / max(time.perf_counter() - wall, 1e-9)
                    bar.set_postfix(steps=self.steps, steps_per_s=f"{rate:.0f}")
                t = chunk.t
                self.t = t
                if chunk.status != STEP_OK:
                    self._flush_steps(writer, None, 0, force=True)
                    raise self._failure(chunk.status, t, work.failure, work.faces, writer)
                if next_frame < len(frames) and frames[next_frame] <= t:
                    self._flush_steps(writer, None, 0, force=True)
                if self.xt_record.due(self.steps):
                    cells, nodes = self.record_arrays()
                    self.xt_record.add(self.steps, t, cells, nodes)
                while next_frame < len(frames) and frames[next_frame] <= t:
                    t_frame = frames[next_frame]
                    grid = g if t_frame == t else self._frame_grid(before, t_frame)
                    cells, nodes = self.frame_arrays(grid)
                    writer.write_frame(t_frame, cells, nodes)
                    self._frames_written += 1
                    next_frame += 1
                if checkpoint_every is not None and checkpoint_every.due(self, time.perf_counter()):
                    self._checkpoint(writer, next_frame)
                if stop.requested and next_frame < len(frames):
                    self._checkpoint(writer, next_frame)
                    cells, nodes = self.frame_arrays()
                    writer.write_frame(t, cells, nodes)
                    raise Interrupted(
                        f"{self.output}: interrupted at t = {t:.6e} s (step {self.steps}); every "
                        "frame so far is kept with a checkpoint: continue with --resume")
                if (max_steps is not None and self.steps >= max_steps) or (
                        deadline is not None and next_frame < len(frames)
                        and time.perf_counter() >= deadline):
                    if next_frame == 0 or frames[next_frame - 1] != t:
                        cells, nodes = self.frame_arrays()
                        writer.write_frame(t, cells, nodes)
                    break
            self._flush_steps(writer, None, 0, force=True)
            if self.xt_record.enabled:
                cells, nodes = self.record_arrays()
                self.xt_record.add(self.steps, t, cells, nodes, last=True)
            self._write_xt_record(writer)
            self._reached_end = next_frame == len(frames)
        finally:
            self.t = t
            warmup.stop(helper)
            if bar is not None:
                bar.close()
        self.wall_time = time.perf_counter() - wall
        if self.first_step_time is None:
            self.first_step_time = 0.0

    def timing_summary(self) -> str:
        """The wall time of the run split into compiling and stepping: the trial of the
        first step at setup (:func:`emuscl.budget.first_step`), the first frame and the
        run's first step compile the kernels or load them from Numba's cache; the rate in
        cell-updates per second counts only the steps after the first."""
        compiling = self.trial_step_time + self.first_frame_time + self.first_step_time
        stepping = max(self.wall_time - self.first_step_time, 0.0)
        later = max(self.steps - 1, 0)
        rate = later * self.grid.n_cells / max(stepping, 1e-9)
        return (f"compiling or loading the kernels (first step and frame) {compiling:.2f} s, "
                f"{later:,} more steps {stepping:.2f} s ({rate / 1e6:.2f} M cell-updates/s)")

    def _warn_projection(self, steps: int, t: float) -> bool:
        """Warn (once) when the current step projects more steps to t_end than the
        limit allows (:func:`emuscl.budget.projected_steps`); True when it warned."""
        text = budget.projected_steps(self.problem, self.limits, steps, t, self._dt_recent)
        if text:
            warnings.warn(text, InputWarning, stacklevel=3)
        return bool(text)

    def _steps_to_frame(self, span: float) -> int:
        """Steps the run may take in one chunk towards a frame ``span`` seconds ahead:
        one fewer than the frame is away at the largest recent step, so that a chunk
        seldom passes the frame (when it does, :meth:`_frame_grid` replays it from its
        start), and at least 1."""
        dt = getattr(self, "_dt_recent", 0.0)
        if not dt > 0.0:
            return 1
        return max(1, min(STEP_BUFFER, int(span / dt) - 1))

    def _frame_grid(self, before, t_frame: float) -> Grid:
        """The state at ``t_frame`` for a frame the run has stepped past: a copy of the
        grid from the chunk's start (``before`` = (t, grid)) stepped to ``t_frame``, its
        last step cut to land there. The run itself never cuts a step for a frame, so
        its steps and results do not depend on which frames are written."""
        t, start = before
        grid = start.copy()  # ``before`` may serve a second frame within the same chunk
        work = getattr(self, "_frame_workspace", None)
        if work is None:
            work = self._frame_workspace = Workspace(grid)
        while t < t_frame:
            chunk = advance_until(grid, work, t, t_frame, self.settings)
            if chunk.status != STEP_OK:
                raise self._failure(chunk.status, chunk.t, work.failure, work.faces, None)
            t = chunk.t
        return grid

    def _write_xt_record(self, writer) -> None:
        """The x-t record so far as the run file's ``xt_record`` group
        (:mod:`emuscl.xt_record`)."""
        if self.xt_record.count:
            data, units, dims = self.xt_record.content()
            writer.write_group(RECORD_GROUP, data, units=units, dims=dims)

    def _flush_steps(self, writer, buffer, filled, t_start=0.0, *, force: bool = False):
        """Queue the step rows of a chunk that started at ``t_start`` and write the queue
        (and the new events) when due: ``HISTORY_WRITE_SECONDS`` of wall time after the
        last write, at ``HISTORY_QUEUE_ROWS`` rows, or ``force`` (before a frame, a
        checkpoint or a failure report, and at the end), so that neither the chunks
        (every ``CHUNK_SECONDS``) nor the short ones ending on the x-t record's steps cost
        a file write each.

        ``t_step`` indexes the histories' time axis, so it must increase strictly: a step
        whose dt is below the resolution of t (t + dt == t) is a numerical failure."""
        if filled:
            self._check_step_times(buffer, filled, t_start)
            self._pending_steps.append(buffer[:filled].copy())
            self._pending_rows += filled
        now = time.perf_counter()
        if not self._pending_rows or not (
                force or self._pending_rows >= HISTORY_QUEUE_ROWS
                or now - self._steps_written_wall >= HISTORY_WRITE_SECONDS):
            return
        rows = np.concatenate(self._pending_steps)
        self._pending_steps, self._pending_rows = [], 0
        self._steps_written_wall = now
        names = ["t_step", "dt", "scs", "scs_solid", "scs_water", "scs_interface", "mass", "momentum"]
        for probe in self.problem.probes:
            names += [f"probe_{probe.name}_u", f"probe_{probe.name}_p", f"probe_{probe.name}_x"]
        writer.write_steps({name: rows[:, k].copy() for k, name in enumerate(names)})
        self._flush_events(writer)

    def _check_step_times(self, buffer, filled, t_start) -> None:
        """Raise NumericalFailure at the first of a chunk's steps that did not advance t."""
        t = buffer[:filled, REC_T]
        if filled <= FEW_STEPS:  # the short chunks that end on the x-t record's steps
            previous = t_start
            for value in t.tolist():
                if value <= previous:
                    break
                previous = value
            else:
                return
        stalled = np.flatnonzero(t <= np.concatenate(([t_start], t[:-1])))
        if stalled.size:
            i = int(stalled[0])
            step = self.steps - filled + i + 1
            raise NumericalFailure(
                f"{self.output}: the time step dt = {buffer[i, REC_DT]:.3e} s fell below the "
                f"resolution of t = {t[i]:.6e} s at step {step:,} (t + dt == t); the frames "
                "so far are kept", {"t": float(t[i]), "step": step,
                                    "dt": float(buffer[i, REC_DT])})

    def _flush_events(self, writer):
        written = getattr(self, "_events_written", 0)
        new = self.events[written:]
        if new:
            arr = np.array(new)
            writer.write_events(arr[:, 0], arr[:, 1].astype(np.int32), arr[:, 2].astype(np.int8),
                                arr[:, 3].astype(np.int8))
        self._events_written = len(self.events)

    def _add_shear(self, state: dict, tau: float) -> None:
        """Add ``tau`` to a reported state of a Mie-Grueneisen material (its stress alone
        does not fix its state)."""
        if self.problem.materials[state["material"]].model == "mie_gruneisen":
            state["tau"] = float(tau)

    def _failure(self, status, t, diag, faces, writer) -> NumericalFailure:
        g = self.grid
        index = int(diag[D_INDEX])
        names = self.setup.material_names
        details = dict(t=t, step=self.steps)
        if diag[D_WHAT] == FAILED_NODE:
            i = index
            left = right = None
            if i > 0:
                j = i - 1
                left = dict(material=names[g.cell_i[CI_ROW, j]], rho=1.0 / faces[F_VR, j],
                            u=faces[F_UR, j], p=faces[F_PR, j])
                self._add_shear(left, faces[F_TR, j])
            if i < g.n_cells:
                j = i
                right = dict(material=names[g.cell_i[CI_ROW, j]], rho=1.0 / faces[F_VL, j],
                             u=faces[F_UL, j], p=faces[F_PL, j])
                self._add_shear(right, faces[F_TL, j])
            where = f"node {i}"
            details.update(node=i, left=left, right=right, p_v=float(g.node_f[N_PV, i]))
            if left is not None and right is not None:
                details["riemann_deck"] = _replay_deck(self.problem, left, right, t, i)
        else:
            j = index
            where = f"cell {j}"
            details.update(cell=j, state=dict(material=names[g.cell_i[CI_ROW, j]],
                                              rho=1.0 / g.cell_f[C_V, j], u=g.cell_f[C_U, j],
                                              p=g.cell_f[C_P, j]))
            self._add_shear(details["state"], g.cell_f[C_TAU, j])
        states = {k: v for k, v in details.items() if k in ("left", "right", "state")}
        message = (f"numerical failure at t = {t:.6e} s (step {self.steps}), {where}: "
                   f"{STATUS_TEXT.get(status, 'unknown failure')}; states (SI): "
                   f"{json.dumps(states)}")
        try:
            flat = {"t": t, "step": int(self.steps), "status": int(status), "where": where,
                    "message": message, "details": json.dumps(details)}
            if "riemann_deck" in details:
                flat["riemann_deck"] = details["riemann_deck"]
            writer.write_group("failure", flat)
        except Exception:  # pragma: no cover - the frames already written stay valid
            pass
        return NumericalFailure(message, details)


def _toml_value(value) -> str:
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float) and not math.isfinite(value):
        return "inf" if value > 0 else ("-inf" if value < 0 else "nan")
    return repr(float(value)) if isinstance(value, float) else str(value)


def _replay_deck(problem, left: dict, right: dict, t: float, node: int) -> str:
    """A two-layer Riemann deck of a failing node problem (``emuscl riemann`` replays it)."""
    lines = [f"title = {json.dumps(f'replay of node {node} at t = {t:.6e} s: {problem.title}')}",
             "", "[run]", "t_end = 1e-6", ""]
    for name in sorted({left["material"], right["material"]}):
        material = problem.materials[name]
        if mats.LIBRARY.get(name) == material:
            continue
        lines.append(f"[materials.{name}]")
        lines.append(f"model = {json.dumps(material.model)}")
        for key, value in mats.material_fields(material).items():
            if key != "source":
                lines.append(f"{key} = {_toml_value(value)}")
        lines.append("")
    for side, state, extent in (("left", left, "[-1.0, 0.0]"), ("right", right, "[0.0, 1.0]")):
        material = problem.materials[state["material"]]
        if isinstance(material, mats.Water):
            values = f"u = {_toml_value(state['u'])}, p = {_toml_value(state['p'])}"
        else:
            values = (f"rho = {_toml_value(state['rho'])}, u = {_toml_value(state['u'])}, "
                      f"p = {_toml_value(state['p'])}")
            if "tau" in state:
                values += f", tau = {_toml_value(state['tau'])}"
        lines += ["[[layers]]", f"material = {json.dumps(state['material'])}", f"x = {extent}",
                  "cells = 1", f"state = {{ {values} }}", ""]
    return "\n".join(lines)
