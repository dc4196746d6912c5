"""emuscl: a Lagrangian second-order Godunov (E-MUSCL) solver for one-dimensional wave
problems in layered solid-water-gas systems with spall and cavitation.

    >>> from emuscl import Simulation
    >>> sim = Simulation.from_deck("examples/riemann_I.toml")   # doctest: +SKIP
    >>> ds = sim.run("riemann_I.nc")                             # doctest: +SKIP
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

__all__ = ["Simulation", "load_deck", "solve"]


def _refresh_kernel_cache() -> None:
    """Drop Numba's on-disk caches when any kernel source changed.

    Numba keys a cached function on its own file only: a kernel that calls kernels of
    another module keeps its stale machine code when only the callee's file changes.
    One hash over all of emuscl's kernel modules, kept beside the caches, removes the whole
    cache whenever anything changed (cheap: a few dozen small files).
    """
    root = Path(__file__).resolve().parent
    digest = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        text = path.read_bytes()
        if b"@njit" in text:  # only modules with kernels can make a cache stale
            digest.update(path.relative_to(root).as_posix().encode())
            digest.update(text)
    stamp = root / "__pycache__" / "emuscl-kernels.sha256"
    value = digest.hexdigest()
    try:
        if stamp.exists() and stamp.read_text() == value:
            return
        for cache in list(root.rglob("*.nbi")) + list(root.rglob("*.nbc")):
            cache.unlink(missing_ok=True)
        stamp.parent.mkdir(exist_ok=True)
        stamp.write_text(value)
    except OSError:  # read-only install: Numba then caches elsewhere or not at all
        pass


if os.environ.get("NUMBA_DISABLE_JIT", "0") in ("", "0"):
    _refresh_kernel_cache()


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
