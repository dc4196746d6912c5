"""Plots that tell the truth (issue 21): the x-t diagram from the run's x-t record, the
profile selection and names, probe panels and their axes, merged zone bars, the mass
coordinate's label, the options of ``emuscl plot`` and the warning of ``riemann --plot``.
The figures are checked as objects (axes, labels, artists, limits, legends), not pixels."""

from __future__ import annotations

import argparse
from pathlib import Path

import h5py
import numpy as np
import pytest
import xarray as xr

from emuscl import plot, xt_record
from emuscl.cli import main as cli_main
from emuscl.cli import plot as plot_command
from emuscl.deck import load_deck
from emuscl.errors import InputError
from emuscl.output import open_run, read_group
from emuscl.plot.style import robust_limits
from emuscl.plot.runs import parse_profiles, profile_name, select_frames
from emuscl.plot.style import _pyplot
from emuscl.plot.xt import xt_record as read_record
from emuscl.plot.zones import merge_intervals
from emuscl.simulation import Simulation

SOD = """\
title = "Sod"
[run]
t_end = 0.2
cfl = 0.9
frames = [0.02, 0.04, 0.06, 0.08, 0.1, 0.12, 0.14, 0.16, 0.18]
[boundary]
left = { type = "wall" }
right = { type = "wall" }
[[layers]]
material = "air"
x = [0.0, 0.5]
cells = 30
state = { rho = 1.0, u = 0.0, p = 1.0 }
[[layers]]
material = "air"
x = [0.5, 1.0]
cells = 30
state = { rho = 0.125, u = 0.0, p = 0.1 }
[[probes]]
name = "mid"
at = { layer = 0, side = "right" }
[[probes]]
name = "wall"
at = { layer = 1, side = "right" }
"""

RIEMANN = Path(__file__).resolve().parents[1] / "examples" / "riemann_I.toml"


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    _pyplot().close("all")


@pytest.fixture(scope="module")
def sod_run(tmp_path_factory):
    path = tmp_path_factory.mktemp("truth") / "sod.nc"
    deck = path.parent / "sod.toml"
    deck.write_text(SOD)
    Simulation(load_deck(deck)).run(path, progress=False).close()
    return path


@pytest.fixture()
def sod_ds(sod_run):
    ds = open_run(sod_run)
    yield ds
    ds.close()


def _xt_title(fig) -> str:
    """The suptitle with its line breaks (wrapped to the figure's width) as spaces."""
    return " ".join(fig._suptitle.get_text().split())


# --------------------------------------------------------------------------- the x-t record


def test_the_run_file_holds_the_record_on_its_own_dimension(sod_run):
    group = read_group(sod_run, xt_record.RECORD_GROUP)
    with open_run(sod_run) as ds:
        steps, frames = ds.sizes["t_step"], ds.sizes["time"]
    assert group is not None and group["records"] == group["step"].size
    assert group["step"][0] == 0 and group["step"][-1] == steps  # first and last state
    assert np.all(np.diff(group["step"]) > 0) and group["step"].size > frames
    assert np.all(group["step"][:-1] % group["every"] == 0)
    assert group["x_minus"].shape == (group["step"].size, 61)
    assert group["p"].shape == (group["step"].size, 60)
    with xr.open_dataset(sod_run, group="xt_record", engine="h5netcdf") as g:
        assert g["p"].dims == ("xt_record", "cell") and g["x_minus"].dims == ("xt_record", "node")
        assert g["p"].attrs["units"] == "Pa"


def test_xt_diagram_is_drawn_from_the_record(sod_ds):
    record = read_record(sod_ds)
    fig = plot.xt_diagram(sod_ds)
    mesh = fig.axes[0].collections[0]
    rows = mesh.get_array().shape[0]
    assert rows == record["step"].size  # one band per record, not per frame
    assert f"sampled every {record['every']} steps, {record['step'].size} records" \
        in _xt_title(fig)
    frames_fig = plot.xt_diagram(sod_ds, use_record=False)
    assert frames_fig.axes[0].collections[0].get_array().shape[0] == sod_ds.sizes["time"]
    assert "from 11 frames" in _xt_title(frames_fig)


