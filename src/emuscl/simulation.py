"""Simulation: build the grid from a Problem, run the step loop, write frames and steps.

Python API::

    sim = Simulation.from_deck("examples/riemann_I.toml")
    ds = sim.run("out.nc")          # xarray.Dataset of the output file

The loop itself is the kernel :func:`emuscl.scheme.step.advance`; this module only
prepares arrays, decides when frames are due, buffers step diagnostics and reports.
"""

from __future__ import annotations

import json
import math
import os
import sys
import tempfile
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np

from . import materials as mats
from . import profiles
from .deck import Problem, load_deck
from .errors import InputError, NumericalFailure
from .eos import water_volume
from .scheme.diagnostics import N_DIAG, cell_output
from .scheme.grid import (
    BC_NAMES, C_DM, C_P, C_SP, C_SU, C_SV, C_TAU, C_U, C_V, CI_ROW, N_DAMAGE, N_PSM,
    N_USM, N_USP, N_XM, N_XP, NI_CRACKED, NI_VAC, STEP_DT_COLLAPSED, STEP_NONFINITE,
    STEP_OK, STEP_RIEMANN_FAILED, STEP_TANGLED, Grid, build_grid,
)
from .scheme.run import E_CAUSE, E_KIND, E_NODE, E_T, advance_many
from .scheme.step import D_INDEX, D_WHAT, F_PL, F_PR, F_UL, F_UR, F_VL, F_VR

STEP_BUFFER = 1024
STATUS_TEXT = {
    STEP_RIEMANN_FAILED: "the local Riemann problem could not be solved",
    STEP_NONFINITE: "a cell state became non-finite or left its EOS",
    STEP_DT_COLLAPSED: "the time step collapsed (zones would tangle)",
    STEP_TANGLED: "zones tangled (x_minus > x_plus or a slab of non-positive width)",
}


