"""Sweep scaling: a 10-case sweep of the flyer-plate deck on 1 and 2 Dask workers.

The sweep is examples/sweep_plate_thickness.toml's (its base deck
examples/sweep_flyer_plate_deck.toml, its metrics, zip mode) with ``--cases`` plate
thicknesses (default 10: 10 mm to 28 mm in steps of 2 mm, the plate's cells with them,
0.25 mm cells as in the example). Measured through :func:`emuscl.sweep.run_sweep` (the
code path of ``emuscl sweep``) on embedded LocalClusters (:func:`emuscl.sweep.local_client`)
against a plain loop of :func:`emuscl.sweep.run_case` in this process that also does
run_sweep's bookkeeping (a manifest line per case, ``sweep.nc`` at the end), so that only
Dask differs:

* cases per second of the loop, of 1 worker and of 2 workers, and the ratio of 2 workers
  to 1 (issue 18's target: at least 1.7);
* the Dask overhead per case: (1 worker's wall time - the loop's) / cases (target: under
  20 ms), and the part of it outside the tasks ((1 worker's wall time - the sum of the
  tasks' own ``task_time``) / cases: submission, scheduling, transfers, the manifest and
  the results file);
* Dask's own overhead in CPU time, which other jobs on the machine disturb far less than
  the wall times: this process's CPU time (the client, the embedded scheduler and nanny)
  beyond the loop's bookkeeping, plus the worker's beyond the tasks' own ``task_cpu``,
  per case (the median of the rounds), with these two parts; and the tasks' own CPU time
  in the worker and in the loop, apart.

Cluster start-up and Numba's cache loading are outside the timings: each cluster is
started and every worker runs one case before its sweep is timed, and it is closed
after it (an idle cluster's housekeeping would count in the next measurement's CPU
time). The loop, 1 worker and 2 workers are timed in turn, ``--repeat`` rounds (default
3), each sweep into a fresh output directory; the best wall time of each is kept. On a
machine shared with other jobs the 2-worker ratio needs both cores free: the load
average is printed and written with the results.

    python benchmarks/sweep_scaling.py            # 10 cases, best of 3
    python benchmarks/sweep_scaling.py --quick    # 2 cases, once, nothing written (smoke)

Prints a table and a one-line summary (the line starting ``sweep_scaling:``) and writes
the Markdown to ``benchmarks/results/sweep_scaling.md`` (not with ``--quick`` unless
``--output`` is given; ``docs/performance.md`` includes it, benchmarks/bench_scheme.py).
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import resource
import statistics
import sys
import tempfile
import time
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "sweep_plate_thickness.toml"
RESULTS = ROOT / "benchmarks" / "results" / "sweep_scaling.md"

CASES = 10
QUICK_CASES = 2
THICKNESS_0 = 0.010  # m, the thinnest plate (the example's)
THICKNESS_STEP = 0.002  # m
CELL_SIZE = 0.25e-3  # m, the example's cells
TARGET_RATIO = 1.7  # 2 workers over 1, cases per second
TARGET_OVERHEAD = 0.020  # s per case, 1 worker against the plain loop


def sweep_text(cases: int) -> str:
    """The sweep file: the example's base deck and metrics, ``cases`` thicknesses."""
    spec = tomllib.loads(EXAMPLE.read_text(encoding="utf-8"))
    thickness = [round(THICKNESS_0 + k * THICKNESS_STEP, 6) for k in range(cases)]
    cells = [round(t / CELL_SIZE) for t in thickness]
    base = (EXAMPLE.parent / spec["base"]).as_posix()
    metrics = ", ".join(f'"{m}"' for m in spec["metrics"])
    return (f'base = "{base}"\nmode = "zip"\nprobe = "{spec["probe"]}"\n'
            f"metrics = [{metrics}]\n\n"
            f'[[parameters]]\nname = "thickness"\npath = "layers[1].x[1]"\n'
            f"values = {thickness!r}\n\n"
            f'[[parameters]]\nname = "plate_cells"\npath = "layers[1].cells"\n'
            f"values = {cells!r}\n")


def load(cases: int):
    from emuscl import sweep as sw

    return sw.parse_sweep(sweep_text(cases), "sweep_scaling.toml", EXAMPLE.parent)


def _check(result: dict) -> None:
    if result["status"] != "ok":
        raise SystemExit(f"sweep_scaling: a case failed: {result['error']}")


