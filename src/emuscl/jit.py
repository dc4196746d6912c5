"""Numba plumbing shared by every kernel module: compile options, serial/parallel loop
pairs, and the freshness check of Numba's on-disk cache.

Nothing here is physics; :mod:`emuscl.eos`, :mod:`emuscl.riemann` and :mod:`emuscl.scheme`
import their ``@njit`` options from this module.
"""

from __future__ import annotations

import hashlib
import os
import sys
import types
from pathlib import Path

import numpy as np
from numba import njit, types as numba_types
from numba.core import cgutils
from numba.extending import intrinsic, overload

# Kernels that allocate no arrays run without Numba's reference counting (NRT): with it
# every call that passes an array costs an atomic incref/decref pair, more than a
# node's quiet-region solve. The few that return new arrays use JIT_ALLOCATING.
# ``forceinline`` and ``_nrt`` are set explicitly: Numba hands an unset flag on to the callees
# it compiles on the way.
JIT_ALLOCATING = dict(cache=True, nogil=True, error_model="numpy", forceinline=False, _nrt=True)
JIT = dict(JIT_ALLOCATING, _nrt=False)
# Small pieces inlined by LLVM into their callers (the gas branches of the wave curves):
# a call that passes a side's tuple by value costs more than the arithmetic.
INLINE = dict(JIT, forceinline=True)
# Loops over all cells or nodes: parallel (prange) where emuscl asks for more than one
# thread (numba.set_num_threads; see emuscl.scheme.driver.PARALLEL_THRESHOLD).
PJIT = dict(JIT_ALLOCATING, parallel=True)  # a prange reduction allocates its partial sums


def loop_kernels(function, allocating=False):
    """Compile a ``prange`` loop twice: on one thread (``JIT``, prange runs as range;
    ``JIT_ALLOCATING`` if the loop allocates a scratch array) and over threads
    (``PJIT``). Returns (serial, parallel).

    The parallel copy is a new function object named ``<name>_parallel`` with the same
    code, so that Numba's cache (keyed on the qualified name, not on the ``parallel``
    option) keeps the two apart; it is compiled only when a parallel run calls it.
    Helpers called per cell or node are ``INLINE`` or ``JIT`` (no reference counting),
    so a call that passes the grid arrays costs no more than its arguments.

    Each loop body starts with an ``if index < first: continue`` (below the loop's first
    index) that never fires: in the parallel copy Numba's loop bounds come from a
    run-time schedule, so LLVM cannot see that the index is non-negative and keeps the
    negative-index wraparound of every array access; the test tells it (the measured
    gain is in ``docs/kernels.md``).
    """
    name = function.__name__ + "_parallel"
    code = function.__code__.replace(co_name=name,
                                     co_qualname=function.__qualname__ + "_parallel")
    twin = types.FunctionType(code, function.__globals__, name, function.__defaults__,
                              function.__closure__)
    twin.__qualname__ = function.__qualname__ + "_parallel"
    twin.__doc__ = function.__doc__
    twin.__module__ = function.__module__
    return njit(**(JIT_ALLOCATING if allocating else JIT))(function), njit(**PJIT)(twin)


def pick_loop(threads, serial, parallel):
    """``serial`` for ``threads`` None, else ``parallel`` (see :func:`loop_kernels`).

    In compiled code the choice is made from the argument's type, so that only the chosen
    kernel is compiled: an ``if threads is None`` branch is not pruned for an integer
    ``threads``, and both kernels would be compiled."""
    return serial if threads is None else parallel


@overload(pick_loop)
def _pick_loop(threads, serial, parallel):
    if isinstance(threads, (numba_types.NoneType, numba_types.Omitted)):
        return lambda threads, serial, parallel: serial
    return lambda threads, serial, parallel: parallel


#: Entries of a :func:`scratch_vector`.
SCRATCH_SIZE = 16


def scratch_vector():
    """A float64 work vector of SCRATCH_SIZE entries, uninitialised, for kernels that run
    without reference counting (``JIT``): in compiled code a buffer on the caller's stack
    (indexed like an array, no allocation, nothing to free), in Python (NUMBA_DISABLE_JIT)
    a numpy array."""
    return np.empty(SCRATCH_SIZE)