def _version() -> str:
    try:
        from importlib.metadata import version

        return version("emuscl")
    except Exception:  # pragma: no cover
        return "0+unknown"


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
        rows, layer_ids, dm, V, u, E, P = [], [], [], [], [], [], []
        mu = 0.0
        x_left = None
        self.layer_nodes = []
        n_cells = 0
        for index, layer in enumerate(problem.layers):
            material = problem.materials[layer.material]
            row = names.index(layer.material)
            cells = self._layer_cells(layer, material, mu, problem.ref_density, index)
            if x_left is None:
                x_left = cells.pop("x_left")
            else:
                cells.pop("x_left")
            mu_edges = cells.pop("mu_edges")
            mu = mu_edges[-1]
            k = len(mu_edges) - 1
            rows.append(np.full(k, row))
            layer_ids.append(np.full(k, index))
            dm.append(np.diff(mu_edges))
            V.append(cells["V"])
            u.append(cells["u"])
            E.append(cells["E"])
            P.append(cells["P"])
            self.layer_nodes.append((n_cells, n_cells + k))
            n_cells += k
        left, right = problem.boundary_left, problem.boundary_right
        self.grid = build_grid(
            self.params, np.concatenate(rows), np.concatenate(layer_ids), np.concatenate(dm),
            np.concatenate(V), np.concatenate(u), np.concatenate(E), np.concatenate(P),
            x_left, [BC_NAMES[left.kind], BC_NAMES[right.kind]], _bc_table(left), _bc_table(right))
        self.layer_of_cell = np.concatenate(layer_ids)
        self.r = (np.cumsum(self.grid.cell_f[C_DM]) - 0.5 * self.grid.cell_f[C_DM]) / problem.ref_density
        self.probe_nodes, self.probe_sides = self._probes()

    @staticmethod
    def _layer_cells(layer, material, mu_start, rho_ref, index) -> dict:
        if layer.state is not None:
            rho, u, p = layer.state["rho"], layer.state["u"], layer.state["p"]
            mu_edges = profiles.mass_edges_for_layer(
                x=layer.x, r=layer.r, cells=layer.cells, grading=layer.grading, rho=rho,
                rho_ref=rho_ref, mu_start=mu_start)
            k = layer.cells
            x_left = layer.x[0] if layer.x is not None else 0.0
            return dict(mu_edges=mu_edges, V=np.full(k, 1.0 / rho), u=np.full(k, u),
                        E=np.full(k, np.nan), P=np.full(k, p), x_left=x_left)
        prof = layer.profile
        if prof["kind"] == "cj_taylor_wave":
            gamma = material.gamma
            if layer.r is not None:
                mass = rho_ref * (layer.r[1] - layer.r[0])
            else:
                mass = prof["rho0"] * (layer.x[1] - layer.x[0]) * (gamma - 1.0) / gamma
            mu_edges = profiles.mass_edges_for_layer(
                r=(0.0, mass / rho_ref), cells=layer.cells, grading=layer.grading,
                rho_ref=rho_ref, mu_start=mu_start)
            cj = profiles.cj_taylor_wave(mu_edges, rho0=prof["rho0"], D=prof["D"], gamma=gamma)
            x_left = layer.x[0] if layer.x is not None else 0.0
            k = layer.cells
            return dict(mu_edges=mu_edges, V=cj["V"], u=cj["u"], E=cj["E"],
                        P=np.full(k, np.nan), x_left=x_left)
        if prof["kind"] == "table":
            coord = prof["coord"]
            columns = {coord: prof[coord], "rho": prof["rho"], "u": prof["u"], "p": prof["p"]}
            extent = layer.x if coord == "x" else layer.r
            if layer.x is not None:
                mass = profiles.table_layer_mass(columns, coord, *layer.x, rho_ref=rho_ref) \
                    if coord == "x" else None
                mu_edges = profiles.mass_edges_for_layer(
                    x=layer.x, cells=layer.cells, grading=layer.grading, mass=mass,
                    rho_ref=rho_ref, mu_start=mu_start)
                x_left = layer.x[0]
            else:
                mu_edges = profiles.mass_edges_for_layer(
                    r=layer.r, cells=layer.cells, grading=layer.grading, rho_ref=rho_ref,
                    mu_start=mu_start)
                x_left = 0.0
            del extent
            gamma = material.gamma if isinstance(material, mats.IdealGas) else None
            local = mu_edges - mu_edges[0] + (rho_ref * layer.r[0] if layer.r is not None else 0.0)
            tab = profiles.table_profile(local, columns, coord, rho_ref=rho_ref,
                                         x_left=x_left, phase_gamma=gamma)
            k = layer.cells
            E = tab["E"] if tab["E"] is not None else np.full(k, np.nan)
            P = np.asarray(tab["p_avg"], dtype=float)
            if isinstance(material, mats.Water):
                params = mats.pack([material])
                P = np.array([_tait_p(params, v) for v in tab["V"]])
            return dict(mu_edges=mu_edges, V=tab["V"], u=tab["u"], E=E, P=P, x_left=x_left)
        raise InputError(f"layers[{index}].profile: unknown kind {prof['kind']!r}")

    def _probes(self):
        nodes, sides = [], []
        x0 = self.grid.node_f[N_XM]
        for probe in self.problem.probes:
            if probe.layer is not None:
                first, last = self.layer_nodes[probe.layer]
                if probe.side == "left":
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
    """A run of one problem (see the module docstring)."""

    def __init__(self, problem: Problem, check_geometry: bool | None = None):
        self.problem = problem
        if check_geometry is None:
            check_geometry = os.environ.get("EMUSCL_DEBUG", "") not in ("", "0")
        self.check_geometry = check_geometry
        self.setup = Setup(problem)
        self.grid: Grid = self.setup.grid
        self.t = 0.0
        self.steps = 0
        self.events: list[tuple[float, int, int, int]] = []
        self.monitor = np.array([np.inf])  # lowest P* ever at a closed cracked node

    @classmethod
    def from_deck(cls, path, overrides: dict | None = None) -> "Simulation":
        return cls(load_deck(path, overrides))

    # -- frames --------------------------------------------------------------------

    def frame_arrays(self):
        g = self.grid
        n = g.n_cells
        x, rho, u, p, e, tau = (np.empty(n) for _ in range(6))
        cell_output(g.params, g.cell_f, g.cell_i, g.node_f, x, rho, u, p, e, tau)
        damage = g.node_f[N_DAMAGE].copy()
        rows = g.cell_i[CI_ROW]
        k_values = np.where(g.params[rows, mats.PHASE] == mats.SOLID, g.params[rows, mats.TB_K], np.inf)
        node_k = np.concatenate([[np.inf], k_values[:-1], [np.inf]])
        finite = np.isfinite(node_k) & (node_k > 0.0)
        damage = np.divide(damage, node_k, out=np.zeros_like(damage), where=finite)
        cells = dict(x=x, rho=rho, u=u, p=p, e=e, tau=tau)
        nodes = dict(x_minus=g.node_f[N_XM].copy(), x_plus=g.node_f[N_XP].copy(),
                     vacuum=g.node_i[NI_VAC].astype(np.int8),
                     cracked=g.node_i[NI_CRACKED].astype(np.int8), damage=damage)
        return cells, nodes

    def _frame_times(self):
        times = sorted({float(f) for f in self.problem.frames if 0.0 < f < self.problem.t_end})
        return times + [self.problem.t_end]

    # -- running -------------------------------------------------------------------

    def run(self, output=None, *, progress: bool | None = None, max_steps: int | None = None):
        """Run to t_end, writing ``output`` (NetCDF); returns the output as a Dataset.

        With ``output=None`` the file goes to a temporary directory and the Dataset is
        loaded into memory. ``max_steps`` stops early (the last state is still a frame).
        """
        from .output import RunWriter, open_run

        temp_dir = None
        if output is None:
            temp_dir = tempfile.TemporaryDirectory(prefix="emuscl-")
            output = Path(temp_dir.name) / "run.nc"
        output = Path(output)
        if output.parent and not output.parent.exists():
            output.parent.mkdir(parents=True, exist_ok=True)
        problem = self.problem
        g = self.grid
        setup = self.setup
        writer = RunWriter(
            output, n_cells=g.n_cells,
            cell_static=dict(r=setup.r, dr=g.cell_f[C_DM] / problem.ref_density,
                             layer=setup.layer_of_cell.astype(np.int32),
                             phase=g.params[g.cell_i[CI_ROW], mats.PHASE].astype(np.int8)),
            attrs=dict(title=problem.title, deck=problem.deck_text, emuscl_version=_version(),
                       order=problem.order, cfl=problem.cfl, t_end=problem.t_end,
                       ref_density=problem.ref_density, materials=_material_table(problem)),
            probe_names=[p.name for p in problem.probes],
            layer_materials=[layer.material for layer in problem.layers])
        try:
            self._loop(writer, progress, max_steps)
        finally:
            writer.close()
        ds = open_run(output)
        if temp_dir is not None:
            ds = ds.load()
            ds.close()
            temp_dir.cleanup()
        return ds

    def _loop(self, writer, progress, max_steps):
        problem = self.problem
        g = self.grid
        n = g.n_cells
        faces = np.zeros((6, n))
        events = np.zeros((max(8 * (n + 1), 4096), 4))
        diag = np.zeros(2, dtype=np.int64)
        n_probe = len(problem.probes)
        buffer = np.zeros((STEP_BUFFER, 2 + N_DIAG + 3 * n_probe))
        cells, nodes = self.frame_arrays()
        writer.write_frame(0.0, cells, nodes)
        frames = self._frame_times()
        next_frame = 0
        bar = _progress_bar(problem.t_end, progress)
        wall = time.perf_counter()
        t = self.t
        try:
            while next_frame < len(frames):
                target = frames[next_frame]
                limit = STEP_BUFFER if max_steps is None else min(STEP_BUFFER, max_steps - self.steps)
                status, t_new, taken, n_events = advance_many(
                    g.params, g.cell_f, g.cell_i, g.node_f, g.node_i, g.bc_kind, g.bc_left,
                    g.bc_right, faces, t, target, problem.cfl, problem.order,
                    problem.vacuum_epsilon, events, 0, diag, buffer[:limit],
                    self.setup.probe_nodes, self.setup.probe_sides, self.check_geometry,
                    self.monitor)
                self.steps += taken
                self._flush_steps(writer, buffer, taken)
                for k in range(n_events):
                    self.events.append((events[k, E_T], int(events[k, E_NODE]),
                                        int(events[k, E_KIND]), int(events[k, E_CAUSE])))
                self._flush_events(writer)
                if bar is not None:
                    bar.update(t_new - t)
                    rate = self.steps / max(time.perf_counter() - wall, 1e-9)
                    bar.set_postfix(steps=self.steps, steps_per_s=f"{rate:.0f}")
                t = t_new
                if status != STEP_OK:
                    self.t = t
                    raise self._failure(status, t, diag, faces, writer)
                if t == target:
                    cells, nodes = self.frame_arrays()
                    writer.write_frame(t, cells, nodes)
                    next_frame += 1
                if max_steps is not None and self.steps >= max_steps:
                    if t != target:
                        cells, nodes = self.frame_arrays()
                        writer.write_frame(t, cells, nodes)
                    break
        finally:
            self.t = t
            if bar is not None:
                bar.close()
        self.wall_time = time.perf_counter() - wall

    def _flush_steps(self, writer, buffer, filled):
        if filled == 0:
            return
        names = ["t_step", "dt", "scs", "scs_solid", "scs_water", "scs_interface", "mass", "momentum"]
        for probe in self.problem.probes:
            names += [f"probe_{probe.name}_u", f"probe_{probe.name}_p", f"probe_{probe.name}_x"]
        writer.write_steps({name: buffer[:filled, k].copy() for k, name in enumerate(names)})

    def _flush_events(self, writer):
        written = getattr(self, "_events_written", 0)
        new = self.events[written:]
        if new:
            arr = np.array(new)
            writer.write_events(arr[:, 0], arr[:, 1].astype(np.int32), arr[:, 2].astype(np.int8),
                                arr[:, 3].astype(np.int8))
        self._events_written = len(self.events)

    def _failure(self, status, t, diag, faces, writer) -> NumericalFailure:
        g = self.grid
        index = int(diag[D_INDEX])
        names = self.setup.material_names
        if diag[D_WHAT] == 0:
            i = index
            left = right = None
            if i > 0:
                j = i - 1
                left = dict(material=names[g.cell_i[CI_ROW, j]], rho=1.0 / faces[F_VR, j],
                            u=faces[F_UR, j], p=faces[F_PR, j])
            if i < g.n_cells:
                j = i
                right = dict(material=names[g.cell_i[CI_ROW, j]], rho=1.0 / faces[F_VL, j],
                             u=faces[F_UL, j], p=faces[F_PL, j])
            where = f"node {i}"
            details = dict(t=t, step=self.steps, node=i, left=left, right=right)
        else:
            j = index
            where = f"cell {j}"
            details = dict(t=t, step=self.steps, cell=j,
                           state=dict(material=names[g.cell_i[CI_ROW, j]], V=g.cell_f[C_V, j],
                                      u=g.cell_f[C_U, j], p=g.cell_f[C_P, j]))
        message = (f"numerical failure at t = {t:.6e} s (step {self.steps}), {where}: "
                   f"{STATUS_TEXT.get(status, 'unknown failure')}; states: "
                   f"{json.dumps({k: v for k, v in details.items() if k in ('left', 'right', 'state')})}")
        try:
            flat = {"t": t, "step": float(self.steps), "status": float(status),
                    "where": where, "message": message, "details": json.dumps(details)}
            writer.write_group("failure", flat)
        except Exception:  # pragma: no cover - the frames already written stay valid
            pass
        return NumericalFailure(message, details)


