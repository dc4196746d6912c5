"""Parameter sweeps on Dask: same results as serial runs, failed cases, killed workers,
resumed sweeps, bad sweep files, metrics on synthetic histories.

One real ``distributed.LocalCluster`` (2 worker processes, 1 thread each) serves the
module. The problem is small: a 5 mm steel flyer at a few hundred m/s strikes a 12-15 mm
steel plate with a free surface (45 cells, about 540 steps, about 1 s a run); the plate
spalls about a flyer thickness below its free surface.
"""

from __future__ import annotations

import json
import math
import os
import signal

import numpy as np
import pytest
import xarray as xr

pytest.importorskip("distributed")

from emuscl import analysis, cli, plot, sweep as sw  # noqa: E402
from emuscl.deck import load_deck  # noqa: E402
from emuscl.errors import BAD_INPUT, InputError  # noqa: E402
from emuscl.simulation import Simulation  # noqa: E402
from conftest import flyer_plate_deck  # noqa: E402

DECK = flyer_plate_deck(title="steel flyer on a steel plate", t_end="1.2e-5", cfl="0.9",
                        flyer_cells=15, plate_cells=30, velocity="500.0",
                        plate_end="0.015", probe="free_surface")

METRIC_NAMES = ["spall_onset_time", "spall_depth", "max_scs", "peak_velocity",
                "free_surface_pullback", "spall_strength", "step_count", "run_time"]

GRID = f"""\
base = "plate.toml"
mode = "grid"
metrics = {json.dumps(METRIC_NAMES)}

[[parameters]]
name = "velocity"
path = "layers[0].state.u"
values = [300.0, 450.0, 600.0]

[[parameters]]
name = "thickness"
path = "layers[1].x[1]"
linspace = [0.012, 0.015, 2]
"""

# zip: six velocities, one of which (1e12 m/s) breaks the scheme within a few steps
FAILING = f"""\
base = "plate.toml"
mode = "zip"
metrics = {json.dumps(METRIC_NAMES)}

[[parameters]]
name = "velocity"
path = "layers[0].state.u"
values = [300.0, 400.0, 1.0e9, 500.0, 600.0, 700.0]
"""


@pytest.fixture(scope="module")
def decks(tmp_path_factory):
    root = tmp_path_factory.mktemp("sweep")
    (root / "plate.toml").write_text(DECK)
    (root / "grid.toml").write_text(GRID)
    (root / "failing.toml").write_text(FAILING)
    return root


@pytest.fixture(scope="module")
def client(decks):
    # warm the on-disk Numba cache in this process first: the workers then only load it
    Simulation(load_deck(decks / "plate.toml")).run(None, progress=False)
    with sw.local_client(2) as c:
        c.wait_for_workers(2, timeout=60)
        yield c


@pytest.fixture(scope="module")
def reference(decks, client, tmp_path_factory):
    """The uninterrupted grid sweep."""
    out = tmp_path_factory.mktemp("reference")
    return sw.run_sweep(decks / "grid.toml", out, client=client, progress=False)


def _without_run_time(ds):
    return ds.drop_vars("run_time")


def _metric_equal(a, b):
    return (a == b) or (math.isnan(a) and math.isnan(b))


# --------------------------------------------------------------------------------------
# on the cluster
# --------------------------------------------------------------------------------------


def test_grid_sweep_equals_serial_runs(decks, reference):
    ds = reference
    assert ds.sizes == {"velocity": 3, "thickness": 2}
    np.testing.assert_array_equal(ds["velocity"].values, [300.0, 450.0, 600.0])
    np.testing.assert_allclose(ds["thickness"].values, [0.012, 0.015])
    assert ds["thickness"].attrs["path"] == "layers[1].x[1]"
    assert (ds["status"].values == "ok").all()
    assert ds.attrs["sweep"] == GRID and ds.attrs["deck"] == DECK
    problem_names = sw.load_sweep(decks / "grid.toml").metric_names
    assert "spall_strength:free_surface" in problem_names
    for velocity in ds["velocity"].values:
        for thickness in ds["thickness"].values:
            overrides = {"layers[0].state.u": float(velocity), "layers[1].x[1]": float(thickness)}
            problem = load_deck(decks / "plate.toml", overrides)
            run = Simulation(problem).run(None, progress=False)
            serial = analysis.compute_metrics(run, problem, problem_names)
            case = ds.sel(velocity=velocity, thickness=thickness)
            for name in problem_names:
                if name == "run_time":
                    continue
                variable = name.replace(":", "_")
                assert _metric_equal(float(case[variable]), serial[name]), (name, velocity)
    # physics: the plate spalls (at the faster impacts) about a flyer thickness (5 mm) deep
    depth = ds["spall_depth"].sel(velocity=600.0).values
    assert np.all((depth > 0.004) & (depth < 0.0065)), depth
    assert np.all(ds["run_time"].values > 0)


