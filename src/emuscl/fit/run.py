"""Running a fit on Dask: the search's batches as sweep cases, the misfit, the outputs.

Each point the search (:mod:`emuscl.fit.search`) asks for is one call of the sweep's task
:func:`emuscl.sweep.task.run_case` (the deck text and its files sent by content, the
point's overrides), submitted to the sweep's clients (:func:`emuscl.sweep.local_client`,
:func:`emuscl.sweep.remote_client`) with the sweep's retries; the task returns the probe's
history and the misfit is computed here (:func:`emuscl.traces.misfit`). Every finished
run is appended to the sweep's ``DIR/manifest.jsonl`` (:class:`emuscl.sweep.Manifest`),
keyed by the deck, the overrides and the target, so a re-run of an interrupted fit replays
the finished runs from it and goes on with the same points. A run that fails (or is lost
with its worker) is a bad point, misfit ``inf``.

Outputs in DIR: ``fit.json`` (``parameters``, ``misfit``, ``runs``, ``history``, ...),
``fit.nc`` (the best point run once more, with its full run file), ``fit.png`` (the trace
and the best run); when every run failed, ``misfit`` is null and there is no ``fit.nc``.
"""

from __future__ import annotations

import contextlib
import errno
import json
import math
import os
import sys
import time
from pathlib import Path

from ..errors import InputError, OutputError, one_line
from ..sweep.executor import (
    RETRIES, connection_security, local_client, remote_client, write_atomic,
)
from ..sweep.manifest import Manifest
from ..sweep.spec import Case
from ..sweep.task import run_case
from ..traces import QUANTITIES, Trace, arrival_time, misfit
from .search import minimize
from .spec import Fit, load_fit


def run_fit(fit: Fit | str | os.PathLike, output: str | os.PathLike, *, client=None,
            workers: int | None = None, scheduler: str | None = None, security=None,
            case_timeout: float | None = None, progress: bool | None = None) -> dict:
    """Fit ``fit`` on Dask and write ``output/fit.json``, ``fit.nc`` and ``fit.png``;
    returns the content of ``fit.json``.

    The client is ``client`` if given, else one for ``scheduler``, else an embedded
    LocalCluster with ``workers`` processes (default: the fit file's ``workers``). It is
    started only when a run is not in the manifest already. ``progress``: a tqdm bar on
    stderr (default: when stderr is a terminal). ``security`` (a
    :class:`distributed.security.Security`) is the ``tls://`` connection's, as for
    :func:`emuscl.sweep.run_sweep`. ``case_timeout`` (s; default: the fit file's
    ``[fit] case_timeout``, else none): a run that has not ended then is a failed run, a
    bad point of the search (misfit inf), tried again when the fit is resumed. On
    KeyboardInterrupt, ``fit.json`` is
    written with what is done (``"stop": "interrupted"``) and the interrupt re-raised.
    """
    if not isinstance(fit, Fit):
        fit = load_fit(fit)
    if case_timeout is None:
        case_timeout = fit.case_timeout
    if scheduler:
        security = connection_security(scheduler, security)  # before anything is written
    output = Path(output)
    try:
        output.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"{output}: -o: cannot create the directory: "
                         f"{exc.strerror or exc}") from None
    wall = time.perf_counter()
    series = f"probe_{fit.probe}_{fit.quantity}"
    state = {"records": [], "ran": 0, "replayed": 0}
    with contextlib.ExitStack() as stack:
        manifest = Manifest(output / "manifest.jsonl")
        stack.callback(manifest.close)
        clients = []

        def get_client():
            if client is not None:
                return client
            if not clients:
                clients.append(stack.enter_context(
                    remote_client(scheduler, security=security) if scheduler else
                    local_client(workers or fit.workers)))
            return clients[0]

        bar = _progress_bar(fit, progress)
        if bar is not None:
            stack.callback(bar.close)

        def evaluate(points):
            return _evaluate(fit, points, series, manifest, get_client, state, bar,
                             case_timeout)

        try:
            found = minimize(evaluate, len(fit.parameters), max_runs=fit.max_runs,
                             initial=fit.initial_runs, seed=fit.seed,
                             tolerance=fit.tolerance)
        except KeyboardInterrupt:
            _write_json(output, _summary(fit, state, None, "interrupted", wall))
            raise
        summary = _summary(fit, state, found, found.stop, wall)
        final = {}
        if math.isfinite(found.misfit):
            final = get_client().submit(run_case, fit.deck_text, fit.files,
                                        fit.overrides(found.point), [],
                                        source=fit.deck_source, keep_run=True,
                                        timeout=case_timeout, pure=False,
                                        retries=RETRIES).result()
    if final.get("run_file"):
        _write_atomic(output / "fit.nc", final["run_file"])
        summary["files"]["run"] = "fit.nc"
        try:
            _figure(fit, output / "fit.nc", output / "fit.png")
            summary["files"]["figure"] = "fit.png"
        except InputError as exc:
            summary["figure_error"] = str(exc)
    summary["wall_time"] = time.perf_counter() - wall
    _write_json(output, summary)
    return summary


def _progress_bar(fit, progress):
    if progress is None:
        progress = sys.stderr.isatty()
    if not progress:
        return None
    from tqdm import tqdm

    return tqdm(total=fit.max_runs, unit="run", desc="emuscl fit", file=sys.stderr)


