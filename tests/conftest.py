"""Shared decks of the test suite (deck texts with ``{n}``, ``{left}``, ``{right}``
placeholders for ``str.format``)."""

from __future__ import annotations

import pytest
from hypothesis import settings

# Property tests draw the same examples on every run (CI and here alike): a failure is
# reproducible, never a different draw on another machine.
settings.register_profile("emuscl", derandomize=True)
settings.load_profile("emuscl")


def pytest_configure(config):
    """Check Numba's caches of emuscl once, before pytest-xdist starts its workers: a
    worker's first kernel call then finds the stamp current and never deletes caches
    another worker is writing (:func:`emuscl.jit.ensure_fresh_cache`). With workers
    (``make test``) and caches emptied because kernel sources changed (or never
    written: a fresh checkout), compile the scheme's kernels on both cores first
    (:mod:`prewarm`)."""
    if hasattr(config, "workerinput"):
        return
    from emuscl.jit import ensure_fresh_cache

    cache_current = ensure_fresh_cache()
    workers = getattr(config.option, "numprocesses", None)
    if workers and config.option.dist != "no" and not cache_current:
        import prewarm

        prewarm.compile_kernels()


SOD = """
title = "Sod"
[run]
t_end = 0.2
cfl = 0.9
[boundary]
left = {{ type = "{left}" }}
right = {{ type = "{right}" }}
[[layers]]
material = "air"
x = [0.0, 0.5]
cells = {n}
state = {{ rho = 1.0, u = 0.0, p = 1.0 }}
[[layers]]
material = "air"
x = [0.5, 1.0]
cells = {n}
state = {{ rho = 0.125, u = 0.0, p = 0.1 }}
"""

TORO_123 = """
title = "Toro test 2 (123 problem): two strong rarefactions, near-vacuum centre"
[run]
t_end = 0.15
cfl = 0.9
[[layers]]
material = "air"
x = [0.0, 0.5]
cells = {n}
state = {{ rho = 1.0, u = -2.0, p = 0.4 }}
[[layers]]
material = "air"
x = [0.5, 1.0]
cells = {n}
state = {{ rho = 1.0, u = 2.0, p = 0.4 }}
"""

def final_state(problem):
    """(the chunk record, cell_f, node_f) of ``problem`` stepped to its t_end in the
    compiled loop alone (no output; a deck's warnings silenced)."""
    import warnings

    from emuscl.errors import InputWarning
    from emuscl.scheme.driver import advance_until
    from emuscl.simulation import Simulation

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", InputWarning)
        sim = Simulation(problem)
    chunk = advance_until(sim.grid, sim.workspace, 0.0, problem.t_end, sim.settings)
    return chunk, sim.grid.cell_f.copy(), sim.grid.node_f.copy()


#: The deck texts by name.
DECKS = {"sod": SOD, "toro123": TORO_123}

#: Sod's shock tube with transmissive ends for ``str.format``: ``t_end``, ``cfl``, ``half``
#: (cells per side) and ``run_lines`` (more ``[run]`` settings, one per line, or "").
SOD_RUN_DECK = """
title = "Sod"
[run]
t_end = {t_end}
cfl = {cfl}
{run_lines}
[boundary]
left = {{ type = "transmissive" }}
right = {{ type = "transmissive" }}
[[layers]]
material = "air"
x = [0.0, 0.5]
cells = {half}
state = {{ rho = 1.0, u = 0.0, p = 1.0 }}
[[layers]]
material = "air"
x = [0.5, 1.0]
cells = {half}
state = {{ rho = 0.125, u = 0.0, p = 0.1 }}
"""


@pytest.fixture(scope="session")
def decks() -> dict[str, str]:
    """The shared deck texts by name: ``sod``, ``toro123``."""
    return DECKS


def flyer_plate_deck(*, title: str, t_end: str, flyer_cells: int, plate_cells: int,
                     velocity: str, plate_end: str, cfl: str | None = None,
                     probe: str | None = None) -> str:
    """A 5 mm steel flyer at ``velocity`` m/s on a steel plate from 0 to ``plate_end`` m,
    free ends; ``probe``: a probe of that name on the plate's free surface. Numbers are
    given as the deck text spells them."""
    run = f"t_end = {t_end}\n" + (f"cfl = {cfl}\n" if cfl is not None else "")
    probes = (f'[[probes]]\nname = "{probe}"\nat = {{ layer = 1, side = "right" }}\n'
              if probe is not None else "")
    return (f'title = "{title}"\n[run]\n{run}[boundary]\nleft = {{ type = "vacuum" }}\n'
            f'right = {{ type = "vacuum" }}\n[[layers]]\nmaterial = "steel"\n'
            f"x = [-0.005, 0.0]\ncells = {flyer_cells}\n"
            f"state = {{ rho = 7800.01, u = {velocity}, p = 101325.0 }}\n"
            f'[[layers]]\nmaterial = "steel"\nx = [0.0, {plate_end}]\ncells = {plate_cells}\n'
            f"state = {{ rho = 7800.01, u = 0.0, p = 101325.0 }}\n{probes}")
