"""Sweep throughput on Dask: cases per second with 1 and 2 workers, and the Dask overhead.

Measured through :func:`emuscl.sweep.run_sweep` (the code path of ``emuscl sweep``) on
embedded LocalClusters (:func:`emuscl.sweep.local_client`):

1. **Throughput.** A zip sweep of N flyer-plate cases (a 5 mm steel flyer on a 15 mm steel
   plate, 45 cells, about 540 steps, spall; the metrics of docs/sweeps.md) in a plain
   in-process loop of :func:`emuscl.sweep.run_case`, on 1 and on 2 worker processes: cases
   per second and the speed-up of 2 workers over 1 (expected >= 1.6 on 2 cores).
2. **Overhead.** M tiny cases (4 cells, a few steps) on one worker. The overhead per case
   is the sweep's wall time minus the time spent inside the tasks (``task_time`` of each
   :func:`~emuscl.sweep.run_case` result, measured in the worker), over M: submission,
   scheduling, transfer of the deck text and of the result, the manifest line. Expected
   < 50 ms. (The difference to the plain loop is printed too; it also contains any change
   in the machine's load between the two timings.)

Cluster start-up and Numba's cache loading are excluded: both clusters (1 and 2 workers)
are started first and run one case on every worker. The loop, the 1-worker and the
2-worker sweeps are then timed in turn, ``--repeat`` rounds, each into a fresh output
directory (no manifest to resume from); the best of each is reported. Interleaving keeps
a machine shared with other jobs from favouring whichever was timed in a quiet moment.

    python benchmarks/bench_sweep.py            # N = 12, M = 40, best of 3
    python benchmarks/bench_sweep.py --quick    # N = 4, M = 8, once (smoke test)

Prints a plain table, then the same table as Markdown.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

from emuscl import sweep as sw

PLATE = """\
title = "steel flyer on a steel plate (bench_sweep)"
[run]
t_end = {t_end}
cfl = 0.9
[boundary]
left = {{ type = "vacuum" }}
right = {{ type = "vacuum" }}
[[layers]]
material = "steel"
x = [-0.005, 0.0]
cells = {flyer_cells}
state = {{ rho = 7800.01, u = 500.0, p = 101325.0 }}
[[layers]]
material = "steel"
x = [0.0, 0.015]
cells = {plate_cells}
state = {{ rho = 7800.01, u = 0.0, p = 101325.0 }}
[[probes]]
name = "free_surface"
at = {{ layer = 1, side = "right" }}
"""

SWEEP = """\
base = "plate.toml"
mode = "zip"
metrics = {metrics}
[[parameters]]
name = "velocity"
path = "layers[0].state.u"
linspace = [300.0, 700.0, {n}]
"""

FULL_METRICS = ["spall_onset_time", "spall_depth", "max_scs", "peak_velocity",
                "free_surface_pullback", "spall_strength", "run_time", "step_count"]
TINY_METRICS = ["max_scs", "step_count"]


def _sweep_file(root: Path, name: str, n: int, tiny: bool) -> Path:
    folder = root / name
    folder.mkdir()
    plate = PLATE.format(t_end=2e-7 if tiny else 1.2e-5, flyer_cells=2 if tiny else 15,
                         plate_cells=2 if tiny else 30)
    (folder / "plate.toml").write_text(plate)
    metrics = TINY_METRICS if tiny else FULL_METRICS
    (folder / "sweep.toml").write_text(SWEEP.format(metrics=metrics, n=n).replace("'", '"'))
    return folder / "sweep.toml"


def _warm(client, sweep) -> None:
    """Run one case on every worker (imports, Numba cache) before timing."""
    case = sweep.cases[0]
    client.run(sw.run_case, sweep.deck_text, sweep.files, case.overrides, sweep.metric_names,
               source=sweep.deck_source)


def _time_dask(client, sweep, root: Path) -> tuple[float, float]:
    """(wall time of one sweep, total time inside its tasks)."""
    inside = []
    out = Path(tempfile.mkdtemp(dir=root, prefix="out-"))
    start = time.perf_counter()
    ds = sw.run_sweep(sweep, out, client=client, progress=False,
                      on_result=lambda case, result: inside.append(result["task_time"]))
    wall = time.perf_counter() - start
    bad = [s for s in ds["status"].values.ravel() if s != "ok"]
    if bad:
        raise SystemExit(f"bench_sweep: {len(bad)} case(s) failed: "
                         f"{ds['error'].values.ravel()[0]}")
    return wall, sum(inside)


def _time_loop(sweep) -> float:
    start = time.perf_counter()
    for case in sweep.cases:
        result = sw.run_case(sweep.deck_text, sweep.files, case.overrides,
                             sweep.metric_names, source=sweep.deck_source)
        if result["status"] != "ok":
            raise SystemExit(f"bench_sweep: a case failed: {result['error']}")
    return time.perf_counter() - start


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="N = 4, M = 8, once (smoke test)")
    parser.add_argument("-n", type=int, help="cases of the throughput sweep")
    parser.add_argument("-m", type=int, help="tiny cases of the overhead measurement")
    parser.add_argument("--repeat", type=int, help="best of this many rounds")
    args = parser.parse_args(argv)
    n = args.n or (4 if args.quick else 12)
    m = args.m or (8 if args.quick else 40)
    repeat = args.repeat or (1 if args.quick else 3)

    rows = []
    with tempfile.TemporaryDirectory(prefix="bench-sweep-") as tmp, \
            sw.local_client(1) as one, sw.local_client(2) as two:
        root = Path(tmp)
        full = sw.load_sweep(_sweep_file(root, "full", n, tiny=False))
        tiny = sw.load_sweep(_sweep_file(root, "tiny", m, tiny=True))
        # warm Numba's on-disk cache here, then in every worker
        sw.run_case(full.deck_text, full.files, full.cases[0].overrides, full.metric_names)
        for client, workers in ((one, 1), (two, 2)):
            client.wait_for_workers(workers, timeout=120)
            _warm(client, full)
        best = {"loop": float("inf"), 1: float("inf"), 2: float("inf"),
                "tiny loop": float("inf"), "tiny": (float("inf"), 0.0)}
        for _ in range(repeat):
            best["loop"] = min(best["loop"], _time_loop(full))
            best[1] = min(best[1], _time_dask(one, full, root)[0])
            best[2] = min(best[2], _time_dask(two, full, root)[0])
            best["tiny loop"] = min(best["tiny loop"], _time_loop(tiny))
            best["tiny"] = min(best["tiny"], _time_dask(one, tiny, root))

    rate_loop, rate1, rate2 = n / best["loop"], n / best[1], n / best[2]
    speedup = rate2 / rate1
    t_tiny, inside_tiny = best["tiny"]
    overhead = (t_tiny - inside_tiny) / m
    versus_loop = (t_tiny - best["tiny loop"]) / m
    rows.append(("plain loop (in-process)", f"{n}", f"{best['loop']:.2f}", f"{rate_loop:.2f}",
                 ""))
    rows.append(("Dask, 1 worker", f"{n}", f"{best[1]:.2f}", f"{rate1:.2f}", ""))
    rows.append(("Dask, 2 workers", f"{n}", f"{best[2]:.2f}", f"{rate2:.2f}",
                 f"speed-up {speedup:.2f} over 1 worker (expect >= 1.6)"))
    rows.append(("tiny: plain loop", f"{m}", f"{best['tiny loop']:.2f}",
                 f"{m / best['tiny loop']:.1f}", ""))
    rows.append(("tiny: Dask, 1 worker", f"{m}", f"{t_tiny:.2f}", f"{m / t_tiny:.1f}",
                 f"overhead {overhead * 1e3:.1f} ms/case outside the tasks (expect < 50); "
                 f"{versus_loop * 1e3:+.0f} ms/case vs the loop"))

    head = ("executor", "cases", "wall s", "cases/s", "note")
    widths = [max(len(r[i]) for r in rows + [head]) for i in range(5)]
    print(f"emuscl sweep benchmark on {platform.node()} ({os.cpu_count()} cores, Python "
          f"{platform.python_version()}){' --quick' if args.quick else ''}; best of {repeat}")
    print("  ".join(h.ljust(w) for h, w in zip(head, widths)))
    for r in rows:
        print("  ".join(c.ljust(w) for c, w in zip(r, widths)))
    print()
    print("| " + " | ".join(head) + " |")
    print("|" + "|".join("---" for _ in head) + "|")
    for r in rows:
        print("| " + " | ".join(r) + " |")
    ok = speedup >= 1.6 and overhead < 0.05
    if not ok:
        print(f"\nbench_sweep: expectation missed (speed-up {speedup:.2f}, overhead "
              f"{overhead * 1e3:.1f} ms)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
