"""Loading emuscl's compiled kernels from Numba's cache without loading Numba's CPU target.

Before Numba loads a kernel from its on-disk cache it refreshes its CPU target: it
imports and installs every typing and lowering registry it has (strings, arrays, random
numbers, typed containers, ``np.linalg`` with ``scipy.linalg`` for a BLAS ...), which
costs more than loading all the kernels an ``emuscl`` command uses. A cached kernel is
machine code and needs none of that, only Numba's runtime (NRT, for the kernels that
allocate arrays). A kernel that has to be compiled (not in the cache, or stale) is
compiled as usual: Numba's compiler refreshes the target itself first.

The ``emuscl`` command asks for this (:func:`load_cached_kernels_only`) for the
subcommands that run only emuscl's kernels; the library never does, as it changes how
every cached kernel of the process loads.
"""

from __future__ import annotations

#: The private methods of ``numba.core.caching.Cache`` that the cached load relies on.
_CACHE_METHODS = ("load_overload", "_load_overload", "_guard_against_spurious_io_errors")


def _load_overload(self, sig, target_context):
    """``numba.core.caching.Cache.load_overload`` without the target's refresh."""
    from numba.core.runtime import rtsys

    rtsys.initialize(target_context)
    with self._guard_against_spurious_io_errors():
        return self._load_overload(sig, target_context)


def load_cached_kernels_only() -> bool:
    """Have Numba load every cached kernel of this process without refreshing its CPU
    target. Returns False, changing nothing, when Numba's cache does not have the
    methods this relies on (:data:`_CACHE_METHODS`); the caller then loads the target
    as before (:func:`emuscl.jit.load_target_without_blas`)."""
    from numba.core import caching

    if not all(hasattr(caching.Cache, name) for name in _CACHE_METHODS):
        return False
    caching.Cache.load_overload = _load_overload
    return True
