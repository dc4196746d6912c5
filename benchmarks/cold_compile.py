"""Where a cold run's time goes: Numba's compile time per kernel, empty cache.

Runs a deck (default the flagship, examples/explosion_steel_water_gas.toml) for
``--steps`` steps (default 1: every kernel of a step is compiled by then) in a fresh
process with an empty ``NUMBA_CACHE_DIR`` and the compile helper off
(``EMUSCL_PARALLEL_COMPILE=0``: all compiling in one process, so that it is all seen),
recording Numba's ``numba:compile`` events (:mod:`numba.core.event`). A kernel's compile
nests the compiles of the kernels it calls for the first time; the table gives each
kernel's own time (its event's duration less that of the events nested in it), the
largest first, and the total.

    python benchmarks/cold_compile.py                    # the flagship, cold
    python benchmarks/cold_compile.py --deck DECK.toml
    python benchmarks/cold_compile.py --quick            # warm cache: a smoke test

Prints a Markdown table (kernel, own compile s, share of the total).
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
FLAGSHIP = ROOT / "examples" / "explosion_steel_water_gas.toml"
TOP = 15  # rows of the table

_CHILD = """
import json, sys, time
from numba.core import event
from emuscl.deck import load_deck
from emuscl.simulation import Simulation

spans, stack = [], []
class Listener(event.Listener):
    def on_start(self, ev):
        stack.append((ev.data["dispatcher"].py_func.__qualname__, time.perf_counter(), []))
    def on_end(self, ev):
        name, start, children = stack.pop()
        total = time.perf_counter() - start
        own = total - sum(children)
        if stack:
            stack[-1][2].append(total)
        spans.append((name, own))

start = time.perf_counter()
with event.install_listener("numba:compile", Listener()):
    sim = Simulation(load_deck(sys.argv[1]))
    sim.run(None, progress=False, max_steps=int(sys.argv[2]))
print(json.dumps({"spans": spans, "wall": time.perf_counter() - start}))
"""


def measure(deck: Path, steps: int, cold: bool = True) -> dict:
    """{"kernels": [(name, own compile s)], "total": s, "wall": s} of one fresh process."""
    with tempfile.TemporaryDirectory(prefix="emuscl-cold-") as cache:
        env = dict(os.environ, EMUSCL_THREADS="1", EMUSCL_PARALLEL_COMPILE="0",
                   PYTHONPATH=os.pathsep.join(p for p in (str(ROOT / "src"),
                                                          os.environ.get("PYTHONPATH")) if p))
        if cold:
            env["NUMBA_CACHE_DIR"] = cache
        start = time.perf_counter()
        proc = subprocess.run([sys.executable, "-c", _CHILD, str(deck), str(steps)], env=env,
                              capture_output=True, text=True, check=True, cwd=cache)
        wall = time.perf_counter() - start
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    own: dict[str, float] = {}
    for name, seconds in out["spans"]:
        own[name] = own.get(name, 0.0) + seconds
    kernels = sorted(own.items(), key=lambda kv: -kv[1])
    return {"kernels": kernels, "total": sum(own.values()), "wall": wall,
            "inside": out["wall"]}


def markdown(result: dict, deck: Path) -> str:
    total = result["total"]
    lines = [f"Cold run of {deck.name} (empty Numba cache, one process compiling): "
             f"{result['wall']:.1f} s wall for the process, {total:.1f} s of it compiling "
             f"{len(result['kernels'])} kernels.", "",
             "| kernel | own compile time (s) | share |", "|---|---:|---:|"]
    for name, seconds in result["kernels"][:TOP]:
        lines.append(f"| `{name}` | {seconds:.2f} | {100 * seconds / max(total, 1e-12):.0f} % |")
    rest = result["kernels"][TOP:]
    if rest:
        seconds = sum(s for _, s in rest)
        lines.append(f"| {len(rest)} others | {seconds:.2f} | "
                     f"{100 * seconds / max(total, 1e-12):.0f} % |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--deck", type=Path, default=FLAGSHIP)
    parser.add_argument("--steps", type=int, default=1)
    parser.add_argument("--quick", action="store_true",
                        help="warm cache (compiles nothing or little): a smoke test")
    args = parser.parse_args(argv)
    result = measure(args.deck.resolve(), args.steps, cold=not args.quick)
    print(markdown(result, args.deck))
    return 0


if __name__ == "__main__":
    sys.exit(main())
