"""Loading emuscl's compiled kernels from Numba's cache without loading Numba's CPU target.

Before Numba loads a kernel from its on-disk cache it refreshes its CPU target: it
imports and installs every typing and lowering registry it has (strings, arrays, random
numbers, typed containers, ``np.linalg`` with ``scipy.linalg`` for a BLAS ...), which
costs more than loading all the kernels an ``emuscl`` command uses. A cached kernel is
machine code and needs none of that, only Numba's runtime (NRT, for the kernels that
allocate arrays). A kernel that has to be compiled (not in the cache, or stale) is
compiled as usual: Numba's compiler refreshes the target itself first.

Each cached kernel (``njit`` with ``cache=True``) also checks, when it is decorated,
that its cache directory is writable, by creating and deleting a temporary file there: a
few hundred times for the same few directories when an ``emuscl`` command imports its
kernel modules. Here each directory is checked once per process.

Before the first call of each kernel Numba's dispatcher also initialises its extensions:
it scans the entry points of every installed distribution for ``numba_extensions``,
once per process. A cached kernel needs no extension; Numba's compiler initialises them
itself when it refreshes the target, before any kernel is compiled
(``CPUContext.load_additional_registries``). Here the dispatcher leaves that to the
compiler.

The ``emuscl`` command asks for all three (:func:`load_cached_kernels_only`) for the
subcommands that run only emuscl's kernels, before it imports them; the library never
does, as it changes how every cached kernel of the process loads.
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


#: The dispatcher's method that initialises Numba's extensions before a kernel's first call.
_EXTENSION_HOOK = "_compilation_chain_init_hook"

#: The cache directories found writable in this process.
_writable_cache_paths: set[str] = set()
#: Numba's own ``_CacheLocator.ensure_cache_path``, once replaced.
_numba_ensure_cache_path = None


def _ensure_cache_path_once(self):
    """``numba.core.caching._CacheLocator.ensure_cache_path``, once per directory."""
    path = self.get_cache_path()
    if path not in _writable_cache_paths:
        _numba_ensure_cache_path(self)
        _writable_cache_paths.add(path)


def _extensions_left_to_the_compiler(self):
    """``numba.core.dispatcher._DispatcherBase._compilation_chain_init_hook`` that leaves
    the extensions' initialisation to the compiler's refresh of the target."""


def load_cached_kernels_only() -> bool:
    """Have Numba load every cached kernel of this process without refreshing its CPU
    target, check each cache directory once, and initialise Numba's extensions only to
    compile a kernel. Returns False, changing nothing, when Numba's cache does not have
    the methods this relies on (:data:`_CACHE_METHODS`); the caller then loads the target
    as before (:func:`emuscl.jit.load_target_without_blas`).
    """
    global _numba_ensure_cache_path
    from numba.core import caching

    if not all(hasattr(caching.Cache, name) for name in _CACHE_METHODS):
        return False
    from numba.core import dispatcher

    caching.Cache.load_overload = _load_overload
    if hasattr(dispatcher._DispatcherBase, _EXTENSION_HOOK):
        setattr(dispatcher._DispatcherBase, _EXTENSION_HOOK, _extensions_left_to_the_compiler)
    locator = getattr(caching, "_CacheLocator", None)
    ensure = getattr(locator, "ensure_cache_path", None)
    if ensure is not None and ensure is not _ensure_cache_path_once:
        _numba_ensure_cache_path = ensure
        locator.ensure_cache_path = _ensure_cache_path_once
    return True
