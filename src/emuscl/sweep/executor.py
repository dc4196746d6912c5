"""Running a sweep on Dask: clients, submission, faults, progress.

One task, several executors (STYLE.md): :func:`run_sweep` submits
:func:`emuscl.sweep.task.run_case` (as :func:`~emuscl.sweep.task.run_case_packed`, its
result in one bytes object), every case in one :meth:`distributed.Client.map`, to a
:class:`distributed.Client` -- an embedded
:class:`distributed.LocalCluster` (the default: one single-threaded worker process per
core), a cluster reached through ``--scheduler ADDRESS`` (e.g. a Slurm cluster started
with dask-jobqueue; a ``tls://`` one with the certificates of :func:`tls_security`) -- and
collects the cases as they finish (:func:`_fetch_as_completed`), their results pushed by
the tasks as Dask events of a topic of the sweep (:func:`_subscribe`) or, where none was
pushed (kept run files, failed tasks), fetched in the client's event loop.

Faults
------
* A case that raises is caught inside the task and comes back as ``"failed"``; the other
  cases go on.
* A worker that dies is replaced by its nanny and its case is rescheduled: tasks are
  submitted with ``retries=2``, and the embedded cluster's scheduler allows a case 2 worker
  deaths (``distributed.scheduler.allowed-failures = 2``; an external scheduler uses its own
  setting) before the case is recorded as failed (``KilledWorker``).
* A case that has not ended after the case timeout (``case_timeout``, s) stops between two
  chunks of its steps and is recorded as ``"failed"`` (``CaseTimeout: ...``); it is not
  reused from the manifest, so a re-run (with a longer timeout, say) tries it again.
* Every finished case is appended at once to ``DIR/manifest.jsonl`` (one JSON line: the
  case's key, index, overrides, status, metrics, error; flushed and fsynced); a re-run of
  the same sweep skips the cases the manifest already holds (:mod:`emuscl.sweep.manifest`).
  An interrupted sweep (Ctrl-C; ``emuscl sweep`` turns SIGTERM into the same) still
  writes ``sweep.nc``, the missing cases marked ``"skipped"``, and then re-raises
  :class:`KeyboardInterrupt` (exit code 130).
"""

from __future__ import annotations

import contextlib
import math
import os
import queue
import sys
import uuid
from pathlib import Path
from typing import Callable

from ..errors import InputError, one_line
from .manifest import Manifest
from .results import results_dataset, write_results
from .spec import Case, Sweep, load_sweep
from .task import run_case_packed, unpack_result

#: Allowed worker deaths per case on the embedded cluster (and ``retries`` of a task).
RETRIES = 2

#: The embedded cluster's dashboard: a free port, on the loopback interface only (Dask's
#: default serves it on every interface).
LOOPBACK_DASHBOARD = "127.0.0.1:0"

#: Dask settings of the embedded cluster besides :data:`RETRIES`: its periodic
#: housekeeping made slower, which on an idle cluster costs about 50 ms of CPU per second
#: in each worker and as much in this process (the scheduler and the nannies) -- CPU taken
#: from the cases on a machine with few cores. The workers' statistical profiler (the
#: dashboard's "Profile" page) is off, the event-loop health check runs every second
#: instead of every 20 ms, the system monitor (the dashboard's CPU and memory plots)
#: every 5 s instead of 0.5 s, and the memory monitors (a worker's spilling and pausing,
#: its nanny's restart of a worker past 95 % of its memory limit) every 0.5 s instead of
#: 0.1 s: a worker that grows past its limit is stopped up to 0.5 s later. The active
#: memory manager, which drops extra copies of results every 2 s (a sweep's results have
#: one copy each), is off.
EMBEDDED_CLUSTER_CONFIG = {
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.interval": "5s",
    "distributed.worker.memory.monitor-interval": "500ms",
    "distributed.scheduler.active-memory-manager.start": False,
}

