"""The parallel loops give the serial results bitwise; NUMBA_DISABLE_JIT runs the same code.

``advance(..., threads)`` takes the serial loops for ``threads=None`` and the ``prange``
loops otherwise (:func:`emuscl.scheme.driver.use_threads`); the nodes and cells are
independent and every reduction is serial in a fixed order, so any thread count must give
the same bits. Pure-Python mode (``NUMBA_DISABLE_JIT=1``) is the debugging path.
"""

import json
import os
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

from emuscl.deck import load_deck, parse_deck
from emuscl.scheme.grid import EVENT_CLOSE, EVENT_OPEN, N_PS, N_USP, NI_CRACKED
from emuscl.simulation import Simulation

ROOT = Path(__file__).resolve().parents[1]


def sod(decks, n, t_end=0.2):
    """Sod's tube of the shared decks: n cells per half, transmissive ends."""
    text = decks["sod"].format(n=n, left="transmissive", right="transmissive")
    return text.replace("t_end = 0.2", f"t_end = {t_end!r}")


def driven_sod(decks, n):
    """Sod's tube between a piston (velocity boundary) and a pressure boundary."""
    text = decks["sod"].format(n=n, left="wall", right="wall")
    text = text.replace('left = { type = "wall" }', 'left = { type = "velocity", value = 0.3 }')
    return text.replace('right = { type = "wall" }', 'right = { type = "pressure", value = 0.2 }')


def _run(problem, threads, monkeypatch, max_steps=None):
    monkeypatch.setenv("EMUSCL_THREADS", str(threads))
    sim = Simulation(problem)
    sim.run(None, progress=False, max_steps=max_steps)
    return sim


@pytest.mark.parametrize("problem", ["sod", "driven_sod", "explosion"])
def test_two_threads_give_the_serial_bits(problem, monkeypatch, decks):
    if problem == "sod":
        deck = parse_deck(sod(decks, 300), "sod.toml", ROOT)
        steps = None
    elif problem == "driven_sod":  # the velocity and pressure boundary nodes
        deck = parse_deck(driven_sod(decks, 300), "driven_sod.toml", ROOT)
        steps = None
    else:  # fracture, cavitation, vacuum opening and closing
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            deck = load_deck(ROOT / "examples" / "explosion_steel_water_gas.toml")
        steps = 6000
    serial = _run(deck, 1, monkeypatch, steps)
    parallel = _run(deck, 2, monkeypatch, steps)
    assert serial.steps == parallel.steps
    np.testing.assert_array_equal(serial.grid.cell_f, parallel.grid.cell_f)
    np.testing.assert_array_equal(serial.grid.node_f, parallel.grid.node_f)
    np.testing.assert_array_equal(serial.grid.node_i, parallel.grid.node_i)
    assert serial.events == parallel.events
    if problem == "explosion":  # the comparison covered cracks, openings and closings
        assert {kind for _, _, kind, _ in serial.events} == {EVENT_OPEN, EVENT_CLOSE}
        assert serial.grid.node_i[NI_CRACKED].any()
    if problem == "driven_sod":
        assert serial.grid.node_f[N_PS, -1] == 0.2
        assert serial.grid.node_f[N_USP, 0] == 0.3


_NO_JIT_SCRIPT = """
import json, sys
from pathlib import Path
from emuscl.deck import parse_deck
from emuscl.simulation import Simulation
sim = Simulation(parse_deck(sys.argv[1], "sod.toml", Path.cwd()))
sim.run(None, progress=False)
print(json.dumps({"steps": sim.steps, "cells": sim.grid.cell_f[:4].tolist()}))
"""


def test_pure_python_mode_runs_the_same_scheme(monkeypatch, decks):
    text = sod(decks, 20, t_end=0.05)
    env = dict(os.environ, NUMBA_DISABLE_JIT="1", EMUSCL_THREADS="1")
    out = subprocess.run([sys.executable, "-c", _NO_JIT_SCRIPT, text], env=env, cwd=ROOT,
                         capture_output=True, text=True, timeout=600, check=True)
    python = json.loads(out.stdout.strip().splitlines()[-1])
    jitted = _run(parse_deck(text, "sod.toml", ROOT), 1, monkeypatch)
    assert python["steps"] == jitted.steps
    # libm in Python and in LLVM may differ in the last bit of pow/log/exp
    np.testing.assert_allclose(np.array(python["cells"]), jitted.grid.cell_f[:4],
                               rtol=1e-12, atol=1e-15)


_POOL_SCRIPT = """
import json, os
import numba
from emuscl.scheme.driver import use_threads
use_threads(10)
print(json.dumps({"layer": numba.threading_layer(), "left": "OMP_WAIT_POLICY" in os.environ}))
"""


def _start_pool(**settings):
    """Start the threading layer in a fresh process through emuscl: (the layer's name,
    whether OMP_WAIT_POLICY was left in the environment, GNU OpenMP's settings)."""
    env = {k: v for k, v in os.environ.items() if k not in ("OMP_WAIT_POLICY", "GOMP_SPINCOUNT")}
    env.update(settings, OMP_DISPLAY_ENV="VERBOSE")
    out = subprocess.run([sys.executable, "-c", _POOL_SCRIPT], env=env, cwd=ROOT,
                         capture_output=True, text=True, timeout=300, check=True)
    result = json.loads(out.stdout.strip().splitlines()[-1])
    if result["layer"] != "omp" or "GOMP_SPINCOUNT" not in out.stderr:
        pytest.skip(f"threading layer {result['layer']!r} is not GNU OpenMP")
    return result["left"], out.stderr


def test_waiting_threads_sleep_and_the_environment_stays_the_users():
    left, shown = _start_pool()
    assert "GOMP_SPINCOUNT = '0'" in shown  # OMP_WAIT_POLICY=PASSIVE; libgomp's default spins
    assert not left


def test_a_users_wait_policy_is_kept():
    _, shown = _start_pool(OMP_WAIT_POLICY="ACTIVE")
    assert "OMP_WAIT_POLICY = 'ACTIVE'" in shown
    _, shown = _start_pool(GOMP_SPINCOUNT="1234")
    assert "GOMP_SPINCOUNT = '1234'" in shown