def test_sweep_file_on_disk_and_plots(decks, reference, tmp_path):
    files = plot.plot_sweep(reference, tmp_path / "plots")
    assert {f.name for f in files} >= {"sweep_spall_depth.png",
                                      "sweep_peak_velocity_free_surface.png"}
    assert all(f.stat().st_size > 1000 for f in files)
    # a bare result (no attributes, written by something else) plots too
    bare = xr.Dataset({"status": ("case", np.array(["ok", "failed", "ok"])),
                       "max_scs": ("case", np.array([1e-3, np.nan, 2e-3]))})
    assert [f.name for f in plot.plot_sweep(bare, tmp_path / "bare")] == ["sweep_max_scs.png"]


def test_failing_case_is_recorded_and_the_others_finish(decks, client, tmp_path):
    keep = tmp_path / "runs"
    ds = sw.run_sweep(decks / "failing.toml", tmp_path / "out", client=client,
                      keep_runs=keep, progress=False)
    assert ds.sizes == {"case": 6}
    status = list(ds["status"].values)
    assert status == ["ok", "ok", "failed", "ok", "ok", "ok"]
    assert ds["error"].values[2].startswith("NumericalFailure: ")
    assert "\n" not in ds["error"].values[2]
    assert all(e == "" for i, e in enumerate(ds["error"].values) if i != 2)
    assert np.isnan(ds["max_scs"].values[2]) and np.isfinite(ds["max_scs"].values[[0, 1]]).all()
    np.testing.assert_array_equal(ds["velocity"].values[:2], [300.0, 400.0])
    on_disk = sw.open_sweep(tmp_path / "out" / "sweep.nc")
    xr.testing.assert_identical(on_disk, ds)
    # the kept runs: one file per case, the failed one with the frames before the failure
    kept = sorted(keep.glob("case_*.nc"))
    assert [k.name for k in kept] == [f"case_{i:04d}.nc" for i in range(6)]
    with xr.open_dataset(kept[2], engine="h5netcdf") as failed:
        assert failed.sizes["time"] >= 1


def test_killed_worker_does_not_stop_the_sweep(decks, client, reference, tmp_path):
    killed = []

    def kill_one(case, result):
        if killed:
            return
        pids = client.run(os.getpid)
        busy = [address for address, keys in client.processing().items() if keys]
        assert busy, "no case in flight"
        pid = pids[busy[0]]
        os.kill(pid, signal.SIGKILL)
        killed.append(pid)

    ds = sw.run_sweep(decks / "grid.toml", tmp_path / "out", client=client,
                      progress=False, on_result=kill_one)
    assert killed
    with pytest.raises(ProcessLookupError):
        os.kill(killed[0], 0)
    assert (ds["status"].values == "ok").all()
    xr.testing.assert_identical(_without_run_time(ds), _without_run_time(reference))
    client.wait_for_workers(2, timeout=60)


def test_interrupted_sweep_resumes_to_the_same_result(decks, client, reference, tmp_path):
    out = tmp_path / "out"
    seen = []

    def interrupt_after_two(case, result):
        seen.append(case.index)
        if len(seen) == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        sw.run_sweep(decks / "grid.toml", out, client=client, progress=False,
                     on_result=interrupt_after_two)
    partial = sw.open_sweep(out / "sweep.nc")
    status = partial["status"].values.ravel()
    assert (status == "ok").sum() == 2 and (status == "skipped").sum() == 4
    assert np.isnan(partial["max_scs"].values.ravel()[status == "skipped"]).all()
    lines = (out / "manifest.jsonl").read_text().splitlines()
    assert len(lines) == 2
    # a client killed while writing leaves half a line: it is dropped
    with open(out / "manifest.jsonl", "a") as fh:
        fh.write('{"key": "half a li')

    rerun = []
    ds = sw.run_sweep(decks / "grid.toml", out, client=client, progress=False,
                      on_result=lambda case, result: rerun.append(case.index))
    assert sorted(rerun) == sorted(set(range(6)) - set(seen))
    xr.testing.assert_identical(_without_run_time(ds), _without_run_time(reference))
    assert len((out / "manifest.jsonl").read_text().splitlines()) == 6

    # once complete, nothing runs again and the file is the same (run_time included)
    again = sw.run_sweep(decks / "grid.toml", out, client=None, progress=False,
                         on_result=lambda case, result: pytest.fail("ran again"))
    xr.testing.assert_identical(again, ds)