@intrinsic
def _stack_doubles(typingctx):
    def codegen(context, builder, signature, args):
        item = context.get_value_type(numba_types.float64)
        return cgutils.alloca_once(builder, item,
                                   size=context.get_constant(numba_types.intp, SCRATCH_SIZE))
    return numba_types.CPointer(numba_types.float64)(), codegen


# Inlined into the caller's Numba IR, so that the buffer lives in the caller's frame.
@overload(scratch_vector, inline="always")
def _scratch_vector():
    return lambda: _stack_doubles()


_PACKAGE_ROOT = Path(__file__).resolve().parent
_cache_checked = False
_target_without_blas = False

#: What Numba's CPU target imports to find a BLAS for ``np.dot`` and friends when it loads.
_BLAS_MODULE = "scipy.linalg"


def load_target_without_blas() -> None:
    """Have Numba's CPU target load without looking for a BLAS in SciPy.

    When the target loads (on a process's first kernel call, also for a kernel from the
    cache) Numba imports ``scipy.linalg`` to find a BLAS, which costs more than loading
    every kernel a command uses. emuscl's kernels use no linear algebra (``np.dot``,
    ``np.linalg``), so a command that runs only emuscl's kernels asks for this: the target
    is loaded with ``scipy.linalg`` hidden, and SciPy stays importable afterwards.
    Called by the ``emuscl`` command before it dispatches, never by the library (a
    program's own kernels may need the BLAS); the target is loaded by the first
    :func:`ensure_fresh_cache`.
    """
    global _target_without_blas
    _target_without_blas = True


def _load_target() -> None:
    if _BLAS_MODULE in sys.modules:
        return
    sys.modules[_BLAS_MODULE] = None  # an import of it raises ImportError
    try:
        from numba.core.registry import cpu_target

        cpu_target.target_context.refresh()
    finally:
        if sys.modules.get(_BLAS_MODULE, 0) is None:
            del sys.modules[_BLAS_MODULE]


def _kernel_source_digest(root: Path) -> str:
    digest = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        text = path.read_bytes()
        if b"@njit" in text:  # only modules with kernels can make a cache stale
            digest.update(path.relative_to(root).as_posix().encode())
            digest.update(text)
    return digest.hexdigest()


def ensure_fresh_cache() -> bool:
    """Drop Numba's on-disk caches of emuscl when any kernel source changed; True when
    the caches were current (or were checked before in this process).

    Numba keys a cached function on its own file only: a kernel that calls kernels of
    another module keeps its stale machine code when only the callee's file changes.
    One hash over all of emuscl's kernel modules, kept beside the caches, removes the
    whole cache whenever anything changed. Called once per process by
    :func:`emuscl.materials.pack`, which builds the parameter table of every kernel call,
    so before the first kernel runs and never at import; a no-op under
    ``NUMBA_DISABLE_JIT``.
    """
    global _cache_checked
    if _cache_checked:
        return True
    _cache_checked = True
    if os.environ.get("NUMBA_DISABLE_JIT", "0") not in ("", "0"):
        return True
    if _target_without_blas:
        _load_target()
    stamp = _PACKAGE_ROOT / "__pycache__" / "emuscl-kernels.sha256"
    value = _kernel_source_digest(_PACKAGE_ROOT)
    try:
        if stamp.exists() and stamp.read_text() == value:
            return True
        for cache in list(_PACKAGE_ROOT.rglob("*.nbi")) + list(_PACKAGE_ROOT.rglob("*.nbc")):
            cache.unlink(missing_ok=True)
        stamp.parent.mkdir(exist_ok=True)
        partial = stamp.with_name(f"{stamp.name}.{os.getpid()}.tmp")
        partial.write_text(value)
        os.replace(partial, stamp)  # a concurrent reader sees the old stamp or the new
    except OSError:  # read-only install: Numba then caches elsewhere or not at all
        pass
    return False