#: Seconds between the embedded cluster object's updates of its metadata on the
#: scheduler (Dask's default: 1 s), which nothing in a sweep reads.
CLUSTER_SYNC_INTERVAL = 10

#: The address schemes of Dask's encrypted, authenticated connections.
TLS_PROTOCOLS = ("tls", "wss")


@contextlib.contextmanager
def local_client(workers: int | None = None, **cluster_options):
    """A :class:`distributed.Client` on an embedded :class:`distributed.LocalCluster`.

    One worker process per core by default (``workers``), one thread each, nannies that
    restart killed workers, the dashboard on a free port (no fixed 8787: several
    clusters may run at once) of the loopback interface, as the scheduler and the workers
    (docs/security.md); its scheduler allows each task :data:`RETRIES` worker deaths, and
    its housekeeping runs less often (:data:`EMBEDDED_CLUSTER_CONFIG`: Dask settings of
    this process while the client is open, as a restarted worker takes them then).
    ``cluster_options`` go to ``LocalCluster``.
    """
    import logging

    import dask
    from distributed import Client, LocalCluster

    n = workers or _cores()
    options = dict(n_workers=n, threads_per_worker=1, processes=True,
                   dashboard_address=LOOPBACK_DASHBOARD, silence_logs=logging.ERROR,
                   scheduler_sync_interval=CLUSTER_SYNC_INTERVAL)
    options.update(cluster_options)
    # set while the cluster lives: a nanny starts a worker again after a death with the
    # configuration of this process at that time
    with dask.config.set({"distributed.scheduler.allowed-failures": RETRIES,
                          **EMBEDDED_CLUSTER_CONFIG}):
        cluster = LocalCluster(**options)
        try:
            with Client(cluster) as client:
                yield client
        finally:
            cluster.close()


def tls_security(ca_file: str | None = None, cert: str | None = None,
                 key: str | None = None):
    """The :class:`distributed.security.Security` of a ``tls://`` scheduler connection.

    ``ca_file`` (the certificate authority that signed the scheduler's certificate),
    ``cert`` and ``key`` (this client's certificate and private key, PEM; ``key`` may be
    inside ``cert``); each one not given comes from the Dask configuration
    (``distributed.comm.tls.ca-file``, ``distributed.comm.tls.client.cert`` and
    ``.key``, e.g. ``DASK_DISTRIBUTED__COMM__TLS__CA_FILE``). Encryption is required.
    """
    from distributed.security import Security

    given = {"tls_ca_file": ca_file, "tls_client_cert": cert, "tls_client_key": key}
    return Security(require_encryption=True,
                    **{name: value for name, value in given.items() if value is not None})


def _is_tls(address: str) -> bool:
    scheme, separator, _ = address.partition("://")
    return bool(separator) and scheme.lower() in TLS_PROTOCOLS


def connection_security(address: str, security=None):
    """The Security to reach ``address`` with: for ``tls://``, ``security`` or else
    :func:`tls_security` from the Dask configuration, which must name a CA file and a
    client certificate; for other addresses ``security`` (None), which must not ask for
    encryption. A missing certificate is an InputError, before anything connects."""
    where = f"--scheduler {address}"
    if _is_tls(address):
        security = security if security is not None else tls_security()
        missing = [option for option, value in (("--tls-ca-file", security.tls_ca_file),
                                                 ("--tls-cert", security.tls_client_cert))
                   if not value]
        if missing:
            raise InputError(f"{where}: a TLS connection needs {' and '.join(missing)} (or "
                             "distributed.comm.tls.ca-file and .client.cert in the Dask "
                             "configuration); see docs/security.md")
    elif security is not None and getattr(security, "require_encryption", False):
        raise InputError(f"{where}: TLS certificates were given for an address without "
                         "TLS: use tls://HOST:PORT")
    return security


