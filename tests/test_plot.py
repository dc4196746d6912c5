"""emuscl.plot: every figure on small runs, run_plots' files, plot_cli's errors."""

from __future__ import annotations

import argparse
import importlib.util
import re
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

from emuscl import plot
from emuscl.errors import InputError, InputWarning
from emuscl.output import open_run

SOD = """\
title = "Sod"
[run]
t_end = 0.2
cfl = 0.9
frames = [0.1]
[boundary]
left = { type = "wall" }
right = { type = "wall" }
[[layers]]
material = "air"
x = [0.0, 0.5]
cells = 40
state = { rho = 1.0, u = 0.0, p = 1.0 }
[[layers]]
material = "air"
x = [0.5, 1.0]
cells = 40
state = { rho = 0.125, u = 0.0, p = 0.1 }
[[probes]]
name = "mid"
at = { layer = 0, side = "right" }
"""

# The paper's problem (I), coarse: a vacuum (spall at the interface node) opens at once.
STEEL = """\
title = "Riemann problem (I), coarse"
[run]
t_end = 5.07e-4
cfl = 1.0
frames = [2.0e-4, 4.0e-4]
[boundary]
left = { type = "transmissive" }
right = { type = "transmissive" }
[[layers]]
material = "steel"
x = [-5.0, 0.0]
cells = 25
state = { rho = 8046.8309, u = -1000.0, p = 8.0e9 }
[[layers]]
material = "steel"
x = [0.0, 5.0]
cells = 25
state = { rho = 7755.74, u = 1000.0, p = -1.9e9 }
"""

UNIT = re.compile(r"\(.+\)")
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _run(tmp_path_factory, name, text):
    from emuscl.simulation import Simulation

    d = tmp_path_factory.mktemp(name)
    deck = d / f"{name}.toml"
    deck.write_text(text)
    out = d / f"{name}.nc"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", InputWarning)
        Simulation.from_deck(deck).run(out, progress=False).close()
    return deck, out


@pytest.fixture(scope="module")
def sod(tmp_path_factory):
    return _run(tmp_path_factory, "sod", SOD)


@pytest.fixture(scope="module")
def steel(tmp_path_factory):
    return _run(tmp_path_factory, "steel", STEEL)


@pytest.fixture
def sod_ds(sod):
    ds = open_run(sod[1])
    yield ds
    ds.close()


@pytest.fixture
def steel_ds(steel):
    ds = open_run(steel[1])
    yield ds
    ds.close()


def _check_figure(fig, path: Path):
    """Labelled axes with units; a non-empty PNG."""
    from matplotlib.figure import Figure

    assert isinstance(fig, Figure)
    xlabels = [a.get_xlabel() for a in fig.axes if a.get_xlabel()]
    ylabels = [a.get_ylabel() for a in fig.axes]
    assert xlabels, "no x label"
    for label in xlabels + ylabels:
        assert UNIT.search(label), f"label without units: {label!r}"
    plot.save(fig, path)
    import matplotlib.pyplot as plt

    plt.close(fig)
    data = path.read_bytes()
    assert data[:8] == PNG_MAGIC and len(data) > 5000


def test_import_does_not_import_matplotlib():
    code = "import emuscl.plot, sys; print('matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "False"


def test_profiles_gas(sod_ds, tmp_path):
    fig = plot.profiles(sod_ds)  # last frame
    assert len(fig.axes) == 3  # no solid: no tau panel
    assert [a.get_ylabel() for a in fig.axes] == ["ρ (kg/m³)", "u (m/s)", "p (Pa)"]
    assert fig.axes[-1].get_xlabel() == "x (m)"
    # one material interface -> a dotted vertical line per panel
    _check_figure(fig, tmp_path / "p.png")


def test_profiles_frame_by_time_and_exact(sod_ds, tmp_path):
    x = np.linspace(0.0, 1.0, 50)
    exact = {"x": x, "rho": 1.0 - 0.5 * x, "u": 0.2 * x, "p": 1.0 - 0.9 * x}
    fig = plot.profiles(sod_ds, time=0.11, exact=exact)
    assert "t = 0.1 s" in fig.get_suptitle()
    labels = [line.get_label() for line in fig.axes[0].get_lines()]
    assert "exact" in labels
    _check_figure(fig, tmp_path / "pe.png")
    fig = plot.profiles(sod_ds, 0.1)  # a float frame is a time
    assert "frame 1" in fig.get_suptitle()
    import matplotlib.pyplot as plt

    plt.close(fig)
    with pytest.raises(ValueError, match="exact"):
        plot.profiles(sod_ds, exact={"x": x})
    with pytest.raises(IndexError):
        plot.profiles(sod_ds, 7)