def time_loop(sweep, scratch: Path) -> dict:
    """The cases one after another in this process, with run_sweep's own bookkeeping
    (each case's manifest line, ``sweep.nc`` at the end) so that only Dask differs:
    wall time, this thread's CPU time, and the sums of the tasks' ``task_time`` and
    ``task_cpu``."""
    from emuscl import sweep as sw
    from emuscl.sweep.executor import case_record

    out = Path(tempfile.mkdtemp(dir=scratch, prefix="loop-"))
    manifest = sw.Manifest(out / "manifest.jsonl")
    records, results = {}, []
    start, start_cpu = time.perf_counter(), time.thread_time()
    try:
        for case in sweep.cases:
            result = sw.run_case(sweep.deck_text, sweep.files, case.overrides,
                                 sweep.metric_names, source=sweep.deck_source)
            _check(result)
            results.append(result)
            records[case.index] = case_record(case, result, sweep.metric_names)
            manifest.append(records[case.index])
    finally:
        manifest.close()
    sw.write_results(sw.results_dataset(sweep, records), out / "sweep.nc")
    return {"wall": time.perf_counter() - start, "cpu": time.thread_time() - start_cpu,
            **_task_sums(results)}


def _task_sums(results: list[dict]) -> dict:
    return {"task_time": sum(r["task_time"] for r in results),
            "task_cpu": sum(r["task_cpu"] for r in results)}


def _process_cpu() -> float:
    """This process's CPU time, all threads (s)."""
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def _workers_cpu(client) -> float:
    """The CPU time of the client's worker processes, summed (s)."""
    return sum(client.run(_process_cpu).values())


def time_dask(client, sweep, scratch: Path) -> dict:
    """One sweep through run_sweep: its wall time, the CPU time of this process (the
    client, the embedded scheduler and nannies, the manifest and ``sweep.nc``) and of the
    workers, and the sums of the tasks' own times."""
    from emuscl import sweep as sw

    results = []
    out = Path(tempfile.mkdtemp(dir=scratch, prefix="out-"))
    workers_start = _workers_cpu(client)
    start, start_cpu = time.perf_counter(), _process_cpu()
    ds = sw.run_sweep(sweep, out, client=client, progress=False,
                      on_result=lambda case, result: results.append(result))
    wall, client_cpu = time.perf_counter() - start, _process_cpu() - start_cpu
    workers_cpu = _workers_cpu(client) - workers_start
    failed = [s for s in ds["status"].values.ravel() if s != "ok"]
    if failed:
        raise SystemExit(f"sweep_scaling: {len(failed)} case(s) failed: "
                         f"{ds['error'].values.ravel()[0]}")
    return {"wall": wall, "client_cpu": client_cpu, "workers_cpu": workers_cpu,
            **_task_sums(results)}


def warm(client, sweep, workers: int) -> None:
    """Every worker runs one case (imports, Numba's cache) before anything is timed."""
    from emuscl import sweep as sw

    client.wait_for_workers(workers, timeout=180)
    case = sweep.cases[0]
    for result in client.run(sw.run_case, sweep.deck_text, sweep.files, case.overrides,
                             sweep.metric_names, source=sweep.deck_source).values():
        _check(result)


def _load() -> str:
    try:
        return "{:.2f} {:.2f} {:.2f}".format(*os.getloadavg())
    except OSError:  # pragma: no cover
        return "n/a"


def timed_on_cluster(workers: int, sweep, scratch: Path) -> dict:
    """A sweep on a fresh embedded cluster of ``workers``, warmed first (its start-up
    untimed); the cluster is closed before the next measurement, so that its idle
    housekeeping is not counted in another one's CPU time."""
    from emuscl import sweep as sw

    with sw.local_client(workers) as client:
        warm(client, sweep, workers)
        return time_dask(client, sweep, scratch)


def _bookkeeping_cpu(loop: dict) -> float:
    """The loop's CPU time outside run_case: the manifest lines and sweep.nc (s)."""
    return loop["cpu"] - loop["task_cpu"]


def _median(values) -> float:
    return statistics.median(values)


