"""The one task of a sweep: run a case in the calling process and measure it.

:func:`run_case` takes the deck *text*, the *contents* of the files the deck names (CSV
tables), the case's overrides and the metric names, and returns a small dict (status,
error, metrics, optionally the run file's bytes). Nothing in it refers to a path only the
client can read, so it runs the same on every executor (:mod:`emuscl.sweep.executor`).
A case that raises (a :class:`~emuscl.errors.NumericalFailure`, or any exception) comes
back as ``status = "failed"`` with the message.

A sweep submits :func:`run_case_packed`: the same call, its result pickled into one bytes
object (:func:`unpack_result` turns it back). Dask sends a dict result item by item -- a
size estimate of every entry, a pickle per metric -- in the worker and again in the
client process; one bytes object is one frame. With ``push_topic`` it also sends those
bytes to the client as a Dask event, which spares the client the fetch of the result.
"""

from __future__ import annotations

import math
import os
import pickle
import socket
import tempfile
import time
import tomllib
import warnings
from pathlib import Path
from typing import Iterable

import numpy as np

from ..analysis import compute_metrics
from ..errors import InputWarning, one_line
from .spec import _file_references


#: The pickle protocol of :func:`run_case_packed`'s result: 5 is read by every Python
#: emuscl supports, also when a worker runs a newer one than the client.
RESULT_PICKLE_PROTOCOL = 5


class CaseTimeout(Exception):
    """A case that had not ended when its ``timeout`` ran out."""


def run_case(deck_text: str, files: dict | str | os.PathLike, overrides: dict,
             metrics: Iterable[str], *, source: str = "deck.toml",
             keep_run: bool = False, timeout: float | None = None,
             series: Iterable[str] = ()) -> dict:
    """Run one case in this process and measure it: the single task of a sweep.

    ``files`` is either ``{name as written in the deck: bytes}`` (the contents of the
    tables the deck names; written to a private temporary directory, so the case needs no
    shared file system) or a directory the deck's relative names resolve against.
    ``metrics`` are metric names (``"peak_pressure:plate_top"``: each probe metric with its
    probe). Returns ``{"status": "ok" | "failed", "error": str, "metrics": {name: float},
    "run_file": bytes | None, "host": str, "pid": int, "task_time": float, "task_cpu":
    float, "timed_out": bool}`` (``task_time``: the wall time of this call, s;
    ``task_cpu``: the CPU time of the calling thread in it, s); every exception of the case is
    caught and reported as ``"failed"`` (the metrics are then NaN); ``run_file`` holds the
    run's NetCDF bytes with ``keep_run`` (also the partial file of a failed run).

    ``timeout`` (s of wall time from the start of this call, Numba's compilation on a
    fresh worker included): a case still running then stops between two chunks of steps
    (:meth:`emuscl.simulation.Simulation.run`'s ``max_wall``) and is ``"failed"`` with a
    :class:`CaseTimeout` error naming the time reached; ``timed_out`` is then True.
    ``series``: names of step variables (``"probe_fs_u"``) returned as float arrays under
    ``result["series"]``, with the step times as ``"t_step"`` (what ``emuscl fit`` compares).
    """
    from ..deck import parse_deck
    from ..simulation import Simulation

    start = time.perf_counter()
    start_cpu = time.thread_time()
    metrics = list(metrics)
    result = {"status": "ok", "error": "", "metrics": {}, "run_file": None,
              "host": socket.gethostname(), "pid": os.getpid(), "task_time": math.nan,
              "task_cpu": math.nan, "timed_out": False}
    with tempfile.TemporaryDirectory(prefix="emuscl-case-") as tmp:
        tmp = Path(tmp)
        output = tmp / "run.nc"
        try:
            overrides = dict(overrides)
            if isinstance(files, dict):
                base_dir, moved = _materialize(files, tmp / "files")
                if moved:
                    overrides = _redirect(deck_text, overrides, moved)
            else:
                base_dir = Path(files)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", InputWarning)
                problem = parse_deck(deck_text, source, base_dir, overrides)
            sim = Simulation(problem)
            wall = time.perf_counter()
            max_wall = None if timeout is None else max(0.0, start + timeout - wall)
            # without keep_run the run file is read once and dropped: Simulation's temporary
            # file, loaded into memory, skips the canonical rewrite a kept file gets
            ds = sim.run(output if keep_run else None, progress=False, max_wall=max_wall)
            run_time = time.perf_counter() - wall
            if sim.t < problem.t_end:
                ds.close()
                result["timed_out"] = True
                raise CaseTimeout(f"the case had not ended after the case timeout of "
                                  f"{timeout:g} s (stopped at t = {sim.t:.6e} s of t_end = "
                                  f"{problem.t_end:.6e} s, step {sim.steps})")
            try:
                result["metrics"] = compute_metrics(ds, problem, metrics, run_time=run_time)
                series = list(series)
                if series:
                    result["series"] = {name: np.asarray(ds[name].values, dtype=float)
                                        for name in ["t_step"] + series}
            finally:
                ds.close()
        except Exception as exc:  # noqa: BLE001 - every failure of a case is data
            result["status"] = "failed"
            result["error"] = one_line(exc, with_type=True)
            result["metrics"] = {name: math.nan for name in metrics}
        if keep_run and output.is_file():
            result["run_file"] = output.read_bytes()
    result["task_time"] = time.perf_counter() - start
    result["task_cpu"] = time.thread_time() - start_cpu
    return result


