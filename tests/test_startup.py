"""A command imports only what it needs (docs/performance.md, "Start-up").

Each command runs in a fresh interpreter through :func:`emuscl.cli.main`, which then writes
the names of the modules it imported; no timing is asserted (see
``benchmarks/startup.py``).
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
RIEMANN_DECK = ROOT / "examples" / "riemann_I.toml"

#: Runs the command given on its command line (after the file for the module names).
WRAPPER = """
import contextlib, json, sys
from emuscl.cli import main
with contextlib.redirect_stdout(sys.stderr):
    code = main(sys.argv[2:])
with open(sys.argv[1], "w") as f:
    json.dump({"code": code, "modules": sorted(sys.modules)}, f)
"""

#: Libraries for plots, datasets, clusters, units, progress bars and linear algebra.
HEAVY = ("matplotlib", "xarray", "pandas", "dask", "distributed", "pint", "tqdm",
         "scipy.linalg", "scipy.optimize")

SOD_DECK = """
[run]
t_end = 1.0e-4
cfl = 0.5
[boundary]
left = { type = "transmissive" }
right = { type = "transmissive" }
[[layers]]
material = "air"
x = [0.0, 0.5]
cells = 10
state = { rho = 1.0, u = 0.0, p = 1.0e5 }
[[layers]]
material = "air"
x = [0.5, 1.0]
cells = 10
state = { rho = 0.125, u = 0.0, p = 1.0e4 }
"""


def imported(tmp_path, *args) -> set[str]:
    """The modules imported by ``emuscl ARGS`` (which must exit 0), with a warm Numba
    cache: the command runs once first (a kernel compiled in the process loads Numba's
    registries, scipy.linalg among them)."""
    names = tmp_path / "modules.json"
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT / "src") + os.pathsep + env.get("PYTHONPATH", "")
    for _ in range(2):
        done = subprocess.run([sys.executable, "-c", WRAPPER, str(names), *map(str, args)],
                              capture_output=True, text=True, cwd=tmp_path, env=env,
                              timeout=300)
    assert done.returncode == 0, done.stderr
    result = json.loads(names.read_text())
    assert result["code"] == 0, done.stderr
    return set(result["modules"])


def loaded(modules: set[str], packages) -> list[str]:
    """The ``packages`` (or any of their submodules) in ``modules``."""
    return sorted(p for p in packages if any(m == p or m.startswith(p + ".") for m in modules))


@pytest.fixture
def sod_deck(tmp_path):
    path = tmp_path / "sod.toml"
    path.write_text(SOD_DECK)
    return path


def test_riemann_json_imports_no_output_plot_or_linear_algebra(tmp_path):
    modules = imported(tmp_path, "riemann", RIEMANN_DECK, "--json")
    assert "emuscl.riemann.solution" in modules  # the command did run
    assert loaded(modules, HEAVY + ("h5py", "h5netcdf", "emuscl.output",
                                    "emuscl.scheme.driver")) == []


def test_run_help_imports_no_library(tmp_path):
    modules = imported(tmp_path, "run", "--help")
    assert "emuscl.cli.run" in modules
    # only the named subcommand's parser is built
    assert loaded(modules, ("emuscl.cli.plot", "emuscl.cli.sweep", "emuscl.cli.riemann")) == []
    assert loaded(modules, HEAVY + ("numpy", "numba", "pydantic", "h5py",
                                    "importlib.metadata")) == []


def test_deck_check_imports_no_writer_reader_or_plots(tmp_path, sod_deck):
    modules = imported(tmp_path, "deck", "--check", sod_deck)
    assert "emuscl.deck.models" in modules
    assert loaded(modules, HEAVY + ("h5netcdf",)) == []


def test_run_without_plots_opens_no_dataset(tmp_path, sod_deck):
    modules = imported(tmp_path, "run", sod_deck, "-o", tmp_path / "sod.nc", "--quiet")
    assert (tmp_path / "sod.nc").is_file()
    assert "h5netcdf" in modules  # the file was written
    assert loaded(modules, HEAVY + ("emuscl.plot",)) == []


def test_run_loads_its_kernels_without_numbas_array_module(tmp_path, sod_deck):
    """The step allocates nothing: its cached machine code loads without Numba's array
    module (Numba imports the module of every function compiled into a kernel, its
    np.empty's included, when it loads the kernel)."""
    modules = imported(tmp_path, "run", sod_deck, "-o", tmp_path / "sod.nc", "--quiet")
    assert "emuscl.scheme.run" in modules  # the command did run
    assert loaded(modules, ("numba.np.arrayobj",)) == []


def test_cached_kernels_load_without_numbas_target_and_new_kernels_still_compile(tmp_path):
    """The command's cached kernels load without Numba's registries (nor SciPy's BLAS)
    and without the scan for Numba's extensions; a kernel compiled afterwards gets them,
    np.dot with the BLAS included."""
    script = ("import sys; from emuscl import kernel_loading; "
              "assert kernel_loading.load_cached_kernels_only(); "
              "from numba.core import entrypoints; "
              "from emuscl.deck import load_deck; load_deck(r'%s'); "
              "print('numba.np.arraymath' in sys.modules, 'scipy.linalg' in sys.modules, "
              "entrypoints._already_initialized); "
              "import numba, numpy as np; dot = numba.njit(lambda a: np.dot(a, a)); "
              "import scipy.linalg; print(dot(np.ones(3)), "
              "scipy.linalg.solve([[2.0]], [4.0])[0], entrypoints._already_initialized)"
              % RIEMANN_DECK)
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT / "src") + os.pathsep + env.get("PYTHONPATH", "")
    done = subprocess.run([sys.executable, "-W", "ignore", "-c", script], capture_output=True,
                          text=True, env=env, timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["False", "False", "False", "3.0", "2.0", "True"]


def test_each_kernel_cache_directory_is_checked_once():
    """Numba's check that a cache directory is writable runs once per directory, not once
    per kernel, for the command's kernel modules."""
    script = ("from emuscl import kernel_loading as k; assert k.load_cached_kernels_only(); "
              "calls = []; check = k._numba_ensure_cache_path; "
              "k._numba_ensure_cache_path = lambda self: (calls.append(1), check(self)); "
              "import emuscl.scheme.driver; "
              "print(len(calls), len(k._writable_cache_paths))")
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT / "src") + os.pathsep + env.get("PYTHONPATH", "")
    done = subprocess.run([sys.executable, "-W", "ignore", "-c", script], capture_output=True,
                          text=True, env=env, timeout=300)
    assert done.returncode == 0, done.stderr
    calls, directories = map(int, done.stdout.split())
    assert calls == directories >= 2  # emuscl/, scheme/ ...: for some 200 kernels
