"""Where a step's time goes: nanoseconds per cell-update in each loop over the grid.

Sod's shock tube (the deck of ``benchmarks/peers.py``) is run towards mid-time (t = 0.1,
where the waves span about 30 % of the nodes; at most 6,000 steps, so a large grid
starts earlier), then ``--steps`` steps are taken one kernel at a time, exactly as :func:`emuscl.scheme.step.advance_from_faces` calls them,
each timed from Python (the call overhead, a few microseconds, is included):

    python benchmarks/profile_step.py                 # 16,000 cells, one thread
    python benchmarks/profile_step.py -n 100000 --threads 2
    python benchmarks/profile_step.py --quick         # tiny (a smoke test)
    python benchmarks/profile_step.py --deck examples/explosion_steel_water_gas.toml \
        --prerun 6000 --steps 300                     # any deck: the flagship

With ``--deck`` the timed steps start after ``--prerun`` steps of that deck (``-n`` and
``--step-rule`` are the deck's own), and the gas-border faces of an open vacuum
(:func:`emuscl.scheme.gasborder.gas_border_faces`) are timed with the ends; the timed
steps must take no crack or vacuum event (the loop stops with an error if one fails).

The kernels are the passes of a step: the node solves with their GRP derivatives and
(5.10) bound, the two end nodes, the (5.11)/(5.12) check that stores the time averages,
Tuler-Butcher damage, the cell update, the slopes with the next faces and the node
moves, and the per-step diagnostics.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "src"))

import peers  # noqa: E402  (the Sod deck)

#: The CFL of ``--step-rule godunov`` (peers.py's).
GODUNOV_CFL = 0.8
KERNELS = ("nodes", "ends", "time step", "damage", "update", "slopes+faces", "diagnostics")


def profile(n: int, steps: int, threads: int, prerun: int | None = None,
            step_rule: str = "paper", deck: str | None = None) -> dict:
    """Mean ns per cell-update of each kernel over ``steps`` steps of Sod at ``n`` cells,
    after ``prerun`` steps (default: towards t = 0.1, at most 6,000 steps); ``step_rule``
    "paper" (CFL 0.9) or "godunov" (CFL 0.8), as ``benchmarks/peers.py`` runs them; or
    ``deck`` (a path) instead of Sod."""
    os.environ["EMUSCL_THREADS"] = str(threads)
    import numba

    from emuscl.deck import load_deck
    from emuscl.scheme import step as S
    from emuscl.scheme.gasborder import gas_border_faces
    from emuscl.scheme.diagnostics import step_diagnostics, step_diagnostics_parallel
    from emuscl.scheme.grid import BK_GEOMETRY, BK_GRAVITY, N_FACE_ROWS, NI_ITER
    from emuscl.scheme.timestep import choose_time_step
    from emuscl.simulation import Simulation

    if deck is None:
        problem = peers.sod_problem(n, step_rule,
                                    peers.CFL if step_rule == "paper" else GODUNOV_CFL)
    else:
        problem = load_deck(deck)
    sim = Simulation(problem)
    if prerun is None:
        prerun = 1 if deck else max(1, min(int(0.585 * n), 6000))  # Sod: t <= 0.1
    sim.run(None, progress=False, max_steps=max(1, prerun))
    t_start = sim.t
    numba.set_num_threads(threads)
    par = threads > 1
    pick = (lambda serial, parallel: parallel) if par else (lambda serial, parallel: serial)
    nodes = pick(S.solve_interior_nodes, S.solve_interior_nodes_parallel)
    damage = pick(S.accumulate_damage, S.accumulate_damage_parallel)
    update = pick(S.update_cells, S.update_cells_parallel)
    slopes = pick(S.new_slopes, S.new_slopes_parallel)
    diagnostics = pick(step_diagnostics, step_diagnostics_parallel)
    thread_arg = threads if par else None
    g = sim.grid
    eps, cfl, rule = problem.vacuum_epsilon, problem.cfl, sim.settings.step_rule
    faces = np.zeros((N_FACE_ROWS, g.n_cells))
    events = np.zeros((4 * g.n_cells + 16, 4))
    diag = np.zeros(2)
    out = np.zeros(8)
    S.reconstruct_faces(g.params, g.cell_f, g.cell_i, faces)
    seconds = dict.fromkeys(KERNELS, 0.0)
    t = sim.t

    def timed(name, kernel, *args):
        start = time.perf_counter()
        result = kernel(*args)
        if warm:
            seconds[name] += time.perf_counter() - start
        return result

    iterations = 0
    for k in range(steps + 3):
        warm = k >= 3
        timed("ends", gas_border_faces, g.params, g.cell_f, g.cell_i, g.node_f, g.node_i, faces,
              g.bc_kind)
        status, n_events, dt_nodes = timed("nodes", nodes, g.params, g.cell_f, g.cell_i,
                                           g.node_f, g.node_i, faces, problem.order, eps, cfl,
                                           rule, 1.0, events, diag, g.bc_kind[2])
        if status != 0:
            raise RuntimeError(f"step {k}: a node solve failed (status {status})")
        iterations += int(np.sum(g.node_i[NI_ITER, 1:-1])) if warm else 0
        for kind, table, sign in ((g.bc_kind[0], g.bc_left, 1.0), (g.bc_kind[1], g.bc_right, -1.0)):
            status, n_events = timed("ends", S.solve_boundary, g.params, g.cell_f, g.cell_i,
                                     g.node_f, g.node_i, faces, kind, table, t, eps, sign,
                                     problem.order, events, n_events, g.bc_kind[2])
        dt = timed("time step", choose_time_step, g.params, g.cell_f, g.cell_i, g.node_f,
                   g.node_i, cfl, rule, dt_nodes, eps, thread_arg, g.bc_kind[BK_GEOMETRY],
                   g.bc_kind[BK_GRAVITY])
        timed("damage", damage, g.params, g.cell_f, g.cell_i, g.node_f, g.node_i, dt)
        status = timed("update", update, g.params, g.cell_f, g.cell_i, g.node_f, dt, diag,
                       g.bc_kind[BK_GEOMETRY], g.bc_kind[BK_GRAVITY])
        if status != 0 or not dt > 0.0:
            raise RuntimeError(f"step {k} failed (status {status}, dt {dt})")
        timed("slopes+faces", slopes, g.params, g.cell_f, g.cell_i, g.node_i, g.node_f, dt,
              problem.order, faces, g.bc_kind[2], g.bc_kind)
        timed("diagnostics", diagnostics, g.params, g.cell_f, g.cell_i, g.node_f, g.node_i,
              out, 0.0, sim.workspace.block_sums)
        t += dt
    updates = steps * g.n_cells
    per_update = {name: s / updates * 1e9 for name, s in seconds.items()}
    return dict(n=g.n_cells, steps=steps, threads=threads, t_start=t_start, t=t, ns=per_update,
                total=sum(per_update.values()),
                iterations=iterations / (steps * (g.n_cells - 1)))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-n", type=int, default=16_000, help="cells (even; default 16,000)")
    parser.add_argument("--steps", type=int, default=300, help="timed steps (default 300)")
    parser.add_argument("--threads", type=int, default=1, help="threads (default 1)")
    parser.add_argument("--prerun", type=int, default=None,
                        help="steps before the timed ones (default: towards t = 0.1, at most 6,000)")
    parser.add_argument("--step-rule", choices=("paper", "godunov"), default="paper",
                        help=f"paper (CFL {peers.CFL}) or godunov (CFL {GODUNOV_CFL})")
    parser.add_argument("--quick", action="store_true", help="400 cells, 20 steps")
    parser.add_argument("--deck", default=None,
                        help="a deck to profile instead of Sod (-n and --step-rule ignored)")
    args = parser.parse_args(argv)
    n, steps = (400, 20) if args.quick else (args.n, args.steps)
    result = profile(n, steps, args.threads, args.prerun, args.step_rule, args.deck)
    what = Path(args.deck).name if args.deck else f"Sod ({args.step_rule} rule)"
    print(f"{what}, {result['n']} cells, {result['steps']} steps from t = {result['t_start']:.4f} "
          f"to {result['t']:.4f}, {result['threads']} thread(s); "
          f"{result['iterations']:.3f} wave-curve evaluations per node solve")
    for name in KERNELS:
        print(f"  {name:<13s} {result['ns'][name]:7.1f} ns per cell-update")
    print(f"  {'total':<13s} {result['total']:7.1f} ns per cell-update "
          f"= {1e3 / result['total']:.2f} M cell-updates/s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