def measure(cases: int, repeat: int, log=print) -> dict:
    sweep = load(cases)
    load_start = _load()
    rounds, details = [], []
    with tempfile.TemporaryDirectory(prefix="sweep-scaling-") as tmp:
        # Numba's disk cache for the workers, and this process's first sweep.nc
        time_loop(load(1), Path(tmp))
        for k in range(repeat):
            loop = time_loop(sweep, Path(tmp))
            one = timed_on_cluster(1, sweep, Path(tmp))
            two = timed_on_cluster(2, sweep, Path(tmp))
            rounds.append((loop["wall"], one["wall"], two["wall"]))
            details.append({"loop": loop, "one": one, "two": two})
            log(f"  round {k + 1}: loop {loop['wall']:.3f} s, 1 worker {one['wall']:.3f} s, "
                f"2 workers {two['wall']:.3f} s (load {_load()})")
    best_loop = min(d["loop"]["wall"] for d in details)
    best_one = min(details, key=lambda d: d["one"]["wall"])["one"]
    best_two = min(d["two"]["wall"] for d in details)
    per_case = {
        # Dask's own CPU time: this process's beyond the bookkeeping the loop also did,
        # and the worker's beyond its tasks (the tasks' CPU time is compared apart: it
        # varies from run to run by more than Dask's share under load)
        "cpu_overhead": _median((d["one"]["client_cpu"] - _bookkeeping_cpu(d["loop"])
                                 + d["one"]["workers_cpu"] - d["one"]["task_cpu"]) / cases
                                for d in details),
        "client_cpu": _median((d["one"]["client_cpu"] - _bookkeeping_cpu(d["loop"])) / cases
                              for d in details),
        "worker_outside_cpu": _median((d["one"]["workers_cpu"] - d["one"]["task_cpu"])
                                      / cases for d in details),
        "task_cpu_loop": _median(d["loop"]["task_cpu"] / cases for d in details),
        "task_cpu_one": _median(d["one"]["task_cpu"] / cases for d in details),
        "bookkeeping": _median((d["loop"]["wall"] - d["loop"]["task_time"]) / cases
                               for d in details),
    }
    return {"cases": cases, "repeat": repeat, "loop": best_loop, "one": best_one["wall"],
            "two": best_two, "inside_one": best_one["task_time"], "rounds": rounds,
            "ratio": best_one["wall"] / best_two,
            "overhead": (best_one["wall"] - best_loop) / cases,
            "outside_tasks": (best_one["wall"] - best_one["task_time"]) / cases,
            **per_case, "details": details,
            "load_start": load_start, "load_end": _load(),
            "date": datetime.date.today().isoformat(),
            "machine": f"{platform.python_version()}, {os.cpu_count()} cores"}


QUIET_LOAD = 1.0  # a load average above this shares the two cores with other jobs


def quiet(r: dict) -> bool:
    """Whether the machine was quiet enough for the 2-worker ratio (load at start and end)."""
    try:
        return max(float(r[k].split()[0]) for k in ("load_start", "load_end")) < QUIET_LOAD
    except (ValueError, IndexError):  # pragma: no cover - no load average
        return False


def summary(r: dict) -> str:
    """The one-line summary."""
    ratio_met = "met" if r["ratio"] >= TARGET_RATIO else "not met"
    over_met = "met" if 0.0 <= r["overhead"] < TARGET_OVERHEAD else (
        "not met" if r["overhead"] >= TARGET_OVERHEAD else "not measurable (negative)")
    if not quiet(r):
        ratio_met += f", but under load (above {QUIET_LOAD:g}): re-run on a quiet machine"
    return (f"sweep_scaling: {r['cases']} cases: loop {r['cases'] / r['loop']:.2f}, 1 worker "
            f"{r['cases'] / r['one']:.2f}, 2 workers {r['cases'] / r['two']:.2f} cases/s; "
            f"2/1 workers {r['ratio']:.2f} (target >= {TARGET_RATIO:g}: {ratio_met}); Dask "
            f"overhead {1e3 * r['overhead']:+.1f} ms/case vs the loop (target < "
            f"{1e3 * TARGET_OVERHEAD:g}: {over_met}), {1e3 * r['outside_tasks']:.1f} ms/case "
            f"outside the tasks{_cpu_summary(r)}; load {r['load_start']} -> {r['load_end']}")