def test_profiles_into_given_axes(sod_ds):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 1)
    assert plot.profiles(sod_ds, 1, ax=axes) is fig
    with pytest.raises(ValueError, match="Axes"):
        plot.profiles(sod_ds, 1, ax=axes[:2])
    plt.close(fig)


def test_profiles_solid_vacuum(steel_ds, tmp_path):
    fig = plot.profiles(steel_ds, -1)
    assert len(fig.axes) == 4 and fig.axes[3].get_ylabel() == "τ (MPa)"
    assert fig.axes[2].get_ylabel() == "p (GPa)"
    # the open vacuum at the middle node is hatched in every panel
    assert all(any(getattr(p, "get_hatch", lambda: None)() for p in a.patches)
               for a in fig.axes)
    _check_figure(fig, tmp_path / "ps.png")


def test_xt_diagram(steel_ds, tmp_path):
    fig = plot.xt_diagram(steel_ds)
    a = fig.axes[0]
    assert a.get_xlabel() == "x (m)" and a.get_ylabel() == "t (µs)"
    assert fig.axes[1].get_ylabel() == "p (GPa)"  # colour bar
    assert "4 frames" in fig.get_suptitle()
    _check_figure(fig, tmp_path / "xt.png")
    fig = plot.xt_diagram(steel_ds, "rho")
    _check_figure(fig, tmp_path / "xt_rho.png")
    with pytest.raises(ValueError, match="variable"):
        plot.xt_diagram(steel_ds, "q")


def test_xt_diagram_dense_history(steel_ds, tmp_path):
    # a "denser" history: the frames plus linear midpoints, as a mapping of arrays
    names = ("x_minus", "x_plus", "p")
    t = steel_ds["time"].values
    arrays = {n: steel_ds[n].values for n in names}
    history = {"time": np.concatenate([t, 0.5 * (t[:-1] + t[1:])])}
    for n in names:
        history[n] = np.concatenate([arrays[n], 0.5 * (arrays[n][:-1] + arrays[n][1:])])
    fig = plot.xt_diagram(steel_ds, history=history)
    assert "7 frames" in fig.get_suptitle()
    _check_figure(fig, tmp_path / "xt_dense.png")


def test_scs_and_events(steel_ds, tmp_path):
    intervals = plot.vacuum_intervals(steel_ds)
    assert intervals and intervals[0][0] == 25  # the interface node opens
    kinds = plot.node_kinds(steel_ds)
    assert kinds[25] == plot.INTERFACE and kinds[10] == plot.SPALL
    assert kinds[0] == kinds[-1] == plot.BOUNDARY
    fig = plot.scs(steel_ds)
    a = fig.axes[0]
    assert a.get_xlabel() == "t (µs)" and a.get_ylabel() in ("SCS (m)", "SCS (mm)")
    labels = [line.get_label() for line in a.get_lines()]
    assert "total" in labels and "layer interfaces" in labels
    assert any(label.startswith("first interface opening: t =") for label in labels)
    _check_figure(fig, tmp_path / "scs.png")


def test_scs_without_vacuum(sod_ds, tmp_path):
    fig = plot.scs(sod_ds)
    assert any(t.get_text() == "no vacuum opened" for t in fig.axes[0].texts)
    _check_figure(fig, tmp_path / "scs0.png")


def test_zones(steel_ds, tmp_path):
    fig = plot.zones(steel_ds)
    a = fig.axes[0]
    assert a.get_xlabel() == "x (m)" and a.get_ylabel() == "t (µs)"
    assert len(a.collections) >= 1  # the open-interval segments
    _check_figure(fig, tmp_path / "zones.png")


def test_probes(sod_ds, steel_ds, tmp_path):
    fig = plot.probes(sod_ds)
    assert [a.get_ylabel() for a in fig.axes] == ["u (m/s)", "p (Pa)", "x (m)"]
    assert fig.axes[-1].get_xlabel() == "t (s)"
    _check_figure(fig, tmp_path / "probes.png")
    with pytest.raises(ValueError, match="no probes"):
        plot.probes(steel_ds)


