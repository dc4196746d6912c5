"""The x-t record is taken inside the compiled loop: a run returns to Python per chunk,
not per recorded step, and its records are the states of the recorded steps."""

from __future__ import annotations

import numpy as np

import emuscl.simulation as simulation
import emuscl.xt_record as xt_record
from emuscl.deck import parse_deck
from emuscl.scheme.grid import C_P, C_U, N_XM, N_XP
from tests.conftest import flyer_plate_deck


def _problem():
    text = flyer_plate_deck(title="record", t_end="2.0e-6", flyer_cells=10, plate_cells=20,
                            velocity="100.0", plate_end="0.01")
    return parse_deck(text, "deck.toml", ".")


def _counted_run(monkeypatch, sim):
    calls = []
    advance = simulation.advance_until

    def counting(*args, **kwargs):
        calls.append(1)
        return advance(*args, **kwargs)

    monkeypatch.setattr(simulation, "advance_until", counting)
    sim.run(None, progress=False)
    return len(calls)


def test_every_step_recorded_without_returning_per_step(monkeypatch):
    sim = simulation.Simulation(_problem())
    assert sim.xt_record.every == 1
    chunks = _counted_run(monkeypatch, sim)
    record = sim.xt_record
    assert record.count == sim.steps + 1  # step 0 and every step after it
    np.testing.assert_array_equal(record._arrays["step"][: record.count],
                                  np.arange(sim.steps + 1))
    assert chunks < sim.steps / 4, (chunks, sim.steps)
    g, last = sim.grid, record.count - 1
    np.testing.assert_array_equal(record._arrays["p"][last], g.cell_f[C_P].astype(np.float32))
    np.testing.assert_array_equal(record._arrays["u"][last], g.cell_f[C_U].astype(np.float32))
    np.testing.assert_array_equal(record._arrays["x_minus"][last], g.node_f[N_XM].astype(np.float32))
    np.testing.assert_array_equal(record._arrays["x_plus"][last], g.node_f[N_XP].astype(np.float32))
    assert np.all(np.diff(record._arrays["t"][: record.count]) > 0)


def test_a_full_record_is_thinned_and_stays_evenly_spaced(monkeypatch):
    monkeypatch.setattr(xt_record, "MAX_RECORDS", 20)
    sim = simulation.Simulation(_problem())
    sim.xt_record = xt_record.XtRecorder(sim.grid.n_cells, 5)  # far fewer steps than taken
    _counted_run(monkeypatch, sim)
    record = sim.xt_record
    k, steps = record.every, record._arrays["step"][: record.count]
    assert k > 1 and record.count <= 20
    expected = np.arange(0, sim.steps + 1, k)
    if expected[-1] != sim.steps:
        expected = np.append(expected, sim.steps)  # the run's last state
    np.testing.assert_array_equal(steps, expected)
