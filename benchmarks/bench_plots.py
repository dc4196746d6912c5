"""Time the standard plots of a run: seconds per figure, drawn in one process.

    python benchmarks/bench_plots.py [RUN.nc DECK.toml] [--quick] [--write]

Without arguments it runs the flagship deck (``examples/explosion_steel_water_gas.toml``;
``--quick``: Riemann problem (I), each figure drawn once) into a temporary directory,
draws its standard plots once to warm up (fonts, caches), then again, and prints the
wall and CPU seconds per figure (imports and the run excluded) with the machine's load;
``--write`` also writes ``benchmarks/results/plots.md``, the "Plots" section of
docs/performance.md (``benchmarks/bench_scheme.py``).
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

import matplotlib  # noqa: E402

matplotlib.use("Agg")

from emuscl.deck import load_deck  # noqa: E402
from emuscl.output import open_run  # noqa: E402
from emuscl.plot import run_plots  # noqa: E402
from emuscl.simulation import Simulation  # noqa: E402

FLAGSHIP = ROOT / "examples" / "explosion_steel_water_gas.toml"
QUICK = ROOT / "examples" / "riemann_I.toml"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", nargs="?", help="a run file (default: run the deck)")
    parser.add_argument("deck", nargs="?", help="its deck (for the exact overlays)")
    parser.add_argument("--quick", action="store_true", help="Riemann problem (I) instead")
    parser.add_argument("--write", action="store_true",
                        help="also write benchmarks/results/plots.md")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        deck = Path(args.deck) if args.deck else (QUICK if args.quick else FLAGSHIP)
        problem = load_deck(deck)
        run = Path(args.run) if args.run else Path(tmp) / "run.nc"
        if not args.run:
            Simulation(problem).run(run, progress=False)
        with open_run(run) as ds:
            if not args.quick:  # the smoke test draws each figure once
                run_plots(ds, problem, Path(tmp) / "warm")
            cpu, wall = time.process_time(), time.perf_counter()
            files = run_plots(ds, problem, Path(tmp) / "timed")
            cpu, wall = time.process_time() - cpu, time.perf_counter() - wall
    load = " ".join(f"{v:.2f}" for v in os.getloadavg())
    line = (f"{deck.name}: {len(files)} figures, {wall / len(files):.3f} s wall and "
            f"{cpu / len(files):.3f} s CPU a figure (load average {load})")
    print(line)
    if args.write:
        (ROOT / "benchmarks" / "results" / "plots.md").write_text(
            "The standard plots of a run (`emuscl run --plots`, `emuscl plot`), drawn in one "
            "process after a warm-up, imports and the run excluded (`python "
            "benchmarks/bench_plots.py --write`):\n\n- " + line + "\n\nThe `emuscl plot` "
            "command adds a fixed start of about 2.6 s (matplotlib, xarray, which imports "
            "dask.array on first use, and the analysis kernels).\n")


if __name__ == "__main__":
    main()
