"""Running a sweep on Dask: clients, submission, faults, progress.

One task, several executors (STYLE.md): :func:`run_sweep` submits
:func:`emuscl.sweep.task.run_case` to a :class:`distributed.Client` -- an embedded
:class:`distributed.LocalCluster` (the default: one single-threaded worker process per
core), a cluster reached through ``--scheduler ADDRESS`` (e.g. a Slurm cluster started
with dask-jobqueue) -- and collects the cases as they finish.

Faults
------
* A case that raises is caught inside the task and comes back as ``"failed"``; the other
  cases go on.
* A worker that dies is replaced by its nanny and its case is rescheduled: tasks are
  submitted with ``retries=2``, and the embedded cluster's scheduler allows a case 2 worker
  deaths (``distributed.scheduler.allowed-failures = 2``; an external scheduler uses its own
  setting) before the case is recorded as failed (``KilledWorker``).
* Every finished case is appended at once to ``DIR/manifest.jsonl`` (one JSON line: the
  case's key, index, overrides, status, metrics, error; flushed and fsynced); a re-run of
  the same sweep skips the cases the manifest already holds (:mod:`emuscl.sweep.manifest`).
  An interrupted sweep (Ctrl-C) still writes ``sweep.nc``, the missing cases marked
  ``"skipped"``, and then re-raises :class:`KeyboardInterrupt` (exit code 130).
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
from pathlib import Path
from typing import Callable

from ..errors import InputError, one_line
from .manifest import Manifest
from .results import results_dataset, write_results
from .spec import Case, Sweep, load_sweep
from .task import run_case

#: Allowed worker deaths per case on the embedded cluster (and ``retries`` of a task).
RETRIES = 2


@contextlib.contextmanager
def local_client(workers: int | None = None, **cluster_options):
    """A :class:`distributed.Client` on an embedded :class:`distributed.LocalCluster`.

    One worker process per core by default (``workers``), one thread each, nannies that
    restart killed workers, the HTTP server on a free port (no fixed 8787: several
    clusters may run at once); its scheduler allows each task
    :data:`RETRIES` worker deaths. ``cluster_options`` go to ``LocalCluster``.
    """
    import logging

    import dask
    from distributed import Client, LocalCluster

    n = workers or _cores()
    options = dict(n_workers=n, threads_per_worker=1, processes=True,
                   dashboard_address=":0", silence_logs=logging.ERROR)
    options.update(cluster_options)
    with dask.config.set({"distributed.scheduler.allowed-failures": RETRIES}):
        cluster = LocalCluster(**options)
    try:
        with Client(cluster) as client:
            yield client
    finally:
        cluster.close()


@contextlib.contextmanager
def remote_client(address: str, timeout: float = 10.0):
    """A :class:`distributed.Client` of the running scheduler at ``address``."""
    from distributed import Client

    try:
        client = Client(address, timeout=f"{timeout}s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise InputError(f"--scheduler {address}: cannot connect: {one_line(exc, with_type=True)}") from None
    if not client.scheduler_info().get("workers"):
        print(f"emuscl sweep: the scheduler at {address} has no workers yet; the cases wait "
              "for them", file=sys.stderr)
    try:
        yield client
    finally:
        client.close()


def _cores() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def run_sweep(sweep: Sweep | str | os.PathLike, output: str | os.PathLike, *, client=None,
              workers: int | None = None, scheduler: str | None = None,
              keep_runs: str | os.PathLike | None = None, progress: bool | None = None,
              on_result: Callable[[Case, dict], None] | None = None):
    """Run ``sweep`` on Dask and write ``output/sweep.nc``; returns it as a Dataset.

    The client is ``client`` if given, else one for ``scheduler`` (an address), else an
    embedded LocalCluster with ``workers`` processes (:func:`local_client`). Cases the
    manifest ``output/manifest.jsonl`` holds are not run again. ``keep_runs``: a directory
    for each case's run file. ``progress``: a tqdm bar over the cases on stderr (default:
    when stderr is a terminal). ``on_result(case, result)`` is called in this process as
    each case finishes (after its manifest line is written). On KeyboardInterrupt the
    remaining cases are cancelled, ``sweep.nc`` is written with them ``"skipped"``, and the
    interrupt is re-raised.
    """
    if not isinstance(sweep, Sweep):
        sweep = load_sweep(sweep)
    output = Path(output)
    keep = Path(keep_runs) if keep_runs is not None else None
    for folder, what in ((output, "-o"), (keep, "--keep-runs")):
        if folder is not None:
            try:
                folder.mkdir(parents=True, exist_ok=True)
            except OSError as exc:
                raise InputError(f"{folder}: {what}: cannot create the directory: "
                                 f"{exc.strerror or exc}") from None
    manifest = Manifest(output / "manifest.jsonl")
    records: dict[int, dict] = {}
    todo: list[Case] = []
    for case in sweep.cases:
        record = manifest.done(case)
        if record is not None and (keep is None or _kept_path(keep, sweep, case).is_file()):
            records[case.index] = record
        else:
            todo.append(case)
    with contextlib.ExitStack() as stack:
        stack.callback(manifest.close)
        if todo:
            if client is None:
                client = stack.enter_context(remote_client(scheduler) if scheduler else
                                             local_client(workers))
            try:
                _execute(client, sweep, todo, records, manifest, keep, progress, on_result)
            except BaseException:  # interrupted (or the cluster went away): keep what is done
                write_results(results_dataset(sweep, records), output / "sweep.nc")
                raise
    ds = results_dataset(sweep, records)
    write_results(ds, output / "sweep.nc")
    return ds


def _execute(client, sweep, todo, records, manifest, keep, progress, on_result):
    """Submit ``todo`` to ``client`` and record the results as they arrive."""
    from distributed import as_completed

    if progress is None:
        progress = sys.stderr.isatty()
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(sweep.cases), initial=len(sweep.cases) - len(todo),
                   unit="case", desc="emuscl sweep", file=sys.stderr)
    names = sweep.metric_names
    futures = {}
    pending = set()
    try:
        for case in todo:
            future = client.submit(run_case, sweep.deck_text, sweep.files, case.overrides,
                                   names, source=sweep.deck_source, keep_run=keep is not None,
                                   pure=False, retries=RETRIES)
            futures[future] = case
            pending.add(future)
        for future in as_completed(list(futures)):
            case = futures[future]
            pending.discard(future)
            transient = False
            try:
                result = future.result()
            except Exception as exc:  # KilledWorker, a lost scheduler, ...
                result = {"status": "failed", "error": one_line(exc, with_type=True),
                          "metrics": {n: math.nan for n in names}, "run_file": None}
                transient = True
            future.release()
            run_file = result.pop("run_file", None)
            if keep is not None and run_file is not None:
                _write_atomic(_kept_path(keep, sweep, case), run_file)
            record = {"key": case.key, "index": case.index,
                      "overrides": [[k, v] for k, v in case.overrides.items()],
                      "status": result["status"], "error": result["error"],
                      "metrics": {n: result["metrics"].get(n, math.nan) for n in names},
                      "transient": transient}
            manifest.append(record)
            records[case.index] = record
            if bar is not None:
                bar.update(1)
                bar.set_postfix(failed=sum(r["status"] != "ok" for r in records.values()))
            if on_result is not None:
                on_result(case, result)
    finally:
        if pending:
            client.cancel(list(pending))
        if bar is not None:
            bar.close()


def _kept_path(keep: Path, sweep: Sweep, case: Case) -> Path:
    width = max(4, len(str(len(sweep.cases) - 1)))
    return keep / f"case_{case.index:0{width}d}.nc"


def _write_atomic(path: Path, data: bytes) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_bytes(data)
    os.replace(tmp, path)