def test_a_short_spike_does_not_make_the_x_t_diagram_one_colour(sod_ds):
    """The colour range clips a spike (the flagship's first 60 GPa) to the central 96 % of
    the samples, and the title says so; Sod's own range is not clipped."""
    record = dict(read_record(sod_ds))
    fig = plot.xt_diagram(sod_ds, record=record)
    assert "clipped" not in _xt_title(fig)
    full = fig.axes[0].collections[0].get_clim()
    spiked = np.array(record["p"], dtype=float)
    spiked[:1] = 1.0e3 * np.nanmax(spiked)  # the first record (of 73), every cell
    record["p"] = spiked
    fig = plot.xt_diagram(sod_ds, record=record)
    lo, hi = fig.axes[0].collections[0].get_clim()
    assert "colours clipped, extreme" in _xt_title(fig)
    assert hi < 2.0 * full[1]  # the spike does not set the scale
    fig = plot.xt_diagram(sod_ds, record=record, clim=(0.0, 1.0e3 * full[1]))
    assert "clipped" not in _xt_title(fig)


def test_an_old_file_without_the_record_plots_from_the_frames(sod_run, tmp_path):
    old = tmp_path / "old.nc"
    old.write_bytes(sod_run.read_bytes())
    with h5py.File(old, "r+") as h5:
        del h5["xt_record"]
    with open_run(old) as ds:
        assert read_record(ds) is None
        fig = plot.xt_diagram(ds)
        assert "from 11 frames" in _xt_title(fig)


def test_a_density_diagram_comes_from_the_frames(sod_ds):
    assert "from 11 frames" in _xt_title(plot.xt_diagram(sod_ds, "rho"))


def test_the_record_changes_no_result_of_the_run(sod_run, tmp_path, monkeypatch):
    monkeypatch.setattr(xt_record, "MIN_RECORDS", 10 ** 9)  # no record at all
    bare = tmp_path / "bare.nc"
    Simulation(load_deck(sod_run.parent / "sod.toml")).run(bare, progress=False).close()
    assert read_group(bare, xt_record.RECORD_GROUP) is None
    with open_run(bare) as a, open_run(sod_run) as b:
        assert set(a.variables) == set(b.variables)
        for name in a.variables:
            assert np.array_equal(a[name].values, b[name].values, equal_nan=True), name


def test_a_resumed_run_has_the_record_of_an_uninterrupted_one(sod_run, tmp_path):
    from emuscl.simulation import CheckpointSchedule

    problem = load_deck(sod_run.parent / "sod.toml")
    full = read_group(sod_run, xt_record.RECORD_GROUP)
    part = tmp_path / "part.nc"
    schedule = CheckpointSchedule(steps=7)
    Simulation(problem).run(part, progress=False, checkpoint_every=schedule, max_steps=31).close()
    assert read_group(part, xt_record.RECORD_GROUP)["step"][-1] == 31  # past the checkpoint
    Simulation(problem).run(part, progress=False, checkpoint_every=schedule,
                            resume=True).close()
    resumed = read_group(part, xt_record.RECORD_GROUP)
    for name in xt_record.RECORD_VARIABLES:
        np.testing.assert_array_equal(resumed[name], full[name], err_msg=name)


def test_a_run_in_memory_carries_its_record(sod_run):
    ds = Simulation(load_deck(sod_run.parent / "sod.toml")).run(progress=False)
    assert "xt_p" in ds and ds.sizes["xt_record"] > ds.sizes["time"]
    assert "records" in _xt_title(plot.xt_diagram(ds))


def test_the_recorder_thins_to_stay_bounded_and_evenly_spaced(monkeypatch):
    monkeypatch.setattr(xt_record, "MAX_RECORDS", 16)
    rec = xt_record.XtRecorder(n_cells=3, expected_steps=10)
    assert rec.capacity == 16 and rec.every == 2
    cells = dict(p=np.zeros(3), u=np.zeros(3))
    nodes = dict(x_minus=np.zeros(4), x_plus=np.zeros(4), vacuum=np.zeros(4, np.int8))
    for step in range(0, 301):
        if rec.due(step):
            rec.add(step, step * 1e-3, cells, nodes)
    rec.add(301, 0.301, cells, nodes, last=True)
    steps = rec.content()[0]["step"]
    assert steps.size <= 16 and steps[0] == 0 and steps[-1] == 301
    assert np.unique(np.diff(steps[:-1])).size == 1  # evenly spaced in steps
    assert np.all(steps[:-1] % rec.every == 0)


