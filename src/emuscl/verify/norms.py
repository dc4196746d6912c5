"""Error norms against exact solutions and observed orders of accuracy.

* Riemann problems (:func:`riemann_errors`): the exact solver
  (:func:`emuscl.riemann.solution.solve`) sampled at the cells' mass coordinates; the L1
  norm is taken over x, ``sum |q_j - q(mu_j)| dx_j``.
* Smooth simple waves (:func:`smooth_errors`, :mod:`emuscl.verify.waves`): exact cell
  averages against the computed ones, L1 over the mass coordinate.
"""

from __future__ import annotations

import math

import numpy as np

from ..deck import riemann_layers
from ..errors import NumericalFailure
from ..materials import SHEAR_G
from ..mie_gruneisen import stress
from ..riemann.solution import solve
from ..scheme.driver import StepSettings, advance_to
from ..scheme.grid import (BC_TRANSMISSIVE, C_DM, C_E, C_P, C_TAU, C_U, C_V, N_XM, NI_VAC,
                           STEP_OK, build_grid)
from ..scheme.limiter import LIMITER_PAPER
from ..scheme.timestep import STEP_RULE_PAPER
from ..simulation import Simulation
from .waves import MieGruneisenSimpleWave, smooth_wave


def riemann_errors(problem, order: int | None = None, refine: int = 1, *,
                   dataset: bool = True) -> dict:
    """Run a Riemann deck and measure L1 errors of rho, u, p against the exact solution.

    Returns a dict with ``n_cells``, ``L1_rho``, ``L1_u``, ``L1_p`` (SI units times m),
    ``vacuum`` (exact), and, when a vacuum opens, the computed and exact border
    positions ``x_minus``, ``x_plus``, ``x_minus_exact``, ``x_plus_exact`` and the
    largest cell width next to them, plus the dataset under ``ds``; ``final`` holds the
    last state's cell arrays ``x, rho, u, p`` and ``open_vacuums`` the number of open
    vacuum nodes at the end; ``dx`` and ``dm`` the cells' widths (m) and masses (kg/m^2).

    ``dataset=False`` skips the output file: the steps are taken by
    :func:`emuscl.scheme.driver.advance_to` directly (the same kernels and time-step sequence
    as :meth:`Simulation.run` for a deck without extra frames) and ``ds`` is None. It
    saves the NetCDF writing and reading, most of the cost of a small run.
    """
    problem = problem.with_refine(refine).with_run(order=order)
    (mat_l, state_l), (mat_r, state_r) = riemann_layers(problem)
    exact = solve((mat_l, state_l), (mat_r, state_r))
    sim = Simulation(problem)
    interface = sim.setup.layer_nodes[0][1]
    x0 = float(sim.grid.node_f[N_XM, interface])
    mu_edges = np.concatenate([[0.0], np.cumsum(sim.grid.cell_f[C_DM])])
    mu_edges -= mu_edges[interface]
    if dataset:
        ds = sim.run(None, progress=False)
        t = float(ds.time[-1])
        final = {name: ds[name][-1].values for name in ("x", "rho", "u", "p")}
        x_minus = ds.x_minus[-1].values
        x_plus = ds.x_plus[-1].values
        open_vacuums = int(ds.vacuum[-1].values.astype(bool).sum())
    else:
        ds = None
        t = _advance_to_end(sim)
        cells, nodes = sim.frame_arrays()
        final = {name: cells[name] for name in ("x", "rho", "u", "p")}
        x_minus = nodes["x_minus"]
        x_plus = nodes["x_plus"]
        open_vacuums = int(np.count_nonzero(sim.grid.node_i[NI_VAC]))
    mu_c = 0.5 * (mu_edges[1:] + mu_edges[:-1])
    ref = exact.sample(mu_c, t, rho_ref=1.0)
    dx = x_minus[1:] - x_plus[:-1]
    result = dict(n_cells=int(problem.total_cells), t=t, vacuum=bool(exact.vacuum), ds=ds,
                  exact=exact, steps=sim.steps, final=final, reference=ref,
                  open_vacuums=open_vacuums, dx=dx, dm=np.diff(mu_edges))
    for name in ("rho", "u", "p"):
        result[f"L1_{name}"] = float(np.sum(np.abs(final[name] - ref[name]) * dx))
    if exact.vacuum:
        result["x_minus"] = float(x_minus[interface])
        result["x_plus"] = float(x_plus[interface])
        result["x_minus_exact"] = x0 + exact.u_star_left * t
        result["x_plus_exact"] = x0 + exact.u_star_right * t
        result["dx_border"] = float(max(dx[interface - 1], dx[interface]))
    return result


