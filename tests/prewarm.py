"""Compile the scheme's kernels into Numba's cache on both cores before the test workers
start (``make test`` runs the suite on two pytest-xdist workers).

On an empty cache each worker would otherwise compile the same kernels at the same time,
paying the suite's largest cost twice. Two processes, one stepping on one thread and one
over threads (the ``prange`` twins), run a few steps of example decks that between them
take every material model, boundary and geometry through the step; the workers then load
these kernels from the cache. On a warm cache this takes a few seconds.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: Example decks whose first steps compile the scheme's kernels between them.
DECKS = ("explosion_steel_water_gas.toml", "copper_symmetric_impact.toml",
         "pyko_test1_al_cu.toml", "underwater_explosion_spherical.toml",
         "cylindrical_shell.toml", "flyer_plate_spall.toml", "water_rock_air.toml",
         "taylor_plate.toml")

#: Riemann decks solved exactly (the solver's kernels apart from the scheme's).
RIEMANN_DECKS = ("riemann_I.toml", "riemann_II.toml", "riemann_III.toml",
                 "copper_symmetric_impact.toml", "pyko_test1_al_cu.toml")

#: Steps taken of each deck: enough to reach every pass of a step.
STEPS = 3

_SCRIPT = """
import sys
from pathlib import Path
from emuscl.cli import main
from emuscl.deck import parse_deck
from emuscl.simulation import Simulation

examples = Path(sys.argv[1])
for name in sys.argv[3].split(","):
    path = examples / name
    Simulation(parse_deck(path.read_text(), str(path), examples)).run(
        None, progress=False, max_steps=int(sys.argv[2]), dataset=False)
for name in sys.argv[4].split(",") if len(sys.argv) > 4 else ():
    main(["riemann", str(examples / name), "--json"])
"""


def compile_kernels(threads: tuple[int, ...] = (1, 2)) -> None:
    """Run the decks' first steps in one process per entry of ``threads`` at once (the
    first also solves the Riemann decks); raise if one of them fails."""
    processes = []
    for index, count in enumerate(threads):
        env = dict(os.environ, EMUSCL_THREADS=str(count))
        args = [sys.executable, "-c", _SCRIPT, str(ROOT / "examples"), str(STEPS),
                ",".join(DECKS)]
        if index == 0:
            args.append(",".join(RIEMANN_DECKS))
        processes.append(subprocess.Popen(args, env=env, cwd=ROOT,
                                          stdout=subprocess.DEVNULL, stderr=subprocess.PIPE))
    for process in processes:
        _, errors = process.communicate()
        if process.returncode != 0:
            raise RuntimeError("compiling the kernels before the test workers start "
                               f"failed:\n{errors.decode(errors='replace')}")