@contextlib.contextmanager
def remote_client(address: str, timeout: float = 10.0, security=None):
    """A :class:`distributed.Client` of the running scheduler at ``address``.

    A ``tls://`` address connects with ``security`` (default: :func:`tls_security` from
    the Dask configuration), which must name a CA file and a client certificate; other
    addresses (``tcp://``) connect without authentication or encryption.
    """
    from distributed import Client

    where = f"--scheduler {address}"
    security = connection_security(address, security)
    try:
        client = Client(address, timeout=f"{timeout}s", security=security)
    except (OSError, TimeoutError, ValueError) as exc:
        raise InputError(f"{where}: cannot connect: {one_line(exc, with_type=True)}") from None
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
              workers: int | None = None, scheduler: str | None = None, security=None,
              keep_runs: str | os.PathLike | None = None, progress: bool | None = None,
              case_timeout: float | None = None,
              on_result: Callable[[Case, dict], None] | None = None):
    """Run ``sweep`` on Dask and write ``output/sweep.nc``; returns it as a Dataset.

    The client is ``client`` if given, else one for ``scheduler`` (an address), else an
    embedded LocalCluster with ``workers`` processes (:func:`local_client`); ``security``
    (a :class:`distributed.security.Security`) goes to :func:`remote_client`. Cases the
    manifest ``output/manifest.jsonl`` holds are not run again. ``keep_runs``: a directory
    for each case's run file. ``progress``: a tqdm bar over the cases on stderr (default:
    when stderr is a terminal). ``case_timeout`` (s; default: the sweep file's
    ``case_timeout``, else none): a case that has not ended then is ``"failed"`` with the
    reason (:func:`emuscl.sweep.task.run_case`), and runs again on a re-run. ``on_result(case, result)`` is called in this process as
    each case finishes (after its manifest line is written). On KeyboardInterrupt the
    remaining cases are cancelled, ``sweep.nc`` is written with them ``"skipped"``, and the
    interrupt is re-raised.
    """
    if not isinstance(sweep, Sweep):
        sweep = load_sweep(sweep)
    if case_timeout is None:
        case_timeout = sweep.case_timeout
    if client is None and scheduler:
        security = connection_security(scheduler, security)  # before anything is written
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
                client = stack.enter_context(remote_client(scheduler, security=security)
                                             if scheduler else local_client(workers))
            try:
                _execute(client, sweep, todo, records, manifest, keep, progress, on_result,
                         case_timeout)
            except BaseException:  # interrupted (or the cluster went away): keep what is done
                manifest.close()
                _add_recorded(sweep, records, Manifest(manifest.path))
                write_results(results_dataset(sweep, records), output / "sweep.nc")
                raise
    ds = results_dataset(sweep, records)
    write_results(ds, output / "sweep.nc")
    return ds


def _add_recorded(sweep: Sweep, records: dict[int, dict], manifest: Manifest) -> None:
    """Add to ``records`` the finished cases that ``manifest`` (read back from its file)
    holds and ``records`` does not: a signal can land after a case's line is written and
    before it reaches ``records``, and ``sweep.nc`` must list what the manifest lists."""
    for case in sweep.cases:
        if case.index not in records:
            record = manifest.done(case)
            if record is not None:
                records[case.index] = record