def test_run_plots_sod(sod, sod_ds, tmp_path):
    from emuscl.deck import load_deck

    out = tmp_path / "plots"
    files = plot.run_plots(sod_ds, load_deck(sod[0]), out)
    names = sorted(f.name for f in files)
    assert names == sorted([
        "profiles_t0.000e+00s.png", "profiles_t1.000e-01s.png", "profiles_t2.000e-01s.png",
        "xt.png", "probes.png",
    ])
    for f in files:
        assert f.parent == out and f.read_bytes()[:8] == PNG_MAGIC


def test_exact_overlay_for_riemann_decks(sod, sod_ds, steel, steel_ds):
    from emuscl.deck import load_deck

    exact_at = plot._exact_overlay(sod_ds, load_deck(sod[0]))
    exact, note = exact_at(0.2)
    assert note == "" and set(exact) == {"x", "rho", "u", "p"}
    # Sod at t = 0.2: the contact has moved to x = 0.5 + 0.927 * 0.2 = 0.685
    x = exact["x"]
    assert x.min() == pytest.approx(0.0, abs=1e-9) and x.max() == pytest.approx(1.0, abs=1e-9)
    assert np.interp(0.6, x, exact["p"]) == pytest.approx(0.30313, rel=1e-3)
    assert exact_at(0.0) == (None, "")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", InputWarning)
        problem = load_deck(steel[0])
    exact, _ = plot._exact_overlay(steel_ds, problem)(4.0e-4)
    assert np.isnan(exact["p"]).sum() == 1  # the vacuum row


def test_run_plots_with_vacuum(steel, tmp_path):
    files = plot.run_plots(steel[1], None, tmp_path)  # a path works too
    names = {f.name for f in files}
    assert {"xt.png", "scs.png", "zones.png", "profiles_t5.070e-04s.png"} <= names
    assert "probes.png" not in names and len(names) == 4 + 3


def test_exact_riemann_profiles(tmp_path):
    from emuscl.materials import LIBRARY
    from emuscl.riemann.solution import solve

    sol = solve((LIBRARY["air"], {"rho": 1.0, "u": 0.0, "p": 1.0}),
                (LIBRARY["air"], {"rho": 0.125, "u": 0.0, "p": 0.1}))
    path = plot.exact_riemann_profiles(sol, 0.2, tmp_path / "sod.png", title="Sod", x0=0.5,
                                       extent_left=0.5, extent_right=0.5)
    assert path.read_bytes()[:8] == PNG_MAGIC


def _args(result, kind=None, output=None):
    return argparse.Namespace(command="plot", result=str(result), kind=kind, output=output)


def test_plot_cli_missing_file(tmp_path):
    with pytest.raises(InputError, match="no such output file"):
        plot.plot_cli(_args(tmp_path / "nothing.nc"))
    bad = tmp_path / "bad.nc"
    bad.write_text("not netcdf")
    with pytest.raises(InputError) as info:
        plot.plot_cli(_args(bad))
    assert "\n" not in str(info.value)


def test_plot_cli_default_directory_and_kinds(sod, steel, capsys):
    assert plot.plot_cli(_args(sod[1])) == 0
    directory = sod[1].parent / "sod_plots"
    printed = capsys.readouterr().out.split()
    assert printed and all(Path(p).parent == directory and Path(p).is_file() for p in printed)
    assert plot.plot_cli(_args(steel[1], kind="zones", output=str(steel[1].parent / "z"))) == 0
    assert capsys.readouterr().out.split() == [str(steel[1].parent / "z" / "zones.png")]
    with pytest.raises(InputError, match="no probes"):
        plot.plot_cli(_args(steel[1], kind="probes"))


def test_plot_through_the_cli(sod, tmp_path, capsys):
    from emuscl import cli

    assert cli.main(["plot", str(sod[1]), "--kind", "xt", "-o", str(tmp_path)]) == 0
    assert (tmp_path / "xt.png").is_file()
    assert cli.main(["plot", str(tmp_path / "missing.nc")]) == 2
    assert "no such output file" in capsys.readouterr().err


def test_plot_cli_sweep_result(tmp_path):
    import xarray as xr

    path = tmp_path / "sweep.nc"
    xr.Dataset({"status": ("case", np.array(["ok", "failed"])),
                "max_scs": ("case", np.array([1e-3, np.nan]))}).to_netcdf(path,
                                                                          engine="h5netcdf")
    if importlib.util.find_spec("emuscl.sweep") is None:
        with pytest.raises(InputError, match="sweep plots need emuscl.sweep"):
            plot.plot_cli(_args(path))
    else:  # pragma: no cover - depends on emuscl.sweep
        pytest.skip("emuscl.sweep exists: its own tests cover plot_sweep")