def _advance_to_end(sim) -> float:
    """Step ``sim`` to its t_end without output (see :func:`riemann_errors`); returns t."""
    problem = sim.problem
    chunk, steps = advance_to(sim.grid, problem.t_end, sim.settings, t=sim.t)
    sim.steps += steps
    sim.t = chunk.t
    if chunk.status != STEP_OK:
        raise NumericalFailure(f"{problem.deck_path or problem.title}: step failed at "
                               f"t = {chunk.t:.6e} s (status {chunk.status})")
    return chunk.t


def observed_orders(n_cells, errors) -> list[float]:
    """log(e_k/e_{k+1}) / log(N_{k+1}/N_k) between successive refinements."""
    return [math.log(errors[k] / errors[k + 1]) / math.log(n_cells[k + 1] / n_cells[k])
            for k in range(len(errors) - 1)]


def smooth_errors(case: str, n_cells: int, order: int, cfl: float = 0.8,
                  step_rule: int = STEP_RULE_PAPER, limiter: int = LIMITER_PAPER) -> dict:
    """Run the smooth simple wave of ``case`` on ``n_cells`` and return L1 errors of the
    cell averages of V and u (in mass, integrated over x-length 1 m of domain).
    ``step_rule``: :data:`emuscl.scheme.timestep.STEP_RULE_PAPER` or ``STEP_RULE_GODUNOV``;
    ``limiter``: a code of :data:`emuscl.scheme.limiter.LIMITERS`."""
    wave = smooth_wave(case)
    mu_edges = np.linspace(0.0, wave.length, n_cells + 1)
    init = wave.cell_averages(mu_edges, 0.0)
    is_gas = "E" in init and not isinstance(wave, MieGruneisenSimpleWave)
    zeros = np.zeros(n_cells, dtype=np.int64)
    grid = build_grid(wave.params, zeros, zeros.copy(), np.diff(mu_edges), init["V"], init["u"],
                      init["E"] if is_gas else None, init["P"], 0.0,
                      [BC_TRANSMISSIVE, BC_TRANSMISSIVE], [[0.0, 0.0]], [[0.0, 0.0]],
                      limiter=limiter)
    if isinstance(wave, MieGruneisenSimpleWave):
        # the conserved energy averages; shear by Hooke and stress from the averages
        shear = -wave.params[0, SHEAR_G] * np.log(grid.cell_f[C_V] / wave.V_ref)
        grid.cell_f[C_E] = init["E"]
        grid.cell_f[C_TAU] = shear
        grid.cell_f[C_P] = [stress(wave.params, 0, v, E - 0.5 * u * u, s) for v, u, E, s in
                            zip(grid.cell_f[C_V], grid.cell_f[C_U], init["E"], shear)]
    elif not is_gas:
        # pressure of the averaged volume on the curve through the reference state
        grid.cell_f[C_P] = wave.pressure(grid.cell_f[C_V])
    c_ref = float(wave.lagrangian_c(wave.V_ref))
    t_end = 0.25 * wave.length / c_ref
    settings = StepSettings(cfl=cfl, order=order, vacuum_epsilon=1e-12, step_rule=step_rule)
    chunk, steps = advance_to(grid, t_end, settings)
    if chunk.status != STEP_OK:
        raise RuntimeError(f"smooth {case} run failed at t = {chunk.t}: status {chunk.status}")
    exact = wave.cell_averages(mu_edges, t_end)
    dm = np.diff(mu_edges)
    return dict(n_cells=n_cells, steps=steps, t=t_end,
                L1_V=float(np.sum(np.abs(grid.cell_f[C_V] - exact["V"]) * dm)),
                L1_u=float(np.sum(np.abs(grid.cell_f[C_U] - exact["u"]) * dm) / wave.length),
                scale_u=float(np.max(np.abs(exact["u"]))))