def _execute(client, sweep, todo, records, manifest, keep, progress, on_result, case_timeout):
    """Submit ``todo`` to ``client`` and record the results as they arrive."""
    if progress is None:
        progress = sys.stderr.isatty()
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(sweep.cases), initial=len(sweep.cases) - len(todo),
                   unit="case", desc="emuscl sweep", file=sys.stderr)
    names = sweep.metric_names
    pending = set()
    # the results come as events of this topic with the tasks' completion (kept run files,
    # too large for an event, are fetched): subscribed before the tasks are submitted
    topic = None if keep is not None else f"emuscl-sweep-{uuid.uuid4().hex}"
    pushed = _subscribe(client, topic) if topic is not None else None
    try:
        # one graph for all the cases, in their order: one message to the scheduler
        submitted = client.map(run_case_packed, [sweep.deck_text] * len(todo),
                               [sweep.files] * len(todo), [case.overrides for case in todo],
                               [names] * len(todo), source=sweep.deck_source,
                               keep_run=keep is not None, timeout=case_timeout, pure=False,
                               retries=RETRIES, push_topic=topic)
        futures = dict(zip(submitted, todo))
        pending.update(submitted)
        finished = _fetch_as_completed(client, submitted, pushed)
        for _ in submitted:
            future, data, error = finished.get()
            case = futures[future]
            pending.discard(future)
            transient = False
            try:
                if error is not None:
                    raise error
                result = unpack_result(data)
            except Exception as exc:  # KilledWorker, a lost scheduler, ...
                result = {"status": "failed", "error": one_line(exc, with_type=True),
                          "metrics": {n: math.nan for n in names}, "run_file": None}
                transient = True
            run_file = result.pop("run_file", None)
            if keep is not None and run_file is not None:
                write_atomic(_kept_path(keep, sweep, case), run_file)
            record = case_record(case, result, names, transient)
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
        if topic is not None:
            pushed.clear()
            with contextlib.suppress(Exception):  # a client already closed
                client.unsubscribe_topic(topic)
        if bar is not None:
            bar.close()


def _subscribe(client, topic: str) -> dict:
    """Subscribe ``client`` to the results that :func:`run_case_packed` pushes as events
    of ``topic``; returns the dict (task key: result bytes) the event loop fills."""
    pushed = {}

    def take(event) -> None:
        key, data = event[1]
        pushed[key] = data

    client.subscribe_topic(topic, take)
    return pushed


def _fetch_as_completed(client, futures, pushed: dict | None = None) -> queue.SimpleQueue:
    """A queue that receives ``(future, result, None)`` or ``(future, None, exception)``
    for each of ``futures`` as it finishes, the future then released: this thread only
    wakes to take each one, where :class:`distributed.as_completed` wakes it ten times a
    second and ``Future.result`` is one more round trip to the event loop per case.

    A finished future whose result the task pushed (``pushed``, :func:`_subscribe`: the
    event arrives before the completion) is taken from there, in Dask's callback thread
    (``Future.add_done_callback``); every other one -- no ``pushed``, a result too large
    to push, a failed or cancelled task -- is fetched in the client's event loop
    (``Client.gather``: a request to the scheduler, and from it to the worker)."""
    finished = queue.SimpleQueue()
    if pushed is None:
        for future in futures:
            client.loop.add_callback(_fetch, client, future, finished.put)
        return finished

    def done(future) -> None:
        data = pushed.pop(future.key, None)
        if data is not None and future.status == "finished":
            finished.put((future, data, None))
            with contextlib.suppress(Exception):  # a client already closed
                future.release()
        else:
            client.loop.add_callback(_fetch, client, future, finished.put)

    for future in futures:
        future.add_done_callback(done)
    return finished


async def _fetch(client, future, put) -> None:
    """Wait for ``future``, fetch its result and release it; ``put`` the outcome."""
    try:
        outcome = (future, await client.gather(future, asynchronous=True), None)
    except BaseException as exc:  # noqa: BLE001 - raised again in the sweep's thread
        outcome = (future, None, exc)
    future.release()
    put(outcome)


def case_record(case: Case, result: dict, names, transient: bool = False) -> dict:
    """The manifest record of ``case`` from its task's ``result`` (metrics ``names``);
    ``transient``: lost with its worker (a timed-out case is transient too)."""
    return {"key": case.key, "index": case.index,
            "overrides": [[k, v] for k, v in case.overrides.items()],
            "status": result["status"], "error": result["error"],
            "metrics": {n: result["metrics"].get(n, math.nan) for n in names},
            "transient": transient or bool(result.get("timed_out"))}


def _kept_path(keep: Path, sweep: Sweep, case: Case) -> Path:
    width = max(4, len(str(len(sweep.cases) - 1)))
    return keep / f"case_{case.index:0{width}d}.nc"


def write_atomic(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file beside it and a rename (an
    OSError propagates)."""
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_bytes(data)
    os.replace(tmp, path)