def test_an_interrupt_just_after_a_manifest_line_keeps_the_case_in_sweep_nc(
        decks, client, tmp_path, monkeypatch):
    # the signal lands after the case's line is on disk and before the sweep records it
    out = tmp_path / "out"
    append = sw.Manifest.append

    def append_then_interrupt(self, record):
        append(self, record)
        raise KeyboardInterrupt

    monkeypatch.setattr(sw.Manifest, "append", append_then_interrupt)
    with pytest.raises(KeyboardInterrupt):
        sw.run_sweep(decks / "grid.toml", out, client=client, progress=False)
    lines = [json.loads(line) for line in (out / "manifest.jsonl").read_text().splitlines()]
    status = sw.open_sweep(out / "sweep.nc")["status"].values.ravel()
    assert len(lines) == 1 and lines[0]["status"] == "ok"
    assert list(np.flatnonzero(status == "ok")) == [lines[0]["index"]]
    assert (status == "skipped").sum() == 5


def test_cli_with_a_scheduler_address(decks, client, tmp_path, capsys):
    (tmp_path / "plate.toml").write_text(DECK)
    (tmp_path / "two.toml").write_text(GRID.replace("values = [300.0, 450.0, 600.0]",
                                                    "values = [450.0]"))
    code = cli.main(["sweep", str(tmp_path / "two.toml"), "--scheduler",
                     client.cluster.scheduler_address, "-o", str(tmp_path / "out")])
    assert code == 0
    out = capsys.readouterr().out
    assert "2 cases (2 ok, 0 failed, 0 skipped)" in out
    ds = sw.open_sweep(tmp_path / "out" / "sweep.nc")
    assert ds.sizes == {"velocity": 1, "thickness": 2}


# --------------------------------------------------------------------------------------
# in-process
# --------------------------------------------------------------------------------------


def test_embedded_cluster_housekeeping_runs_less_often(client):
    """The embedded cluster's periodic work (executor.EMBEDDED_CLUSTER_CONFIG): no
    statistical profiler in the workers, the event-loop tick every second, the system
    monitor every 5 s, in the workers and in the scheduler; the memory monitors every
    0.5 s; no active memory manager; the cluster's metadata synced every 10 s."""
    def callbacks(server):
        pcs = server.periodic_callbacks
        return pcs["tick"].callback_time, pcs["monitor"].callback_time, "profile" in pcs

    workers = client.run(lambda dask_worker: callbacks(dask_worker))
    assert len(workers) == 2
    assert set(workers.values()) == {(1000, 5000, False)}
    memory = client.run(lambda dask_worker: dask_worker.periodic_callbacks[
        "memory_monitor"].callback_time)
    assert set(memory.values()) == {500}
    assert client.run_on_scheduler(lambda dask_scheduler: callbacks(dask_scheduler)) == (
        1000, 5000, False)
    # no active memory manager; the cluster object's metadata on the scheduler every 10 s
    assert not any(name.startswith("amm") for name in client.run_on_scheduler(
        lambda dask_scheduler: list(dask_scheduler.periodic_callbacks)))
    assert client.cluster._sync_interval == 10


class _RecordingClient:
    """A client that records how tasks are submitted and passes everything on."""

    def __init__(self, client):
        self._client = client
        self.calls = []

    def map(self, func, *iterables, **kwargs):
        self.calls.append(("map", func.__name__, len(iterables[0])))
        return self._client.map(func, *iterables, **kwargs)

    def submit(self, func, *args, **kwargs):
        self.calls.append(("submit", func.__name__, 1))
        return self._client.submit(func, *args, **kwargs)

    def __getattr__(self, name):
        return getattr(self._client, name)


