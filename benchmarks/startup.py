"""Start-up time of the ``emuscl`` command, warm Numba cache, and where it goes.

Each command runs ``--repeat`` times in a fresh process (best taken) for every source tree
given (``--tree``: a checkout whose ``src`` goes on PYTHONPATH; the first is "before", the
last "after"), interleaved so that both see the same machine load. Then, for the last
tree, the phases of ``emuscl riemann DECK --json`` are timed in one fresh process each
(a phase's time includes only what earlier phases have not imported), and the stand-alone
import of the heavy optional libraries.

Bytecode is cached under a temporary ``PYTHONPYCACHEPREFIX`` (warm, as an installed
package; nothing written into the trees); Numba's cache is the trees' own, warmed by a
first run of each command that is not counted.

    python benchmarks/startup.py --tree /path/to/main --tree .   # before / after
    python benchmarks/startup.py                                  # this tree only

Prints the tables as Markdown and writes them to ``benchmarks/results/startup.md``
(``docs/performance.md`` includes that file; ``benchmarks/bench_scheme.py``).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: A 100-cell Sod deck (the library's ``air``), for ``emuscl run``.
SOD_DECK = """title = "Sod, 100 cells"
[run]
t_end = 1.0e-4
cfl = 0.5
order = 2
[boundary]
left = { type = "transmissive" }
right = { type = "transmissive" }
[[layers]]
material = "air"
x = [0.0, 0.5]
cells = 50
state = { rho = 1.0, u = 0.0, p = 1.0e5 }
[[layers]]
material = "air"
x = [0.5, 1.0]
cells = 50
state = { rho = 0.125, u = 0.0, p = 1.0e4 }
"""

#: label -> (arguments after ``emuscl``, target in s or None)
def commands(sod: Path, out: Path) -> dict:
    riemann = str(ROOT / "examples" / "riemann_I.toml")
    return {
        "emuscl --help": (["--help"], None),
        "emuscl riemann riemann_I.toml --json": (["riemann", riemann, "--json"], 0.5),
        "emuscl deck --check sod100.toml": (["deck", "--check", str(sod)], None),
        "emuscl run sod100.toml (100 cells)": (["run", str(sod), "-o", str(out), "--quiet"],
                                                1.0),
    }


#: The phases of ``emuscl riemann --json``, each a statement run after the previous ones.
PHASES = [
    ("Python interpreter", "pass"),
    ("emuscl.cli (argparse; no parser built yet)", "import emuscl.cli"),
    ("numpy", "import numpy"),
    ("numba", "import numba"),
    ("Numba's cached kernels set to load without its CPU target (emuscl.kernel_loading)",
     "from emuscl import kernel_loading; kernel_loading.load_cached_kernels_only()"),
    ("pydantic, the deck models (their validators are built on first use)",
     "import emuscl.deck"),
    ("read and validate the deck (the deck's validator; kernels of the states from the "
     "cache)", "problem = emuscl.deck.load_deck(DECK)"),
    ("emuscl.riemann.solution (kernel modules)", "import emuscl.riemann.solution as s"),
    ("solve (the solver's kernels from the cache)",
     "s.solve(*emuscl.deck.riemann_layers(problem))"),
]

#: ``emuscl riemann`` with a stand-in ``numba`` module whose ``njit`` returns the function
#: (NUMBA_DISABLE_JIT): the kernels run as Python and Numba is not imported. A measurement
#: of what the command would take without Numba, not a way to run emuscl.
WITHOUT_NUMBA = """
import os, sys, types
os.environ["NUMBA_DISABLE_JIT"] = "1"
def njit(*args, **options):
    return args[0] if len(args) == 1 and callable(args[0]) and not options else (lambda f: f)
stand_in = {name: types.ModuleType(name) for name in
            ("numba", "numba.core", "numba.core.cgutils", "numba.core.caching",
             "numba.extending", "numba.types")}
