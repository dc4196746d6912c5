"""Reliability: checkpoint/resume, signals, numerical failures, fuzzing, extreme states."""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import textwrap
import time
import warnings
from pathlib import Path

import h5py
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from emuscl import materials as mats
from emuscl.deck import load_deck, parse_deck
from emuscl.errors import InputError, NumericalFailure
from emuscl.output import open_run
from emuscl.output.reader import intact_lengths
from emuscl.riemann.exact import OK, solve_node
from emuscl.riemann.wavecurves import side_state, wave_curve
from emuscl.simulation import CheckpointSchedule, Simulation

ROOT = Path(__file__).resolve().parents[1]
FLAGSHIP = ROOT / "examples" / "explosion_steel_water_gas.toml"
FUZZ_EXAMPLES = int(os.environ.get("EMUSCL_FUZZ_EXAMPLES", "25"))


def _same_data(a, b):
    return [v for v in a.data_vars if not np.array_equal(a[v].values, b[v].values)]


def _emuscl(*args, **kw):
    return subprocess.Popen([sys.executable, "-m", "emuscl", *map(str, args)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)


# ---------------------------------------------------------------- checkpoint and resume


def test_resume_by_step_count_is_bitwise(tmp_path):
    problem = load_deck(FLAGSHIP)
    schedule = CheckpointSchedule(steps=700)
    Simulation(problem).run(tmp_path / "full.nc", checkpoint_every=schedule)
    Simulation(problem).run(tmp_path / "part.nc", checkpoint_every=schedule, max_steps=2500)
    with open_run(tmp_path / "part.nc") as part:
        assert part.sizes["t_step"] == 2500
    Simulation(problem).run(tmp_path / "part.nc", checkpoint_every=schedule, resume=True)
    with open_run(tmp_path / "full.nc") as a, open_run(tmp_path / "part.nc") as b:
        assert a.sizes == b.sizes
        assert _same_data(a, b) == []


def test_resume_without_checkpoint_is_an_input_error(tmp_path):
    problem = load_deck(FLAGSHIP)
    Simulation(problem).run(tmp_path / "plain.nc", max_steps=10)
    with pytest.raises(InputError, match="no checkpoint"):
        Simulation(problem).run(tmp_path / "plain.nc", resume=True)
    assert CheckpointSchedule.parse("60s").seconds == 60.0
    assert CheckpointSchedule.parse("250").steps == 250
    with pytest.raises(InputError):
        CheckpointSchedule.parse("often")


def _rows_written(path: Path, dim: str) -> int:
    """Rows along ``dim`` present in every member of a run file another process writes
    (0 while it cannot be read): a poll through h5py costs milliseconds where
    :func:`open_run` costs a fifth of a second, which the run would wait for."""
    try:
        with h5py.File(path, "r", locking=False) as h5:
            return intact_lengths(h5).get(dim, (0, 0))[1]
    except Exception:
        return 0


def _wait_for_steps(path: Path, proc, minimum: int, timeout: float = 120.0):
    start = time.time()
    while time.time() - start < timeout:
        if proc.poll() is not None:
            return False
        if path.exists() and _rows_written(path, "t_step") >= minimum:
            return True
        time.sleep(0.2)
    return False


def _long_deck(tmp_path) -> Path:
    deck = tmp_path / "long.toml"
    deck.write_text(FLAGSHIP.read_text().replace("t_end = 2.0e-3", "t_end = 6.0e-3"))
    return deck


def test_sigint_stops_with_exit_130_and_resume_is_bitwise(tmp_path):
    deck = _long_deck(tmp_path)
    out = tmp_path / "run.nc"
    proc = _emuscl("run", deck, "-o", out, "--quiet", "--checkpoint-every", "500")
    assert _wait_for_steps(out, proc, 1500), proc.communicate()
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr and "--resume" in stderr
    with open_run(out) as ds:
        assert ds.sizes["time"] >= 2  # t = 0 and the frame written at the interruption
    proc = _emuscl("run", deck, "-o", out, "--quiet", "--checkpoint-every", "500", "--resume")
    Simulation(load_deck(deck)).run(tmp_path / "full.nc")  # on the other core meanwhile
    stdout, stderr = proc.communicate(timeout=300)
    assert proc.returncode == 0, stderr
    with open_run(tmp_path / "full.nc") as a, open_run(out) as b:
        assert a.sizes == b.sizes
        assert _same_data(a, b) == []


def test_sigkill_leaves_flushed_frames_readable(tmp_path):
    deck = tmp_path / "frames.toml"
    text = _long_deck(tmp_path).read_text().replace(
        "frames = [2.12e-5, 7.93e-4]", "frames = [" + ", ".join(f"{k * 2e-4:.1e}" for k in range(1, 30)) + "]")
    deck.write_text(text)
    out = tmp_path / "killed.nc"
    proc = _emuscl("run", deck, "-o", out, "--quiet")
    start = time.time()
    frames = 0
    while time.time() - start < 120 and proc.poll() is None:
        frames = _rows_written(out, "time") if out.exists() else 0
        if frames >= 4:
            break
        time.sleep(0.1)
    assert frames >= 4
    proc.send_signal(signal.SIGKILL)
    proc.communicate()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a kill inside a write: the intact rows are shown
        ds = open_run(out)
    with ds:
        assert ds.sizes["time"] >= 4
        assert np.all(np.isfinite(ds.p[: ds.sizes["time"]].values))


# ---------------------------------------------------------------- numerical failure


def test_numerical_failure_reports_and_keeps_frames(tmp_path):
    """A state corrupted in the checkpoint (a non-finite cell pressure) must stop the
    resumed run with exit 3, a one-line message naming time, step, node and states,
    the frames kept, a failure group, and a replay deck for `emuscl riemann`."""
    from emuscl.output import RunWriter, read_group
    from emuscl.scheme.grid import C_P

    out = tmp_path / "fail.nc"
    Simulation(load_deck(FLAGSHIP)).run(out, checkpoint_every=CheckpointSchedule(steps=100),
                                        max_steps=100)
    ckpt = read_group(out, "checkpoint")
    ckpt["cell_f"][C_P, 120] = np.nan
    with RunWriter.reopen(out) as writer:
        writer.write_group("checkpoint", ckpt)
    proc = _emuscl("run", FLAGSHIP, "-o", out, "--quiet", "--resume")
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 3, stderr
    assert "Traceback" not in stderr
    first = stderr.strip().splitlines()[0]
    assert "t = " in first and "step 100" in first and "node 12" in first and "water" in first
    group = read_group(out, "failure")
    assert group is not None and "numerical failure" in group["message"]
    with open_run(out) as ds:
        assert ds.sizes["time"] >= 1 and np.all(np.isfinite(ds.p[0].values))
    replay = out.with_suffix(".failure.toml")
    assert replay.exists() and "emuscl riemann" in first
    proc = _emuscl("riemann", replay)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 2 and len(stderr.strip().splitlines()) == 1  # the nan state


# ---------------------------------------------------------------- fuzzing


PHASE_STATES = {
    "steel": lambda d: dict(rho=7800.0 * (1 + d.draw(st.floats(-2e-3, 2e-3))), u=d.draw(st.floats(-500, 500)),
                            p=None),
    "rock": lambda d: dict(rho=2300.0 * (1 + d.draw(st.floats(-2e-4, 2e-4))), u=d.draw(st.floats(-200, 200)),
                           p=None),
    "water": lambda d: dict(u=d.draw(st.floats(-300, 300)), p=d.draw(st.floats(1e3, 2e9))),
    "air": lambda d: dict(rho=d.draw(st.floats(1e-3, 50.0)), u=d.draw(st.floats(-2000, 2000)),
                          p=d.draw(st.floats(1e2, 1e9))),
}


@st.composite
def layer_stacks(draw):
    n_layers = draw(st.integers(1, 5))
    layers = []
    x = 0.0
    for _ in range(n_layers):
        name = draw(st.sampled_from(sorted(PHASE_STATES)))
        state = PHASE_STATES[name](type("D", (), {"draw": staticmethod(draw)}))
        if state.get("p", 0) is None:
            # a solid state inside the yield surface: p = w(V) + 4/3 tau, |tau| < Y/2
            material = mats.LIBRARY[name]
            params = mats.pack([material])
            from emuscl.eos import murnaghan_w

            tau = draw(st.floats(-0.4, 0.4)) * material.Y
            state["p"] = float(murnaghan_w(params, 0, 1.0 / state["rho"]) + 4.0 / 3.0 * tau)
        width = draw(st.floats(0.05, 1.0))
        cells = draw(st.integers(1, 12))
        body = ", ".join(f"{k} = {v!r}" for k, v in state.items())
        layers.append(f"[[layers]]\nmaterial = \"{name}\"\nx = [{x!r}, {x + width!r}]\n"
                      f"cells = {cells}\nstate = {{ {body} }}\n")
        x += width
    kinds = ["vacuum", "wall", "transmissive", "velocity", "pressure"]
    bounds = []
    for side in ("left", "right"):
        kind = draw(st.sampled_from(kinds))
        if kind == "velocity":
            bounds.append(f"{side} = {{ type = \"velocity\", value = {draw(st.floats(-300, 300))!r} }}")
        elif kind == "pressure":
            bounds.append(f"{side} = {{ type = \"pressure\", value = {draw(st.floats(1e4, 1e8))!r} }}")
        else:
            bounds.append(f"{side} = {{ type = \"{kind}\" }}")
    order = draw(st.sampled_from([1, 2]))
    return (f"title = \"fuzz\"\n[run]\nt_end = 1.0\norder = {order}\n[boundary]\n"
            + "\n".join(bounds) + "\n" + "\n".join(layers))


@settings(max_examples=FUZZ_EXAMPLES, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(layer_stacks())
def test_fuzzed_layer_stacks_succeed_or_fail_cleanly(text):
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            problem = parse_deck(text, "fuzz.toml", ROOT)
    except InputError as exc:
        assert "\n" not in str(exc) and "fuzz.toml" in str(exc)
        return
    sim = Simulation(problem, check_geometry=True)
    try:
        ds = sim.run(None, progress=False, max_steps=200)
    except NumericalFailure as exc:
        assert "t = " in str(exc) and ("node" in str(exc) or "cell" in str(exc))
        return
    last = ds.sizes["time"] - 1
    for name in ("rho", "u", "p", "x"):
        assert np.all(np.isfinite(ds[name][last].values)), name
    assert np.all(ds.rho[last].values > 0.0)


BAD_VALUES = st.one_of(st.text(max_size=5), st.integers(-5, 0), st.floats(allow_nan=True),
                       st.lists(st.integers(), max_size=2), st.booleans())


@settings(max_examples=FUZZ_EXAMPLES * 2, deadline=None)
@given(st.sampled_from(["run.t_end", "run.cfl", "run.order", "layers[0].cells",
                        "layers[0].state.rho", "layers[0].x", "layers[0].material",
                        "boundary.left.type", "run.frames", "layers[0].state"]),
       BAD_VALUES)
def test_fuzzed_bad_values_are_one_line_input_errors(path, value):
    base = textwrap.dedent("""
        title = "base"
        [run]
        t_end = 1e-3
        [[layers]]
        material = "air"
        x = [0.0, 1.0]
        cells = 4
        state = { rho = 1.0, u = 0.0, p = 1e5 }
    """)
    try:
        parse_deck(base, "bad.toml", ROOT, overrides={path: value})
    except InputError as exc:
        message = str(exc)
        assert "\n" not in message and message.startswith("bad.toml")
    # some values are valid (e.g. cfl = 0.5 as a float draw): then nothing to check


@pytest.mark.parametrize("text", [
    "title = 1\n[run]\nt_end = 1e-3\n",
    "[run]\nt_end = 'soon'\n",
    "[run\nt_end = 1\n",
    "[run]\nt_end = 1e-3\n[[layers]]\nmaterial = 'air'\ncells = 3\nstate = { rho = 1, u = 0, p = 1 }\n",
])
def test_malformed_decks_exit_2_with_one_line(tmp_path, text):
    deck = tmp_path / "bad.toml"
    deck.write_text(text)
    proc = _emuscl("deck", "--check", deck)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 2
    assert len(stderr.strip().splitlines()) == 1 and "bad.toml" in stderr


# ---------------------------------------------------------------- extreme Riemann states


def _extreme_state(draw, name):
    if name == "air":
        return 1.0 / draw(st.floats(1e-8, 1e3)), draw(st.floats(-5000, 5000)), draw(st.floats(1e-3, 1e12))
    if name == "water":
        params = mats.pack([mats.LIBRARY["water"]])
        from emuscl.eos import water_volume

        p = draw(st.floats(1.0, 1e10))
        return water_volume(params, 0, p), draw(st.floats(-5000, 5000)), p
    material = mats.LIBRARY[name]
    params = mats.pack([material])
    from emuscl.eos import murnaghan_w

    rho = material.rho_a * draw(st.floats(0.7, 2.0))
    tau = draw(st.floats(-0.5, 0.5)) * material.Y
    return 1.0 / rho, draw(st.floats(-5000, 5000)), float(murnaghan_w(params, 0, 1.0 / rho) + 4 / 3 * tau)


@settings(max_examples=FUZZ_EXAMPLES * 8, deadline=None)
@given(st.data())
def test_riemann_extremes_every_phase_pair(data):
    names = ["steel", "rock", "water", "air"]
    left = data.draw(st.sampled_from(names))
    right = data.draw(st.sampled_from(names))
    materials = [mats.LIBRARY[left], mats.LIBRARY[right]]
    params = mats.pack(materials)
    V_l, u_l, P_l = _extreme_state(data.draw, left)
    V_r, u_r, P_r = _extreme_state(data.draw, right)
    from emuscl.scheme.fracture import node_threshold

    p_v = node_threshold(params, 0, 1, False)
    from hypothesis import assume

    assume(P_l > p_v and P_r > p_v)  # states beyond the threshold are refused as input
    res = solve_node(params, 0, V_l, u_l, P_l, 0.0, 1, V_r, u_r, P_r, 0.0, p_v, math.nan)
    if res.status != OK:
        return  # a clear failure status, reported by the scheme as a numerical failure
    assert math.isfinite(res.p_star) and math.isfinite(res.u_star_left) and math.isfinite(res.u_star_right)
    if res.vacuum:
        assert res.p_star == 0.0 and res.u_star_right >= res.u_star_left
        return
    side_l = side_state(params, 0, V_l, P_l, 0.0)
    side_r = side_state(params, 1, V_r, P_r, 0.0)
    fl, _ = wave_curve(side_l, res.p_star)
    fr, _ = wave_curve(side_r, res.p_star)
    # velocity scale: the jumps, the wave curves and the Eulerian sound speeds C V
    scale = abs(u_l) + abs(u_r) + abs(fl) + abs(fr) + side_l[3] * V_l + side_r[3] * V_r
    assert abs(fl + fr + u_r - u_l) <= 1e-10 * scale
    assert res.p_star > p_v


# ---------------------------------------------------------------- the flagship, five times longer


def test_flagship_runs_to_10_ms_with_repeated_cavitation(tmp_path):
    problem = load_deck(FLAGSHIP, overrides={"run.t_end": 1.0e-2})
    sim = Simulation(problem, check_geometry=True)
    ds = sim.run(None, progress=False)
    assert sim.t == pytest.approx(1.0e-2, rel=1e-14)
    assert float(ds.mass[-1]) == float(ds.mass[0])
    from emuscl.scheme.grid import C_DM, C_V, N_XM, N_XP

    g = sim.grid
    widths = g.node_f[N_XM, 1:] - g.node_f[N_XP, :-1]
    assert np.all(widths > 0.0)
    np.testing.assert_allclose(widths, g.cell_f[C_V] * g.cell_f[C_DM], rtol=1e-8)
    layer = ds.layer.values
    node, kind = ds.event_node.values, ds.event_kind.values
    inner = (node > 0) & (node < len(layer))
    water = inner & (layer[np.clip(node - 1, 0, len(layer) - 1)] == 2) & (layer[np.clip(node, 0, len(layer) - 1)] == 2)
    opens = np.bincount(node[water & (kind == 1)], minlength=len(layer) + 1)
    closes = np.bincount(node[water & (kind == 0)], minlength=len(layer) + 1)
    assert closes.sum() > 0
    assert np.any(opens >= 2)  # some water node cavitates, closes and cavitates again
    assert sim.monitor[0] >= 0.0


def test_resume_from_a_checkpoint_of_another_grid_layout_is_an_input_error(tmp_path):
    """A checkpoint whose node arrays have another number of rows (an older emuscl) is
    refused with the file and the array named, and the run is not touched."""
    from emuscl.output import RunWriter, read_group

    problem = load_deck(FLAGSHIP)
    out = tmp_path / "old.nc"
    Simulation(problem).run(out, checkpoint_every=CheckpointSchedule(steps=5), max_steps=10)
    checkpoint = read_group(out, "checkpoint")
    checkpoint["node_f"] = np.vstack([checkpoint["node_f"], checkpoint["node_f"][:1]])
    writer = RunWriter.reopen(out)
    writer.write_group("checkpoint", checkpoint)
    writer.close()
    with open_run(out) as before:
        steps_before = before.sizes["t_step"]
    with pytest.raises(InputError, match=r"old\.nc: --resume: checkpoint\.node_f has shape"):
        Simulation(problem).run(out, resume=True)
    with open_run(out) as after:
        assert after.sizes["t_step"] == steps_before