def test_cases_go_in_one_map_and_come_back_as_one_bytes_object(decks, client, reference,
                                                                tmp_path):
    """run_sweep sends every case in one Client.map (one message to the scheduler) of
    run_case_packed, whose result is one bytes object (one frame for Dask, not a dict
    sent item by item) holding run_case's dict; the result equals the reference sweep's."""
    recording = _RecordingClient(client)
    seen = []
    ds = sw.run_sweep(decks / "grid.toml", tmp_path, client=recording, progress=False,
                      on_result=lambda case, result: seen.append((case.index, result)))
    assert recording.calls == [("map", "run_case_packed", 6)]
    assert sorted(index for index, _ in seen) == list(range(6))
    assert all(isinstance(result, dict) and result["status"] == "ok" for _, result in seen)
    xr.testing.assert_identical(_without_run_time(ds), _without_run_time(reference))
    spec = sw.load_sweep(decks / "grid.toml")
    packed = sw.task.run_case_packed(spec.deck_text, spec.files, spec.cases[0].overrides,
                                     ["step_count"], source=spec.deck_source)
    assert isinstance(packed, bytes)
    unpacked = sw.task.unpack_result(packed)
    assert unpacked["status"] == "ok"
    assert unpacked["metrics"]["step_count"] == float(
        reference["step_count"].values.ravel()[0])


def test_results_are_fetched_in_the_event_loop_not_in_the_sweeps_thread(
        decks, client, reference, tmp_path, monkeypatch):
    """run_sweep takes each finished case from a queue that Dask's threads fill (the
    client's event loop, or its callback thread for a pushed result:
    executor._fetch_as_completed): its own thread makes no Future.result call (a round
    trip to the event loop per case); the result equals the reference sweep's."""
    import threading

    from distributed import Future

    sweep_thread = threading.get_ident()
    calls = []
    result = Future.result

    def recording_result(self, *args, **kwargs):
        if threading.get_ident() == sweep_thread:
            calls.append(self.key)
        return result(self, *args, **kwargs)

    monkeypatch.setattr(Future, "result", recording_result)
    ds = sw.run_sweep(decks / "grid.toml", tmp_path, client=client, progress=False)
    assert calls == []
    xr.testing.assert_identical(_without_run_time(ds), _without_run_time(reference))


def test_results_come_with_the_tasks_completion_kept_run_files_are_fetched(
        decks, client, reference, tmp_path):
    """A case's result is pushed by its task as an event (run_case_packed's push_topic),
    so run_sweep fetches none (no Client.gather: a request to the scheduler and from it
    to the worker per case); with --keep-runs each result, with its run file, is fetched.
    Both sweeps equal the reference one."""
    recording = _RecordingClient(client)
    gathered = []

    def gather(futures, *args, **kwargs):
        gathered.append(futures.key)
        return client.gather(futures, *args, **kwargs)

    recording.gather = gather
    ds = sw.run_sweep(decks / "grid.toml", tmp_path / "plain", client=recording,
                      progress=False)
    assert gathered == []
    xr.testing.assert_identical(_without_run_time(ds), _without_run_time(reference))
    ds = sw.run_sweep(decks / "grid.toml", tmp_path / "kept", client=recording,
                      keep_runs=tmp_path / "runs", progress=False)
    assert len(gathered) == 6 and len(list((tmp_path / "runs").iterdir())) == 6
    xr.testing.assert_identical(_without_run_time(ds), _without_run_time(reference))


class _LosingClient(_RecordingClient):
    """A client whose fetch of the first finished case fails as a lost connection would;
    it takes no pushed results (every result is fetched)."""

    lost = None

    def subscribe_topic(self, topic, handler):
        pass

    def gather(self, futures, *args, **kwargs):
        if self.lost is None:
            self.lost = futures.key

            async def lost():
                raise OSError("the connection to the worker was lost")

            return lost()
        return self._client.gather(futures, *args, **kwargs)