def _progress_bar(total, progress):
    if progress is None:
        progress = sys.stderr.isatty()
    if not progress:
        return None
    from tqdm import tqdm

    return tqdm(total=total, unit="s", unit_scale=True, desc="emuscl", leave=False,
                bar_format="{desc}: {percentage:3.0f}%|{bar}| t={n:.3e}/{total:.3e} s {postfix}")


def run_cli(args) -> int:
    """``emuscl run DECK [-o OUT] [--order] [--refine] [--cfl] [--plots DIR] [--quiet]``."""
    problem = load_deck(args.deck)
    if getattr(args, "refine", None):
        problem = problem.with_refine(args.refine)
    problem = problem.with_run(order=getattr(args, "order", None), cfl=getattr(args, "cfl", None))
    if getattr(args, "checkpoint_every", None) or getattr(args, "resume", False):
        raise InputError(f"{args.deck}: --checkpoint-every/--resume: not available in this build yet")
    output = Path(args.output) if getattr(args, "output", None) else Path(Path(args.deck).stem + ".nc")
    sim = Simulation(problem)
    quiet = getattr(args, "quiet", False)
    ds = sim.run(output, progress=None if not quiet else False)
    if not quiet:
        print(f"{output}: {sim.steps} steps to t = {sim.t:.6e} s in {sim.wall_time:.2f} s "
              f"({sim.steps * sim.grid.n_cells / max(sim.wall_time, 1e-9) / 1e6:.2f} M cell-updates/s)")
    plots = getattr(args, "plots", None)
    if plots:
        from .plot import run_plots

        files = run_plots(ds, problem, plots)
        if not quiet:
            for f in files:
                print(f"  wrote {f}")
    ds.close()
    return 0