def _cpu_summary(r: dict) -> str:
    """The overhead in CPU time, which other jobs on the machine disturb less."""
    if "cpu_overhead" not in r:
        return ""
    met = "met" if r["cpu_overhead"] < TARGET_OVERHEAD else "not met"
    return (f", in CPU time {1e3 * r['cpu_overhead']:+.1f} ms/case (target < "
            f"{1e3 * TARGET_OVERHEAD:g}: {met}; this process beyond the bookkeeping "
            f"{1e3 * r['client_cpu']:.1f}, the worker beyond the tasks "
            f"{1e3 * r['worker_outside_cpu']:.1f}; a task {1e3 * r['task_cpu_one']:.1f} in "
            f"the worker, {1e3 * r['task_cpu_loop']:.1f} in the loop)")


def markdown(r: dict) -> str:
    n = r["cases"]
    cpu = "" if "cpu_overhead" not in r else (
        f"; in CPU time {1e3 * r['cpu_overhead']:+.1f} ms/case")
    loop_note = "" if "bookkeeping" not in r else (
        f"{1e3 * r['bookkeeping']:.1f} ms/case outside run_case (the manifest, sweep.nc)")
    rows = [("plain loop (one process)", r["loop"], loop_note),
            ("Dask, 1 worker", r["one"],
             f"overhead {1e3 * r['overhead']:+.1f} ms/case vs the loop (target < "
             f"{1e3 * TARGET_OVERHEAD:g}){cpu}; {1e3 * r['outside_tasks']:.1f} ms/case "
             "outside the tasks"),
            ("Dask, 2 workers", r["two"],
             f"{r['ratio']:.2f} times 1 worker (target >= {TARGET_RATIO:g})")]
    lines = [f"{n} cases of the flyer-plate sweep (examples/sweep_plate_thickness.toml's deck "
             f"and metrics, plates of {1e3 * THICKNESS_0:g} to "
             f"{1e3 * (THICKNESS_0 + (n - 1) * THICKNESS_STEP):g} mm); Python "
             f"{r['machine']}; best of {r['repeat']} interleaved rounds after a warm-up of "
             f"every worker; {r['date']}; load average {r['load_start']} at the start, "
             f"{r['load_end']} at the end.", "",
             "| executor | wall (s) | cases/s | note |", "|---|---:|---:|---|"]
    lines += [f"| {name} | {wall:.3f} | {n / wall:.2f} | {note} |" for name, wall, note in rows]
    lines += ["", "Rounds (loop, 1 worker, 2 workers, s): "
              + "; ".join(", ".join(f"{w:.3f}" for w in rnd) for rnd in r["rounds"]) + ".", "",
              f"`{summary(r)}`", "",
              "The loop does what run_sweep does besides Dask (a manifest line per case, "
              "`sweep.nc` at the end), so the difference is Dask's. The overhead in CPU "
              "time (median of the rounds, per case) is Dask's own: this process's CPU "
              "time (the client, the embedded scheduler and nanny) beyond the bookkeeping "
              "the loop also did, plus the worker's beyond its tasks' (`task_cpu`); other "
              "jobs on the machine disturb it far less than the wall times. The tasks' own "
              "CPU time in the worker and in the loop is shown apart (under load it varies "
              "by more than Dask's share). Each cluster is started and warmed for its "
              "measurement and closed after it.", "",
              "The 2-worker ratio needs two free cores: under a load average above about 1 "
              "the second worker shares its core, and the ratio says so rather than the "
              "code. Generated by `python benchmarks/sweep_scaling.py`."]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true",
                        help=f"{QUICK_CASES} cases, once, nothing written (smoke test)")
    parser.add_argument("--cases", type=int, default=None, help=f"default {CASES}")
    parser.add_argument("--repeat", type=int, default=None, help="rounds (default 3)")
    parser.add_argument("--output", type=Path, default=None,
                        help="Markdown file (default benchmarks/results/sweep_scaling.md; "
                             "none with --quick)")
    args = parser.parse_args(argv)
    cases = args.cases or (QUICK_CASES if args.quick else CASES)
    repeat = args.repeat or (1 if args.quick else 3)
    report = measure(cases, repeat)
    text = markdown(report)
    print(text)
    output = args.output if args.output is not None else (None if args.quick else RESULTS)
    if output is not None:
        output.parent.mkdir(parents=True, exist_ok=True)
        output.write_text(text, encoding="utf-8")
        output.with_suffix(".json").write_text(json.dumps(report, indent=1) + "\n",
                                               encoding="utf-8")
        print(f"wrote {output}")
    print(summary(report))
    return 0


if __name__ == "__main__":
    sys.exit(main())