def test_a_result_that_cannot_be_fetched_fails_its_case_and_the_sweep_goes_on(
        decks, client, tmp_path):
    """An error fetching a case's result (raised in the event loop) reaches the sweep as
    that case's failure, transient (a re-run tries it again); the other cases finish."""
    losing = _LosingClient(client)
    ds = sw.run_sweep(decks / "grid.toml", tmp_path, client=losing, progress=False)
    status = ds["status"].values.ravel()
    assert (status == "ok").sum() == 5 and (status == "failed").sum() == 1
    error = ds["error"].values.ravel()[status == "failed"][0]
    assert error == "OSError: the connection to the worker was lost"
    lines = [json.loads(line) for line in (tmp_path / "manifest.jsonl").read_text().splitlines()]
    assert [line["transient"] for line in lines if line["status"] == "failed"] == [True]


def test_run_case_rewrites_only_the_run_file_it_returns(decks, monkeypatch):
    """Without keep_run the case's run file is read once and dropped, without the
    canonical rewrite; with keep_run the returned file is canonical, as before."""
    import emuscl.output.writer as writer

    rewritten = []
    real = writer.canonical_rewrite
    monkeypatch.setattr(writer, "canonical_rewrite",
                        lambda path, **kw: (rewritten.append(path), real(path, **kw)))
    deck = (decks / "plate.toml").read_text().replace("t_end = 1.2e-5", "t_end = 2e-6")
    names = ["peak_velocity:free_surface", "step_count"]
    plain = sw.run_case(deck, decks, {}, names)
    assert plain["status"] == "ok", plain["error"]
    assert rewritten == [] and plain["run_file"] is None
    assert plain["task_cpu"] > 0.0 and plain["task_time"] > 0.0
    kept = sw.run_case(deck, decks, {}, names, keep_run=True)
    assert len(rewritten) == 1 and kept["run_file"][:4] == b"\x89HDF"
    assert kept["metrics"] == plain["metrics"]


def test_a_failed_case_leaves_no_temporary_file(decks, tmp_path, monkeypatch):
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    deck = (decks / "plate.toml").read_text()
    result = sw.run_case(deck, decks, {"layers[0].state.u": 1.0e9}, ["step_count"])
    assert result["status"] == "failed" and "NumericalFailure" in result["error"]
    assert list(tmp_path.iterdir()) == []


def test_run_case_sends_tables_by_content(tmp_path):
    """A deck naming a CSV table runs the same from the file contents as from the disk."""
    (tmp_path / "deck").mkdir()
    (tmp_path / "tables").mkdir()
    (tmp_path / "tables" / "drive.csv").write_text("t,value\n0,0\n2e-6,2e9\n4e-6,0\n")
    deck = DECK.replace('left = { type = "vacuum" }',
                        'left = { type = "pressure", table = "../tables/drive.csv" }')
    deck = deck.replace('u = 500.0', 'u = 0.0').replace("t_end = 1.2e-5", "t_end = 4e-6")
    (tmp_path / "deck" / "plate.toml").write_text(deck)
    (tmp_path / "deck" / "s.toml").write_text(
        'base = "plate.toml"\nmetrics = ["peak_velocity", "step_count"]\n'
        '[[parameters]]\nname = "cfl"\npath = "run.cfl"\nvalues = [0.9]\n')
    sweep = sw.load_sweep(tmp_path / "deck" / "s.toml")
    assert list(sweep.files) == ["../tables/drive.csv"]
    names = sweep.metric_names
    by_content = sw.run_case(sweep.deck_text, sweep.files, sweep.cases[0].overrides, names)
    by_path = sw.run_case(sweep.deck_text, tmp_path / "deck", sweep.cases[0].overrides, names)
    assert by_content["status"] == "ok", by_content["error"]
    assert by_content["metrics"] == by_path["metrics"]
    assert by_content["metrics"]["peak_velocity:free_surface"] > 0.0  # the drive arrived


def _write(tmp_path, text):
    (tmp_path / "plate.toml").write_text(DECK)
    path = tmp_path / "bad.toml"
    path.write_text(text)
    return path


BASE = 'base = "plate.toml"\n'
PARAM = '[[parameters]]\nname = "v"\npath = "layers[0].state.u"\nvalues = [100.0, 200.0]\n'

