"""emuscl: a Lagrangian second-order Godunov (E-MUSCL) solver for one-dimensional wave
problems in layered solid-water-gas systems with spall and cavitation.

    >>> from emuscl import Simulation
    >>> sim = Simulation.from_deck("examples/riemann_I.toml")   # doctest: +SKIP
    >>> ds = sim.run("riemann_I.nc")                             # doctest: +SKIP
"""

from __future__ import annotations

__all__ = ["Simulation", "load_deck", "solve"]


def __getattr__(name):
    if name == "Simulation":
        from .simulation import Simulation

        return Simulation
    if name == "load_deck":
        from .deck import load_deck

        return load_deck
    if name == "solve":
        from .riemann.solution import solve

        return solve
    raise AttributeError(name)