stand_in["numba"].njit = njit
stand_in["numba"].prange = range
stand_in["numba"].types = stand_in["numba.types"]
stand_in["numba.extending"].overload = lambda *a, **k: (lambda f: f)
stand_in["numba.extending"].intrinsic = lambda f: f
stand_in["numba.core"].cgutils = stand_in["numba.core.cgutils"]
stand_in["numba.core"].caching = stand_in["numba.core.caching"]
stand_in["numba.core.caching"].Cache = type("Cache", (), {})  # nothing to load from
sys.modules.update(stand_in)
from emuscl.cli import main
sys.argv[0] = "emuscl"
main()
"""

#: Libraries the riemann/run/deck paths must not import (timed alone, for the table).
HEAVY = ["scipy.linalg", "xarray", "matplotlib.pyplot", "dask", "pint", "tqdm", "h5netcdf"]


def _env(tree: Path, cache: str) -> dict:
    env = dict(os.environ, PYTHONPATH=str(tree / "src"), PYTHONPYCACHEPREFIX=cache)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    return env


def _wall(argv, env) -> float:
    return _wall_cpu(argv, env)[0]


def _wall_cpu(argv, env) -> tuple[float, float]:
    """(wall time, user + system CPU time) of a command, its children included."""
    start = time.perf_counter()
    proc = subprocess.Popen(argv, env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    _, _, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - start
    proc.returncode = 0  # reaped by wait4
    return wall, usage.ru_utime + usage.ru_stime


def command_times(trees, repeat: int, work: Path) -> tuple[dict, dict]:
    """(label -> [best wall time per tree], label -> [least CPU time per tree]) (s)."""
    sod = work / "sod100.toml"
    sod.write_text(SOD_DECK)
    table = commands(sod, work / "sod100.nc")
    envs = [_env(tree, str(work / f"pyc{i}")) for i, tree in enumerate(trees)]
    best = {label: [float("inf")] * len(trees) for label in table}
    cpu = {label: [float("inf")] * len(trees) for label in table}
    for warm in (True, False):
        for _ in range(1 if warm else repeat):
            for label, (args, _target) in table.items():
                for i, env in enumerate(envs):
                    t, c = _wall_cpu([sys.executable, "-m", "emuscl", *args], env)
                    if not warm:
                        best[label][i] = min(best[label][i], t)
                        cpu[label][i] = min(cpu[label][i], c)
    return best, cpu


def _phase_script(upto: int) -> str:
    lines = ["import time, sys", "DECK = sys.argv[1]", "import warnings",
             "warnings.simplefilter('ignore')"]
    for _, statement in PHASES[1:upto]:
        lines.append(statement)
    lines += ["t0 = time.perf_counter()", PHASES[upto][1],
              "print(time.perf_counter() - t0)"]
    return "\n".join(lines)


def without_numba(tree: Path, repeat: int, work: Path) -> tuple[float, float, bool]:
    """(best wall, least CPU, same output) of ``emuscl riemann riemann_I.toml --json`` with
    its kernels run as Python (:data:`WITHOUT_NUMBA`), against the real command's output."""
    env = _env(tree, str(work / "pyc-phases"))
    args = ["riemann", str(ROOT / "examples" / "riemann_I.toml"), "--json"]
    real = subprocess.run([sys.executable, "-m", "emuscl", *args], env=env,
                          capture_output=True, text=True, check=True).stdout
    python = subprocess.run([sys.executable, "-c", WITHOUT_NUMBA, *args], env=env,
                            capture_output=True, text=True, check=True).stdout
    times = [_wall_cpu([sys.executable, "-c", WITHOUT_NUMBA, *args], env)
             for _ in range(repeat)]
    return min(t for t, _ in times), min(c for _, c in times), python == real


def phase_times(tree: Path, repeat: int, work: Path) -> list:
    env = _env(tree, str(work / "pyc-phases"))
    deck = str(ROOT / "examples" / "riemann_I.toml")
    rows = []
    for k, (label, _) in enumerate(PHASES):
        if k == 0:
            t = min(_wall([sys.executable, "-c", "pass"], env) for _ in range(repeat))
        else:
            script = _phase_script(k)
            t = min(float(subprocess.run([sys.executable, "-c", script, deck], env=env,
                                         capture_output=True, text=True,
                                         check=True).stdout.split()[-1])
                    for _ in range(repeat))
        rows.append((label, t))
    for name in HEAVY:
        script = (f"import time, numpy; t0 = time.perf_counter(); import {name}; "
                  "print(time.perf_counter() - t0)")
        t = min(float(subprocess.run([sys.executable, "-c", script], env=env,
                                     capture_output=True, text=True,
                                     check=True).stdout.split()[-1]) for _ in range(repeat))
        rows.append((f"(not imported) {name}, alone after numpy", t))
    return rows


