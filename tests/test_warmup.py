"""The helper process of a cold run compiles exactly the kernels the run then needs.

:mod:`emuscl.scheme.warmup` starts a process that compiles
:func:`emuscl.scheme.run.compile_other_passes` into Numba's cache. That only saves time if
the kernels it compiles have the argument types :func:`emuscl.scheme.run.advance_many`
passes them: otherwise the run compiles them again. The check runs a run in a fresh
process whose cache holds none of the step's kernels (the run's, the helper's and the
node solver), lets the helper finish before the run compiles anything, and asserts that
every one of the helper's kernels came from the cache and none was compiled by the run.

The kernels they call (equations of state, Riemann solvers, the passes of a step) are the
same whoever compiles them: the fresh cache is seeded with those this session has
already compiled (when it has), so that the check compiles only the kernels it is about
instead of all of emuscl twice more. Without a seed (the file run alone on an empty
cache) it compiles everything, and asserts the same.
"""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

_SCRIPT = """
import json, sys
from pathlib import Path
from emuscl.deck import parse_deck
from emuscl.scheme import warmup, run, step
from emuscl.simulation import Simulation

modules = {"run": run, "step": step}
step_kernels = [getattr(modules[m], name) for m, name in json.loads(sys.argv[2])]
at_start = {k.py_func.__qualname__: len(k._cache._cache_file._load_index())
            for k in step_kernels}
started = []
original_start = warmup.start

def start_and_wait(args):
    helper = original_start(args)
    started.append(helper is not None)
    if helper is not None:
        started.append(helper.wait(timeout=600))
    return helper

warmup.start = start_and_wait
sim = Simulation(parse_deck(sys.argv[1], "sod.toml", Path.cwd()))
sim.run(None, progress=False, max_steps=5)
Simulation(parse_deck(sys.argv[1], "sod.toml", Path.cwd())).run(None, progress=False, max_steps=5)
kernels = [step.finish_step, run.record_step]
print(json.dumps({
    "cached_at_start": at_start,
    "started": started,
    "kernels": {k.py_func.__name__: {"hits": sum(k.stats.cache_hits.values()),
                                     "misses": sum(k.stats.cache_misses.values())}
                for k in kernels},
    "node_solver_misses": sum(step.solve_interior_nodes.stats.cache_misses.values())
                          + sum(step.solve_interior_nodes_parallel.stats.cache_misses.values()),
}))
"""


#: The kernels of a step that the check needs compiled in its own process, as (module of
#: emuscl.scheme, name): the run's (advance_many and the kernel between it and the node
#: solves), the helper's (finish_step, record_step; compile_other_passes is never cached)
#: and the node solver's loops.
STEP_KERNELS = [("run", "advance_many"), ("step", "advance_from_faces"), ("step", "finish_step"),
                ("run", "record_step"), ("step", "solve_interior_nodes"),
                ("step", "solve_interior_nodes_parallel")]


def _seed_cache(cache: Path) -> int:
    """Copy this session's Numba cache of emuscl's kernels to ``cache`` (as a process with
    ``NUMBA_CACHE_DIR=cache`` looks for it), less every file of STEP_KERNELS.
    Returns the number of files copied (0 on an empty cache)."""
    import numba
    from numba.core.caching import _CacheLocator

    import emuscl
    from emuscl.jit import ensure_fresh_cache
    from emuscl.scheme import run, step

    ensure_fresh_cache()  # never seed with kernels older than their sources
    modules = {"run": run, "step": step}
    left_out = tuple(getattr(modules[m], name)._cache._cache_file._index_name[:-len(".nbi")]
                     + "." for m, name in STEP_KERNELS)
    package = Path(emuscl.__file__).resolve().parent
    copied = 0
    for folder in sorted({p.parent for p in package.rglob("*.py")}):
        subpath = _CacheLocator.get_suitable_cache_subpath(str(folder / "any.py"))
        source = (Path(numba.config.CACHE_DIR) / subpath if numba.config.CACHE_DIR
                  else folder / "__pycache__")
        for path in sorted(source.glob("*.nb[ic]")):
            if not path.name.startswith(left_out):
                (cache / subpath).mkdir(parents=True, exist_ok=True)
                shutil.copy2(path, cache / subpath / path.name)
                copied += 1
    return copied


@pytest.mark.parametrize("mode", ["serial", "parallel"])
def test_the_helper_compiles_what_the_run_loads(mode, tmp_path, decks):
    deck = decks["sod"].format(n=10, left="wall", right="transmissive")
    _seed_cache(tmp_path / "cache")
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"),
               EMUSCL_THREADS="1" if mode == "serial" else "2", EMUSCL_PARALLEL_COMPILE="1")
    out = subprocess.run([sys.executable, "-c", _SCRIPT, deck, json.dumps(STEP_KERNELS)],
                         env=env, cwd=ROOT, capture_output=True, text=True, timeout=900)
    assert out.returncode == 0, out.stderr[-3000:]
    report = json.loads(out.stdout.strip().splitlines()[-1])
    # the seed held none of the step's kernels: the run and the helper compile them all
    assert not any(report["cached_at_start"].values()), report["cached_at_start"]
    # the helper ran and finished cleanly, at the first step of the first setup (the
    # estimate of emuscl.budget); its run, and the second setup and run, found a warm
    # cache and needed none
    assert report["started"] == [True, 0, False, False, False]
    for name, stats in report["kernels"].items():
        assert stats == {"hits": 1, "misses": 0}, (name, stats)
    assert report["node_solver_misses"] == 1  # the run compiled the node solver itself


def test_no_helper_when_turned_off_or_without_jit(monkeypatch):
    from emuscl.scheme import warmup

    monkeypatch.setenv("EMUSCL_PARALLEL_COMPILE", "0")
    assert warmup.start(()) is None
    monkeypatch.setenv("EMUSCL_PARALLEL_COMPILE", "1")
    monkeypatch.setenv("NUMBA_DISABLE_JIT", "1")
    assert warmup.start(()) is None