BAD_SWEEPS = {
    "unknown metric": (BASE + 'metrics = ["spall_onset"]\n' + PARAM,
                       "metrics[0]: unknown metric 'spall_onset'; did you mean 'spall_onset_time'"),
    "bad path": (BASE + 'metrics = ["max_scs"]\n' + PARAM.replace("layers[0].state.u",
                                                                  "layers[0].stat.u"),
                 ("parameters[0].path: ", "plate.toml: override 'layers[0].stat.u': "
                  "'layers[0]' has no key 'stat'; did you mean 'state'")),
    "bad index": (BASE + 'metrics = ["max_scs"]\n' + PARAM.replace("layers[0]", "layers[7]"),
                  "no layers[7] in the deck"),
    "bad mode": (BASE + 'mode = "product"\nmetrics = ["max_scs"]\n' + PARAM,
                 "mode: must be 'grid' or 'zip' (got 'product')"),
    "bad value": (BASE + 'metrics = ["max_scs"]\n' + PARAM.replace(
        'path = "layers[0].state.u"\nvalues = [100.0, 200.0]',
        'path = "layers[1].x[1]"\nvalues = [0.01, -0.01]'),
        "case 1 (v=-0.01): "),
    "unknown probe": (BASE + 'metrics = ["peak_pressure:top"]\n' + PARAM,
                      "the deck has no probe 'top'"),
    "probe on a metric without one": (BASE + 'metrics = ["max_scs:free_surface"]\n' + PARAM,
                                      "'max_scs' takes no probe"),
    "zip lengths": (BASE + 'mode = "zip"\nmetrics = ["max_scs"]\n' + PARAM + PARAM.replace(
        '"v"', '"w"').replace("layers[0].state.u", "run.cfl").replace(
        "[100.0, 200.0]", "[0.5]"), "zip mode needs the same number of values"),
    "unknown key": (BASE + 'metric = ["max_scs"]\n' + PARAM,
                    "unknown key 'metric' at the top level; did you mean 'metrics'"),
    "no values": (BASE + 'metrics = ["max_scs"]\n[[parameters]]\nname = "v"\npath = "run.cfl"\n',
                  "give exactly one of values, linspace"),
    "bad linspace": (BASE + 'metrics = ["max_scs"]\n[[parameters]]\nname = "v"\n'
                     'path = "run.cfl"\nlinspace = [0.1, 0.9]\n', "linspace: must be [a, b, n]"),
    "bad refine": (BASE + 'metrics = ["max_scs"]\n[[parameters]]\nname = "k"\n'
                   'path = "refine"\nvalues = [1, 1.5]\n', "refine values must be integers"),
    "missing base": ('base = "nowhere.toml"\nmetrics = ["max_scs"]\n' + PARAM,
                     "base: no such file 'nowhere.toml'"),
    "reserved name": (BASE + 'metrics = ["max_scs"]\n' + PARAM.replace('"v"', '"status"'),
                      "'status' is reserved"),
}


@pytest.mark.parametrize("name", sorted(BAD_SWEEPS))
def test_bad_sweep_file_is_one_line_input_error(name, tmp_path):
    text, expected = BAD_SWEEPS[name]
    path = _write(tmp_path, text)
    with pytest.raises(InputError) as info:
        sw.load_sweep(path)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(str(path)), message
    for part in (expected,) if isinstance(expected, str) else expected:
        assert part in message, message


def test_cli_bad_sweep_file_exits_2(tmp_path, capsys):
    path = _write(tmp_path, BAD_SWEEPS["unknown metric"][0])
    assert cli.main(["sweep", str(path), "-o", str(tmp_path / "out")]) == BAD_INPUT
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "unknown metric" in err[0]
    assert not (tmp_path / "out").exists()


def test_values_spacing_and_case_order(tmp_path):
    path = _write(tmp_path, BASE + 'metrics = ["max_scs"]\n'
                  '[[parameters]]\nname = "k"\npath = "refine"\nlinspace = [1, 3, 3]\n'
                  '[[parameters]]\nname = "cfl"\npath = "run.cfl"\nlogspace = [0.1, 1.0, 3]\n')
    sweep = sw.load_sweep(path)
    assert sweep.parameters[0].values == (1, 2, 3)
    np.testing.assert_allclose(sweep.parameters[1].values, [0.1, 10 ** -0.5, 1.0])
    assert sweep.shape == (3, 3)
    assert [c.position for c in sweep.cases[:4]] == [(0, 0), (0, 1), (0, 2), (1, 0)]
    assert sweep.cases[4].overrides == {"refine": 2, "run.cfl": sweep.parameters[1].values[1]}
    assert len({c.key for c in sweep.cases}) == 9


