"""Compile a run's kernels on two cores when Numba's cache is empty.

A first run (a fresh install, or any change to a kernel's source) spends most of its
time compiling, on one core, the node solver the largest part of it (measured in
``docs/kernels.md``). The step's other kernels (the two end nodes, the time step,
damage, the update, the slopes, the diagnostics) are independent of the node solver,
so :func:`start` hands them to a helper process that compiles them into the cache
(:func:`emuscl.scheme.run.compile_other_passes`) while the run compiles the face
reconstruction and the node solver; when the run reaches those kernels it loads them
from the cache instead of compiling them. Nothing else changes: the cache is
Numba's own, and a kernel the helper has not finished in time is simply compiled by the
run as before.

The helper starts only when neither the process (the run's trial step has compiled or
loaded it) nor the cache holds :func:`emuscl.scheme.run.advance_many` for the run's
argument types, Numba compiles (``NUMBA_DISABLE_JIT`` unset), the machine
has a second core, and ``EMUSCL_PARALLEL_COMPILE`` is not ``0``. It is stopped when the
run ends.
"""

from __future__ import annotations

import os
import pickle
import subprocess
import sys
from pathlib import Path


def _wanted() -> bool:
    if os.environ.get("EMUSCL_PARALLEL_COMPILE", "1").strip() == "0":
        return False
    if os.environ.get("NUMBA_DISABLE_JIT", "0") not in ("", "0"):
        return False
    return (os.cpu_count() or 1) > 1


def _is_cached(dispatcher, signature) -> bool:
    """Whether Numba's cache holds ``dispatcher`` compiled for ``signature``."""
    cache = dispatcher._cache
    key = cache._index_key(signature, dispatcher.targetctx.codegen())
    return key in cache._cache_file._load_index()


def start(args) -> subprocess.Popen | None:
    """Start the helper for :func:`emuscl.scheme.run.advance_many` called with ``args``;
    None when it is not wanted or not needed (see the module's docstring)."""
    if not _wanted():
        return None
    try:
        from .run import advance_many

        signature = tuple(advance_many.typeof_pyval(a) for a in args)
        if (advance_many._cache is None or signature in advance_many.overloads
                or _is_cached(advance_many, signature)):
            return None
        payload = pickle.dumps(signature)
    except Exception:  # Numba's cache internals differ: compile on one core as before
        return None
    env = dict(os.environ)
    package_root = str(Path(__file__).resolve().parents[2])
    env["PYTHONPATH"] = os.pathsep.join(p for p in (package_root, env.get("PYTHONPATH")) if p)
    try:
        helper = subprocess.Popen([sys.executable, "-m", "emuscl.scheme.warmup"],
                                  stdin=subprocess.PIPE, stdout=subprocess.DEVNULL,
                                  stderr=subprocess.DEVNULL, env=env)
        helper.stdin.write(payload)
        helper.stdin.close()
    except OSError:
        return None
    return helper


def stop(helper: subprocess.Popen | None) -> None:
    """End the helper if it still runs (Numba writes each cache file whole, by rename)."""
    if helper is None:
        return
    if helper.poll() is None:
        helper.terminate()
    try:
        helper.wait(timeout=10)
    except subprocess.TimeoutExpired:  # pragma: no cover - a helper that ignores SIGTERM
        helper.kill()
        helper.wait()


def main() -> int:
    """The helper: compile :func:`emuscl.scheme.run.compile_other_passes` for the
    signature pickled on stdin (which stores its kernels in the cache)."""
    signature = pickle.loads(sys.stdin.buffer.read())
    from .run import compile_other_passes

    compile_other_passes.compile(signature)
    return 0


if __name__ == "__main__":
    sys.exit(main())
