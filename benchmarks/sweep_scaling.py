"""Sweep scaling: a 10-case sweep of the flyer-plate deck on 1 and 2 Dask workers.

The sweep is examples/sweep_plate_thickness.toml's (its base deck
examples/sweep_flyer_plate_deck.toml, its metrics, zip mode) with ``--cases`` plate
thicknesses (default 10: 10 mm to 28 mm in steps of 2 mm, the plate's cells with them,
0.25 mm cells as in the example). Measured through :func:`emuscl.sweep.run_sweep` (the
code path of ``emuscl sweep``) on embedded LocalClusters (:func:`emuscl.sweep.local_client`)
against a plain loop of :func:`emuscl.sweep.run_case` in this process:

* cases per second of the loop, of 1 worker and of 2 workers, and the ratio of 2 workers
  to 1 (issue 18's target: at least 1.7);
* the Dask overhead per case: (1 worker's wall time - the loop's) / cases (target: under
  20 ms), and the part of it outside the tasks ((1 worker's wall time - the sum of the
  tasks' own ``task_time``) / cases: submission, scheduling, transfers, the manifest and
  the results file).

Cluster start-up and Numba's cache loading are outside the timings: both clusters are
started first and every worker runs one case. The loop, 1 worker and 2 workers are then
timed in turn, ``--repeat`` rounds (default 3), each sweep into a fresh output directory;
the best of each is kept. On a machine shared with other jobs the 2-worker ratio needs
both cores free: the load average is printed and written with the results.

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


def time_loop(sweep) -> float:
    """Wall time of the cases one after another in this process."""
    from emuscl import sweep as sw

    start = time.perf_counter()
    for case in sweep.cases:
        _check(sw.run_case(sweep.deck_text, sweep.files, case.overrides, sweep.metric_names,
                           source=sweep.deck_source))
    return time.perf_counter() - start


def time_dask(client, sweep, scratch: Path) -> tuple[float, float]:
    """(wall time of the sweep through run_sweep, the sum of the tasks' own times)."""
    from emuscl import sweep as sw

    inside = []
    out = Path(tempfile.mkdtemp(dir=scratch, prefix="out-"))
    start = time.perf_counter()
    ds = sw.run_sweep(sweep, out, client=client, progress=False,
                      on_result=lambda case, result: inside.append(result["task_time"]))
    wall = time.perf_counter() - start
    failed = [s for s in ds["status"].values.ravel() if s != "ok"]
    if failed:
        raise SystemExit(f"sweep_scaling: {len(failed)} case(s) failed: "
                         f"{ds['error'].values.ravel()[0]}")
    return wall, sum(inside)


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


def measure(cases: int, repeat: int, log=print) -> dict:
    from emuscl import sweep as sw

    sweep = load(cases)
    load_start = _load()
    best = {"loop": float("inf"), 1: float("inf"), 2: float("inf")}
    inside = float("inf")
    rounds = []
    with tempfile.TemporaryDirectory(prefix="sweep-scaling-") as tmp, \
            sw.local_client(1) as one, sw.local_client(2) as two:
        case = sweep.cases[0]
        _check(sw.run_case(sweep.deck_text, sweep.files, case.overrides, sweep.metric_names,
                           source=sweep.deck_source))  # Numba's disk cache, for the workers
        for client, workers in ((one, 1), (two, 2)):
            warm(client, sweep, workers)
        for k in range(repeat):
            loop = time_loop(sweep)
            wall1, inside1 = time_dask(one, sweep, Path(tmp))
            wall2, _ = time_dask(two, sweep, Path(tmp))
            rounds.append((loop, wall1, wall2))
            log(f"  round {k + 1}: loop {loop:.3f} s, 1 worker {wall1:.3f} s, 2 workers "
                f"{wall2:.3f} s (load {_load()})")
            best["loop"] = min(best["loop"], loop)
            if wall1 < best[1]:
                best[1], inside = wall1, inside1
            best[2] = min(best[2], wall2)
    return {"cases": cases, "repeat": repeat, "loop": best["loop"], "one": best[1],
            "two": best[2], "inside_one": inside, "rounds": rounds,
            "ratio": best[1] / best[2],
            "overhead": (best[1] - best["loop"]) / cases,
            "outside_tasks": (best[1] - inside) / cases,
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
            f"outside the tasks; load {r['load_start']} -> {r['load_end']}")


def markdown(r: dict) -> str:
    n = r["cases"]
    rows = [("plain loop (one process)", r["loop"], ""),
            ("Dask, 1 worker", r["one"],
             f"overhead {1e3 * r['overhead']:+.1f} ms/case vs the loop (target < "
             f"{1e3 * TARGET_OVERHEAD:g}); {1e3 * r['outside_tasks']:.1f} ms/case outside "
             "the tasks"),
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