#: The largest packed result (bytes) that :func:`run_case_packed` also pushes to the
#: client as a Dask event: a case's metrics (about 1 kB), not a kept run file. The
#: scheduler keeps the last ``distributed.admin.low-level-log-length`` events of a topic
#: (1000 by default), at most this size each.
PUSH_LIMIT = 16 * 1024


def run_case_packed(*args, push_topic: str | None = None, **kwargs) -> bytes:
    """:func:`run_case` with its result pickled (:data:`RESULT_PICKLE_PROTOCOL`): the task
    a sweep submits (the other arguments are :func:`run_case`'s).

    ``push_topic``: on a Dask worker, a result of at most :data:`PUSH_LIMIT` bytes is
    also sent to the client as an event of that topic, ``[task key, bytes]``
    (``Worker.log_event``), which arrives with the task's completion: the client then
    needs no request to the scheduler and from it to the worker to fetch it
    (:func:`emuscl.sweep.executor._fetch_as_completed`). The task's result is the same
    bytes either way; a push that fails is dropped (the client fetches the result).
    """
    data = pickle.dumps(run_case(*args, **kwargs), protocol=RESULT_PICKLE_PROTOCOL)
    if push_topic is not None and len(data) <= PUSH_LIMIT:
        _push(push_topic, data)
    return data


def _push(topic: str, data: bytes) -> None:
    """Send ``[the running task's key, data]`` to the subscribers of ``topic``, if this is
    a Dask worker's task; nothing otherwise."""
    try:
        from distributed import get_worker

        worker = get_worker()
        worker.log_event(topic, [worker.get_current_task(), data])
    except Exception:  # noqa: BLE001 - not in a worker, or an older Dask: no push
        pass


def unpack_result(data: bytes) -> dict:
    """The result dict of :func:`run_case_packed`'s bytes ``data``. The bytes come from a
    worker, as every Dask result does, and are unpickled as Dask would unpickle a dict:
    trust them as far as the cluster (docs/security.md)."""
    return pickle.loads(data)


def _materialize(files: dict, root: Path) -> tuple[Path, dict]:
    """Write ``files`` under ``root``: (the deck's directory there, {absolute name: new}).

    Relative names keep their layout (``../data/p.csv`` included: the deck directory is
    placed deep enough); absolute names are written under ``root/abs`` and returned with
    their new location, for the caller to redirect the deck paths that name them.
    """
    relative = {k: v for k, v in files.items() if not Path(k).is_absolute()}
    depth = 0
    for name in relative:
        parts = Path(os.path.normpath(name)).parts
        depth = max(depth, next((i for i, p in enumerate(parts) if p != ".."), len(parts)))
    base_dir = root.joinpath(*(["d"] * depth)) if depth else root
    base_dir.mkdir(parents=True, exist_ok=True)
    for name, data in relative.items():
        target = Path(os.path.normpath(base_dir / name))
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_bytes(data)
    moved = {}
    absolute = sorted(k for k in files if k not in relative)
    for k, name in enumerate(absolute):
        target = root / "abs" / str(k) / Path(name).name
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_bytes(files[name])
        moved[name] = str(target)
    return base_dir, moved


def _redirect(deck_text: str, overrides: dict, moved: dict) -> dict:
    """``overrides`` with the deck's absolute file names replaced by their copies."""
    out = dict(overrides)
    for path, name in _file_references(tomllib.loads(deck_text)).items():
        if name in moved and path not in out:
            out[path] = moved[name]
    for path, value in out.items():
        if isinstance(value, str) and value in moved:
            out[path] = moved[value]
    return out