def test_an_endless_run_gets_a_record_with_a_storable_k():
    rec = xt_record.XtRecorder(n_cells=10, expected_steps=1e300)
    assert rec.every < 2 ** 62


def test_the_record_is_bounded_for_a_large_mesh():
    rec = xt_record.XtRecorder(n_cells=400_000, expected_steps=1e6)
    assert rec.capacity * 400_001 <= xt_record.MAX_NODE_RECORDS
    assert not xt_record.XtRecorder(n_cells=10_000_000, expected_steps=1e6).enabled


# --------------------------------------------------------------------------- profiles


def test_profile_selection():
    assert select_frames(None, 41) == [0, 8, 16, 24, 32, 40]
    assert select_frames("all", 3) == [0, 1, 2]
    assert select_frames("first,last", 41) == [0, 40]
    assert select_frames("every:10", 41) == [0, 10, 20, 30, 40]
    assert select_frames("every:10", 42) == [0, 10, 20, 30, 40, 41]
    assert select_frames("0,5,-1", 10) == [0, 5, 9]
    assert select_frames(None, 2) == [0, 1]
    for bad in ("every:0", "some", "first;last"):
        with pytest.raises(ValueError):
            parse_profiles(bad)
    with pytest.raises(ValueError, match="out of range"):
        select_frames("12", 10)
    assert profile_name(7, 41) == "profile_007" and profile_name(7, 2000) == "profile_0007"


def test_run_plots_writes_a_handful_of_profiles_named_in_time_order(sod_ds, tmp_path):
    files = plot.run_plots(sod_ds, None, tmp_path / "p")
    names = sorted(f.name for f in files if f.name.startswith("profile_"))
    assert names == [f"profile_{k:03d}.png" for k in (0, 2, 4, 6, 8, 10)]
    fig = plot.profiles(sod_ds, 2)
    assert "(frame 2)" in fig._suptitle.get_text() and "t = " in fig._suptitle.get_text()
    files = plot.run_plots(sod_ds, None, tmp_path / "q", profiles_spec="first,last")
    assert sorted(f.name for f in files if f.name.startswith("profile_")) == [
        "profile_000.png", "profile_010.png"]


def test_saving_skips_the_tight_second_pass_and_uses_a_lower_dpi():
    assert plot.STYLE["savefig.bbox"] == "standard" and plot.DPI <= 120


# --------------------------------------------------------------------------- probes


def _probe_ds(u, p, x):
    t = np.linspace(0.0, 1e-5, u.size)
    return xr.Dataset({"t_step": ("step", t), "probe_fs_u": ("step", u),
                       "probe_fs_p": ("step", p), "probe_fs_x": ("step", x)})


def test_a_free_surface_probe_loses_its_empty_pressure_panel():
    n = 200
    ds = _probe_ds(np.linspace(0, 300, n), np.zeros(n), np.linspace(0, 1e-3, n))
    fig = plot.probes(ds)
    assert [a.get_ylabel().split(" ")[0] for a in fig.axes] == ["u", "x"]
    assert "p identically zero" in fig._suptitle.get_text()


def test_an_initial_spike_does_not_flatten_the_probe_axis():
    n = 400
    u = 100.0 + 10.0 * np.sin(np.linspace(0, 20, n))
    u[:3] = 60_000.0  # a short spike
    ds = _probe_ds(u, u * 1e6, np.linspace(0, 1e-3, n))
    fig = plot.probes(ds, quantities=("u",))
    lo, hi = fig.axes[0].get_ylim()
    assert hi < 1000.0 and lo > 0.0  # the spike is clipped, the signal fills the axis
    assert any("clipped" in t.get_text() for t in fig.axes[0].texts)
    assert robust_limits(np.linspace(0.0, 1.0, 100)) is None  # nothing to clip
    fig = plot.probes(ds, quantities=("u",), ylim=(0.0, 70_000.0))
    assert fig.axes[0].get_ylim() == pytest.approx((0.0, 70_000.0))
    assert not fig.axes[0].texts


def test_probe_selection(sod_ds):
    fig = plot.probes(sod_ds, names=["wall"])
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert labels == ["wall"]
    with pytest.raises(ValueError, match="unknown probe"):
        plot.probes(sod_ds, names=["nowhere"])


# --------------------------------------------------------------------------- zones