#: What each command loads, and what it leaves alone (the text above the tables).
ABOUT = """\
Measured by `python benchmarks/startup.py --tree BEFORE --tree .` (each command
`--repeat` times in a fresh process after one uncounted warm-up run, the two trees
interleaved, best taken; warm Numba cache and bytecode). Where the time goes was found
with `python -X importtime -m emuscl riemann examples/riemann_I.toml --json` and
`python -c "import cProfile; from emuscl.cli import main; cProfile.run('main([...])')"`.

What a command loads:

- `emuscl` builds only the parser of the subcommand its command line names (all of them
  for `emuscl --help`); the package version (`importlib.metadata`) is read only for
  `--version` and for the output's attributes.
- Before Numba loads a kernel from its cache it refreshes its CPU target: it imports and
  installs all its typing and lowering registries (and `scipy.linalg`, to find a BLAS),
  once per process, which costs more than loading every kernel a command uses. A cached
  kernel is machine code and needs only Numba's runtime: `emuscl riemann`, `run` and
  `deck` load their cached kernels with the runtime initialised and no refresh
  (`emuscl.kernel_loading`); a kernel that has to be compiled gets the refresh from
  Numba's compiler. Nor do they scan the entry points of every installed distribution
  for Numba's extensions before a kernel's first call: the compiler initialises the
  extensions when it refreshes the target, before any kernel is compiled. The library
  itself does not do this (it changes every cached load of the process). With a Numba whose cache lacks the private methods this needs, the
  target loads as before, with `scipy.linalg` hidden (`emuscl.jit.load_target_without_blas`:
  emuscl's kernels use no BLAS). `import numba` still imports the top-level `scipy`
  package.
- A cached kernel's library holds its object code and its LLVM bitcode (for linking it
  into a kernel compiled later); Numba parses the bitcode at every load only to learn the
  names of the symbols the library defines, the largest part of a cached load. The
  commands read those names from the object code's ELF symbol table instead (the same
  names, `tests/test_kernel_loading.py`) and leave the bitcode to be parsed when a kernel
  compiled later links the library; and they initialise Numba's runtime (NRT, whose
  functions LLVM compiles once per process) only before the first kernel whose object
  code calls it: none of `emuscl riemann`'s does, nor (on one thread) `emuscl run`'s
  (`emuscl.kernel_loading`; object code that is not ELF loads as before).
- Numba rebuilds the environment of every function compiled into a cached kernel by
  importing the function's module: the step's diagnostics allocated their block sums
  (`np.empty`), which made `emuscl run` import `numba.np.arrayobj` (with Numba's string
  modules, some 0.04-0.06 s) and initialise the runtime; they now sum into scratch rows of
  the workspace (`Workspace.block_sums`), the same sums in the same order.
- Each cached kernel loads on its first call: `emuscl riemann` loads the kernels of the
  deck's states and of the exact solver only, not the scheme's (`emuscl.scheme.driver`
  is not imported).
- `emuscl run` without `--plots` writes the file through h5netcdf and does not open it
  again as an xarray Dataset (`Simulation.run(dataset=False)`): no xarray, pandas, pint
  or dask, and without `--plots` no plot module either; `emuscl deck --check` imports no
  output writer (`emuscl.output` imports its submodules on use).
- `emuscl riemann`, `run` and `deck`, run as a command, end the process once done (exit
  handlers run, streams flushed) without the interpreter's teardown of every imported
  module, Numba's and LLVM's included (`emuscl.cli._end_process`).
- The deck's pydantic models build their validators on first use (`defer_build`): the
  first validation builds `DeckModel`'s alone, with its members inline, instead of one
  validator per model when `emuscl.deck` is imported.
- The run file's schema and its canonical rewrite go through h5netcdf, but the
  dimensions of the file being created answer their sizes from their own scales
  (`emuscl.output.dimensions`): h5netcdf sizes an unlimited dimension by opening every
  variable attached to it, once per new variable (quadratic in the ~70 variables of a
  run file, twice); and the variables and dimensions of the file being created, and of
  the file being copied, open their HDF5 dataset once instead of at every use (h5netcdf
  looks it up by path each time). The file's bytes are the same
  (`tests/test_output_dimensions.py`).
- `tests/test_startup.py` checks which libraries each of these commands imports.

What is left (the phase table): numpy and `import numba` are about half of `emuscl
riemann` and cannot be put off by a command that runs kernels: with Numba imported,
`emuscl riemann --json` does not reach 0.5 s (on the lead's quiet machine the
interpreter, numpy and `import numba` alone took 0.39 s, and pydantic with the deck's
models 0.21 s). Each `@njit(cache=True)` function costs a Dispatcher and a
cache locator at import, about 180 of them for `emuscl riemann`, 250 for `run` (Numba
also writes and removes a temporary file in the `__pycache__` for each, to check that it
is writable: the command checks each directory once, `emuscl.kernel_loading`). Running `emuscl riemann` without Numba (the last line below: the kernels as
Python functions, a stand-in `numba` module, measurement only) would take every
kernel module importing `njit`/`prange` from `emuscl.jit`, which would import Numba only
when kernels are compiled, and a command switch to Python kernels before the first
kernel module is imported (by hand, the Mie-Grueneisen examples
`copper_symmetric_impact.toml` and `pyko_test1_al_cu.toml` gave the same JSON that way
too; that the Python kernels give the compiled ones' bits is not guaranteed in
general). `emuscl run` adds the
scheme's kernels and the output file: what h5netcdf still spends on laying out the
schema twice (the writer's and the canonical copy's: each attribute, scale attachment
and group lookup is an HDF5 call of its own), left as it is (writing the schema with
h5py alone would have to repeat h5netcdf's layout byte for byte). Both commands also
import `numpy.ma` (Numba's type of a NumPy array checks for a masked
array) and compute the Gauss-Legendre collocation matrices of
`emuscl.riemann.mg_isentrope` at import (30 least-squares fits; a faster computation
changes the last bit of some entries).
"""