def test_zip_may_move_an_interface_that_each_change_alone_would_break(tmp_path):
    path = _write(tmp_path, BASE + 'mode = "zip"\nmetrics = ["max_scs"]\n'
                  '[[parameters]]\nname = "flyer_end"\npath = "layers[0].x[1]"\n'
                  'values = [0.001, 0.002]\n'
                  '[[parameters]]\nname = "plate_start"\npath = "layers[1].x[0]"\n'
                  'values = [0.001, 0.002]\n')
    sweep = sw.load_sweep(path)
    assert sweep.shape == (2,)
    bad = _write(tmp_path, path.read_text().replace("values = [0.001, 0.002]\n", "values = "
                                                    "[0.001, 0.003]\n", 1))
    with pytest.raises(InputError, match=r"case 1 \(flyer_end=0.003, plate_start=0.002\): "
                       r".*layers\[1\] starts at x = 0.002 m"):
        sw.load_sweep(bad)


# --------------------------------------------------------------------------------------
# metrics on synthetic data
# --------------------------------------------------------------------------------------


def test_velocity_pullback_of_a_synthetic_history():
    t = np.linspace(0.0, 10.0, 1001)
    rise = 400.0 / (1.0 + np.exp(-(t - 2.0) * 8.0))
    dip = 250.0 * np.exp(-((t - 5.0) / 0.6) ** 2)
    u = rise - dip + 3.0 * np.sin(40.0 * t) * (t > 2.5)  # wiggles below the tolerance
    assert analysis.velocity_pullback(u) == pytest.approx(u[(t > 2.5) & (t < 3.5)].max()
                                                          - u[(t > 4) & (t < 6)].min(), rel=1e-9)
    assert analysis.velocity_pullback(-u) == analysis.velocity_pullback(u)  # a surface moving left
    assert math.isnan(analysis.velocity_pullback(rise))  # no pull-back at all
    assert math.isnan(analysis.velocity_pullback(np.zeros(50)))


def _events_ds(phase, layer, events):
    t, node, kind = (np.array(c) for c in zip(*events)) if events else ([], [], [])
    return xr.Dataset({
        "phase": ("cell", np.array(phase, dtype=np.int8)),
        "layer": ("cell", np.array(layer, dtype=np.int32)),
        "event_t": ("event", np.array(t, dtype=float)),
        "event_node": ("event", np.array(node, dtype=np.int32)),
        "event_kind": ("event", np.array(kind, dtype=np.int8)),
    })


def test_first_openings_tell_spall_from_cavitation_and_interfaces():
    # cells: solid solid | solid | water water water ; nodes 0..6
    phase = [1, 1, 1, 2, 2, 2]
    layer = [0, 0, 1, 2, 2, 2]
    events = [(1.0, 2, 1),   # between layers 0 and 1: an interface, not spall
              (1.5, 3, 1),   # solid | water interface
              (2.0, 5, 0),   # a closing
              (2.5, 1, 1),   # inside layer 0: spall
              (3.0, 4, 1),   # inside the water: cavitation
              (3.5, 1, 1)]
    ds = _events_ds(phase, layer, events)
    assert analysis.compute_metrics(ds, None, ["spall_onset_time", "first_cavitation_time"]) == {
        "spall_onset_time": 2.5, "first_cavitation_time": 3.0}
    none = _events_ds(phase, layer, events[:3])
    values = analysis.compute_metrics(none, None, ["spall_onset_time", "first_cavitation_time"])
    assert all(math.isnan(v) for v in values.values())


def test_manifest_key_depends_on_what_the_result_depends_on():
    base = sw.case_key("deck", {}, {"a": 1.0}, ["max_scs"])
    assert base == sw.case_key("deck", {}, {"a": 1.0}, ["max_scs"])
    assert base != sw.case_key("deck2", {}, {"a": 1.0}, ["max_scs"])
    assert base != sw.case_key("deck", {"t.csv": "00"}, {"a": 1.0}, ["max_scs"])
    assert base != sw.case_key("deck", {}, {"a": 1.0000001}, ["max_scs"])
    assert base != sw.case_key("deck", {}, {"a": 1.0}, ["max_scs", "run_time"])