def test_merge_intervals():
    bars = merge_intervals([(3, 0.0, 1.0), (3, 1.05, 2.0), (3, 5.0, 6.0), (4, 0.5, 0.7)],
                           gap=0.1)
    assert bars == [(3, 0.0, 2.0, 2), (3, 5.0, 6.0, 1), (4, 0.5, 0.7, 1)]


def test_a_chattering_node_is_one_bar_and_every_style_is_in_the_legend(sod_ds):
    ds = sod_ds.load()
    opens = np.linspace(0.01, 0.15, 300)
    t = np.column_stack([opens, opens + 1e-5]).ravel()
    kind = np.tile([1, 0], opens.size).astype(np.int8)
    ds = ds.drop_vars(["event_t", "event_node", "event_kind", "event_cause"]).assign(
        event_t=("event", t), event_node=("event", np.full(t.size, 10, np.int32)),
        event_kind=("event", kind), event_cause=("event", np.zeros(t.size, np.int8)))
    fig = plot.zones(ds)
    a = fig.axes[0]
    from matplotlib.collections import LineCollection

    bars = [c for c in a.collections if isinstance(c, LineCollection)]
    assert len(bars) == 1 and len(bars[0].get_segments()) == 1
    labels = [t.get_text() for t in a.get_legend().get_texts()]
    assert any("300 openings (1 bars)" in label for label in labels)
    assert "material interface" in labels and "domain end" in labels


# --------------------------------------------------------------------------- mass coordinate


def test_the_mass_coordinate_label_says_what_r_is(sod_ds):
    fig = plot.profiles(sod_ds, coordinate="r")
    label = fig.axes[-1].get_xlabel()
    assert label.startswith("r (") and "mass coordinate ∫ρ dx / ρ_ref" in label
    assert "ρ_ref = 1 kg/m³" in label and "kg/m²" in label


# --------------------------------------------------------------------------- emuscl plot


def _plot_args(*argv):
    parser = argparse.ArgumentParser()
    plot_command.add_parser(parser.add_subparsers())
    return parser.parse_args(["plot", *argv])


def test_emuscl_plot_options(sod_run, tmp_path, capsys):
    out = tmp_path / "svg"
    args = _plot_args(str(sod_run), "--kind", "xt", "--variable", "u", "--format", "svg",
                      "--dpi", "80", "-o", str(out))
    assert plot_command.main(args) == 0
    assert [p.name for p in out.iterdir()] == ["xt.svg"]
    args = _plot_args(str(sod_run), "--kind", "probes", "--probe", "wall", "--variable", "p",
                      "--ylim", "0,2", "-o", str(tmp_path / "pr"))
    assert plot_command.main(args) == 0
    with pytest.raises(InputError, match="--probe nowhere"):
        plot_command.main(_plot_args(str(sod_run), "--probe", "nowhere", "-o",
                                     str(tmp_path / "x")))
    with pytest.raises(InputError, match="--variable"):
        plot_command.main(_plot_args(str(sod_run), "--ylim", "0,1", "-o", str(tmp_path / "y")))
    with pytest.raises(SystemExit):
        _plot_args(str(sod_run), "--xlim", "2,1")
    assert _plot_args(str(sod_run), "--variable", "u", "--ylim=-1,1").ylim == (-1.0, 1.0)
    capsys.readouterr()


def test_plot_options_reach_the_figures(sod_ds):
    fig = plot.xt_diagram(sod_ds, "u", clim=(-0.5, 0.5))
    assert fig.axes[0].collections[0].get_clim() == pytest.approx((-0.5, 0.5))
    fig = plot.profiles(sod_ds, variable="p", ylim=(0.0, 2.0))
    assert len(fig.axes) == 1 and fig.axes[0].get_ylim() == pytest.approx((0.0, 2.0))


# --------------------------------------------------------------------------- riemann --plot


def test_riemann_plot_warns_when_the_waves_have_left_the_layers(tmp_path, capsys):
    deck = RIEMANN  # 5 m of steel on each side: waves leave after about 0.65 ms
    assert cli_main(["riemann", str(deck), "--plot", str(tmp_path / "late.png"),
                     "--time", "1e-3"]) == 0
    late = [line for line in capsys.readouterr().err.splitlines() if "have left" in line]
    assert len(late) == 1 and "left and right layers" in late[0]
    assert cli_main(["riemann", str(deck), "--plot", str(tmp_path / "early.png"),
                     "--time", "5e-4"]) == 0
    assert "have left" not in capsys.readouterr().err