def _evaluate(fit, points, series, manifest, get_client, state, bar, case_timeout=None):
    """The misfits of a batch of unit-cube points: from the manifest, else run on Dask.
    The batch's records join the history in the order of the points, whatever the order
    the runs finish in (the manifest gets them as they finish)."""
    from distributed import as_completed

    values = [math.inf] * len(points)
    done: dict[int, tuple] = {}
    futures = {}
    first = len(state["records"])
    for j, point in enumerate(points):
        overrides = fit.overrides(point)
        case = Case(index=first + j, position=(), overrides=overrides, labels={},
                    key=fit.case_key(overrides))
        record = manifest.done(case)
        if record is not None:
            values[j] = _stored(record["metrics"].get("misfit"))
            done[j] = (record, True)
            _tick(bar, values[j])
            continue
        future = get_client().submit(run_case, fit.deck_text, fit.files, overrides, [],
                                     source=fit.deck_source, series=[series],
                                     timeout=case_timeout, pure=False, retries=RETRIES)
        futures[future] = (j, case)
    pending = set(futures)
    try:
        for future in as_completed(list(futures)) if futures else ():
            j, case = futures[future]
            pending.discard(future)
            try:
                result = future.result()
                transient = bool(result.get("timed_out", False))
            except Exception as exc:  # KilledWorker, a lost scheduler, ...
                result = {"status": "failed", "error": one_line(exc, with_type=True)}
                transient = True
            future.release()
            value = math.inf
            if result["status"] == "ok":
                data = result["series"]
                value = _misfit(fit, Trace(data["t_step"], data[series]))
            values[j] = value
            record = {"key": case.key, "index": case.index,
                      "overrides": [[k, v] for k, v in case.overrides.items()],
                      "status": result["status"], "error": result.get("error", ""),
                      "metrics": {"misfit": value}, "transient": transient}
            done[j] = (record, False)  # first: a signal in append must not drop a finished run
            manifest.append(record)
            _tick(bar, value)
    finally:
        if pending:
            get_client().cancel(list(pending))
        for j in sorted(done):
            record, replayed = done[j]
            _keep(state, fit, points[j], values[j], record, replayed)
    return values


def _misfit(fit: Fit, run: Trace) -> float:
    shift = fit.shift
    if shift == "auto":
        shift = arrival_time(fit.trace) - arrival_time(run)
        if not math.isfinite(shift):
            return math.inf
    return misfit(run, fit.trace, fit.window, shift)


def _stored(value) -> float:
    return math.inf if value is None or not math.isfinite(float(value)) else float(value)


def _keep(state, fit, point, value, record, replayed):
    state["records"].append({
        "run": len(state["records"]),
        "parameters": {p.name: p.value(x) for p, x in zip(fit.parameters, point)},
        "misfit": value if math.isfinite(value) else None,
        "status": record["status"], "error": record.get("error", ""),
        "replayed": replayed,
    })
    state["replayed" if replayed else "ran"] += 1


def _tick(bar, value):
    if bar is not None:
        bar.update(1)
        best = min(value, getattr(bar, "best_misfit", math.inf))
        bar.best_misfit = best
        if math.isfinite(best):
            bar.set_postfix(best=f"{best:.4g}")


def _summary(fit, state, found, stop, wall) -> dict:
    from ..sweep.results import parameter_units

    records = state["records"]
    good = [r for r in records if r["misfit"] is not None]
    if found is not None and math.isfinite(found.misfit):
        parameters = {p.name: p.value(x) for p, x in zip(fit.parameters, found.point)}
        value = found.misfit
    elif good:
        best = min(good, key=lambda r: r["misfit"])
        parameters, value = best["parameters"], best["misfit"]
    else:
        parameters, value = {p.name: None for p in fit.parameters}, None
    return {
        "parameters": parameters,
        "misfit": value,
        "runs": len(records),
        "history": records,
        "stop": stop,
        "replayed": state["replayed"],
        "failed": sum(r["status"] != "ok" for r in records),
        "units": {"misfit": QUANTITIES[fit.quantity][0],
                  **{p.name: parameter_units(p.path) for p in fit.parameters}},
        "bounds": {p.name: [p.low, p.high] for p in fit.parameters},
        "paths": {p.name: p.path for p in fit.parameters},
        "target": {"file": fit.trace.source, "probe": fit.probe, "quantity": fit.quantity,
                   "window": list(fit.window) if fit.window else None, "shift": fit.shift},
        "search": {"method": "latin hypercube, then parallel compass search",
                   "max_runs": fit.max_runs, "initial_runs": fit.initial_runs,
                   "seed": fit.seed, "tolerance": fit.tolerance,
                   "last_step": None if found is None else found.step},
        "files": {"manifest": "manifest.jsonl"},
        "wall_time": time.perf_counter() - wall,
    }


def _write_json(output: Path, summary: dict) -> None:
    _write_atomic(output / "fit.json", (json.dumps(summary, indent=2) + "\n").encode())


def _write_atomic(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file; OutputError if that fails."""
    try:
        write_atomic(path, data)
    except OSError as exc:
        raise OutputError(f"{path}: cannot write ({errno.errorcode.get(exc.errno, '?')}: "
                          f"{exc.strerror or exc})") from None


def _figure(fit: Fit, run_path: Path, png: Path) -> None:
    from ..output import open_run
    from ..plot import comparison, save
    from ..plot.style import _pyplot
    from ..traces import compare, probe_history

    ds = open_run(str(run_path))
    try:
        run = probe_history(ds, fit.probe, fit.quantity, str(run_path))
    finally:
        ds.close()
    result = compare(run, fit.trace, fit.shift)
    best = misfit(run, fit.trace, fit.window, result.shift)
    fig = comparison(run, fit.trace, result, quantity=fit.quantity, probe=fit.probe,
                     title=fit.title, window=fit.window,
                     run_label=f"best run (misfit {best:.3g} {QUANTITIES[fit.quantity][0]})")
    try:
        save(fig, png)
    finally:
        _pyplot().close(fig)
