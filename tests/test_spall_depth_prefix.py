"""The ``spall_depth`` metric re-runs the deck's first steps in memory, without a file:
the node positions are bitwise those of the run's own frame after the same steps."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from emuscl import analysis
from emuscl.deck import load_deck
from emuscl.simulation import Simulation

ROOT = Path(__file__).resolve().parents[1]
DECK = ROOT / "examples" / "sweep_flyer_plate_deck.toml"


def _problem():
    return load_deck(DECK)


def test_prefix_in_memory_matches_the_runs_frame():
    problem = _problem()
    steps = 301  # several chunks of the x-t record and a frame-free stretch
    ds = Simulation(problem).run(None, progress=False, max_steps=steps)
    try:
        want_m = np.asarray(ds["x_minus"].values[-1])
        want_p = np.asarray(ds["x_plus"].values[-1])
        assert int(ds.sizes["t_step"]) == steps
    finally:
        ds.close()
    xm, xp = analysis._node_positions_after(Simulation(problem), steps)
    assert np.array_equal(xm, want_m) and np.array_equal(xp, want_p)


def test_spall_depth_writes_no_second_run_file(monkeypatch):
    problem = _problem()
    ds = Simulation(problem).run(None, progress=False)
    try:
        t_onset, _ = analysis.first_opening(ds, analysis.SPALL)
        assert np.isfinite(t_onset)

        def no_file_run(self, *args, **kwargs):
            raise AssertionError("spall_depth ran the prefix through Simulation.run")

        monkeypatch.setattr(Simulation, "run", no_file_run)
        depth = analysis.compute_metrics(ds, problem, ["spall_depth"])["spall_depth"]
    finally:
        ds.close()
    plate = problem.layers[1]
    assert 0.0 < depth < plate.x[1] - plate.x[0]