def _commit(tree: Path) -> str:
    done = subprocess.run(["git", "-C", str(tree), "rev-parse", "--short", "HEAD"],
                          capture_output=True, text=True, check=False)
    return done.stdout.strip() or tree.name


def markdown(trees, best, phases, load: str, cpu: dict | None = None,
             python: tuple | None = None) -> str:
    names = ["before", "after"] if len(trees) == 2 else [t.name for t in trees]
    commits = ", ".join(f"{n}: {_commit(t)}" for n, t in zip(names, trees, strict=True))
    cpu = cpu or {}
    lines = [ABOUT, f"Trees: {commits}. Load average during the run: {load}.", "",
             "| command | " + " | ".join(f"{n} (s)" for n in names)
             + (" | " + " | ".join(f"{n}, CPU (s)" for n in names) if cpu else "")
             + " | target (s) |",
             "|---|" + "---:|" * (len(trees) * (2 if cpu else 1)) + "---:|"]
    sod = Path("sod100.toml")
    for label, times in best.items():
        target = commands(sod, sod)[label][1]
        lines.append(f"| `{label}` | " + " | ".join(f"{t:.2f}" for t in times)
                     + ("".join(f" | {c:.2f}" for c in cpu[label]) if cpu else "")
                     + f" | {'' if target is None else f'< {target:g}'} |")
    if cpu:
        lines += ["", "CPU: the least user + system time of a run of the command (its "
                  "children included); the wall time also counts the waits for a core on "
                  "a shared machine, the CPU time does not."]
    lines += ["", "Where the time of `emuscl riemann --json` goes (the last tree; each phase "
              "timed in a fresh process after the earlier ones):", "",
              "| phase | time (s) |", "|---|---:|"]
    lines += [f"| {label} | {t:.3f} |" for label, t in phases]
    if python is not None:
        wall, used, same = python
        lines += ["", "Without Numba (the last tree; `WITHOUT_NUMBA` in the script: a stand-in "
                  "`numba` module, the kernels run as Python): `emuscl riemann riemann_I.toml "
                  f"--json` {wall:.2f} s (CPU {used:.2f} s), its output "
                  + ("the same as the compiled command's." if same
                     else "DIFFERENT from the compiled command's.")]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tree", action="append", type=Path,
                        help="a source tree (repeat: before, after); default: this one")
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args(argv)
    trees = [t.resolve() for t in (args.tree or [ROOT])]
    with tempfile.TemporaryDirectory(prefix="emuscl-startup-") as tmp:
        work = Path(tmp)
        load_before = os.getloadavg()
        best, cpu = command_times(trees, args.repeat, work)
        phases = phase_times(trees[-1], args.repeat, work)
        python = without_numba(trees[-1], args.repeat, work)
        load_after = os.getloadavg()
    load = (f"{load_before[0]:.2f} at the start, {load_after[0]:.2f} at the end "
            f"({os.cpu_count()} cores)")
    text = markdown(trees, best, phases, load, cpu, python)
    out = ROOT / "benchmarks" / "results" / "startup.md"
    out.parent.mkdir(exist_ok=True)
    out.write_text(text)
    sod = Path("sod100.toml")
    out.with_suffix(".json").write_text(json.dumps(
        {"load": load, "commands": {label: {"wall": best[label][-1], "cpu": cpu[label][-1],
                                            "target": commands(sod, sod)[label][1]}
                                    for label in best}}, indent=1) + "\n")
    print(text)
    print(json.dumps({k: v for k, v in best.items()}), file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
