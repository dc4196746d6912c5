"""Whole-run performance of the E-MUSCL scheme, and docs/performance.md.

Measures (compile time excluded: every case runs once to warm the Numba cache, then
the best of --repeat timed runs is kept):

1. cell-updates per second (cells x steps / wall s) for a gas shock tube (Sod) and the
   paper's problem (I) (steel, a vacuum opens) at 10^3 / 10^4 / 10^5 cells, first and
   second order, on one thread (for problem (I) at 10^5 cells a fixed number of steps);
2. the Riemann-solver floor: bare solve_node solves per second for the node states of
   the same runs, against the scheme's cell-updates per second, and the mean Newton
   iterations per solve with the warm start (the previous step's P* advanced by the
   GRP's dP*/dt, or the acoustic estimate between nearly equal states; a node with the
   same state on both sides counts 0);
3. two threads against one at 10^5 cells (and that the results are bitwise equal);
4. the explosion-steel-water-gas example to 2 ms warm, and cold (a fresh process with
   an empty Numba cache directory, so the JIT compilation is included);
5. growth: total time against N at fixed end time (log-log slope) and the peak memory
   of the grid arrays against N;
6. a Mie-Grueneisen plate impact (examples/copper_symmetric_impact.toml refined to
   10^4 cells) against the paper's solid on problem (I) at 10^4 cells: cell-updates per
   second, second order, 300 steps each (target >= 40 %).

    python benchmarks/bench_scheme.py            # full, writes docs/performance.md
    python benchmarks/bench_scheme.py --quick    # tiny sizes, no docs (a smoke test)
"""

from __future__ import annotations

import argparse
import os
import platform
import subprocess
import sys
import json
import re
import resource
import tempfile
import time
import tracemalloc
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
#: A run whose threads waited for a core less than this fraction of its wall time counts
#: as quiet in the two-thread comparison (:func:`parallel`).
QUIET_WAIT = 0.02
sys.path.insert(0, str(ROOT / "src"))

from emuscl.deck import load_deck, parse_deck  # noqa: E402
from emuscl.scheme.grid import NI_ITER  # noqa: E402
from emuscl.simulation import Simulation  # noqa: E402

SOD = """
title = "Sod"
[run]
t_end = {t_end}
cfl = 0.9
order = {order}
[[layers]]
material = "air"
x = [0.0, 0.5]
cells = {half}
state = {{ rho = 1.0, u = 0.0, p = 1.0 }}
[[layers]]
material = "air"
x = [0.5, 1.0]
cells = {half}
state = {{ rho = 0.125, u = 0.0, p = 0.1 }}
"""


def sod(n, order=2, t_end=0.2):
    return parse_deck(SOD.format(half=n // 2, order=order, t_end=t_end), "sod.toml", ROOT)


def problem_i(n, order=2):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        base = load_deck(ROOT / "examples" / "riemann_I.toml")
    return base.with_refine(max(1, n // base.total_cells)).with_run(order=order)


def timed_run(problem, repeat, max_steps=None, threads=1):
    os.environ["EMUSCL_THREADS"] = str(threads)
    best = None
    sim = None
    for _ in range(repeat):
        sim = Simulation(problem)
        sim.run(None, progress=False, max_steps=max_steps)
        wall = sim.wall_time  # the step loop with its frame writes; not file open/close
        best = wall if best is None else min(best, wall)
    return sim, best


def throughput_table(sizes, repeat, step_cap):
    rows = []
    for name, build in (("Sod (gas)", sod), ("problem (I) (steel)", problem_i)):
        for n in sizes:
            for order in (1, 2):
                problem = build(n, order)
                timed_run(build(min(n, 1000), order), 1, max_steps=20)  # compile/warm
                cap = step_cap if n >= 10_000 else None
                sim, wall = timed_run(problem, repeat, max_steps=cap)
                updates = sim.steps * sim.grid.n_cells
                rows.append((name, sim.grid.n_cells, order, sim.steps, wall, updates / wall,
                             float(np.mean(sim.grid.node_i[NI_ITER][1:-1]))))
    return rows


def solver_floor(n, repeat):
    """Bare node solves of the states of a problem (I) run against the scheme's rate."""
    from numba import njit

    from emuscl.jit import JIT
    from emuscl.riemann.exact import solve_node
    from emuscl.scheme.grid import CI_ROW, N_FACE_ROWS, N_PGUESS, N_PV
    from emuscl.scheme.step import reconstruct_faces

    @njit(**JIT)
    def solve_all(params, rows, faces, p_v, guess, out):
        total = 0
        for i in range(1, rows.shape[0]):
            res = solve_node(params, rows[i - 1], faces[3, i - 1], faces[4, i - 1], faces[5, i - 1],
                             0.0, rows[i], faces[0, i], faces[1, i], faces[2, i], 0.0, p_v[i],
                             guess[i])
            out[i] = res[2]
            total += res[13]
        return total

    problem = problem_i(n)
    sim = Simulation(problem)
    sim.run(None, progress=False, max_steps=200)
    g = sim.grid
    faces = np.zeros((N_FACE_ROWS, g.n_cells))
    reconstruct_faces(g.params, g.cell_f, g.cell_i, faces)
    rows = np.ascontiguousarray(g.cell_i[CI_ROW])
    out = np.zeros(g.n_cells)
    guess = g.node_f[N_PGUESS].copy()
    p_v = g.node_f[N_PV].copy()
    solve_all(g.params, rows, faces, p_v, guess, out)
    best = None
    for _ in range(repeat):
        start = time.perf_counter()
        iterations = solve_all(g.params, rows, faces, p_v, guess, out)
        wall = time.perf_counter() - start
        best = wall if best is None else min(best, wall)
    solves = g.n_cells - 1
    sim, wall_scheme = timed_run(problem, repeat, max_steps=200)
    return dict(solves_per_s=solves / best, mean_iterations=iterations / solves,
                scheme_updates_per_s=sim.steps * g.n_cells / wall_scheme)


def _run_queue_wait() -> float:
    """Seconds the threads of this process have spent runnable but not running (Linux
    ``/proc/self/task/*/schedstat``; 0 where it is not available)."""
    total = 0
    try:
        tasks = os.listdir("/proc/self/task")
    except OSError:
        return 0.0
    for task in tasks:
        try:
            with open(f"/proc/self/task/{task}/schedstat") as stat:
                total += int(stat.read().split()[1])
        except (OSError, IndexError, ValueError):
            continue
    return total * 1e-9


def parallel(n, repeat, steps):
    """One thread against two on Sod: interleaved runs (1, 2, 1, 2, ...) after a warm-up
    of each, so that a change in the machine's load does not favour either.

    The speed-up is the best run of each over ``repeat`` short runs: on a shared virtual
    machine the second core is now and then taken away for a while, which the median
    (also reported) shows and the best run filters out. Each run also records how long
    its threads waited for a core (the run queue): a two-thread run needs both cores at
    once, and another process on the machine makes it wait. The runs whose threads
    waited less than ``QUIET_WAIT`` of their wall time give the speed-up of the code
    itself (``quiet_speedup``, when at least two runs of each kind qualify)."""
    walls, waits, cells = {1: [], 2: []}, {1: [], 2: []}, {}
    for threads in (1, 2):
        timed_run(sod(n), 1, max_steps=2, threads=threads)  # compile or load each path
    for _ in range(repeat):
        for threads in (1, 2):
            waited = _run_queue_wait()
            sim, wall = timed_run(sod(n), 1, max_steps=steps, threads=threads)
            waits[threads].append(_run_queue_wait() - waited)
            walls[threads].append(wall)
            cells[threads] = sim.grid.cell_f.copy()
    same = np.array_equal(cells[1], cells[2])
    one, two = min(walls[1]), min(walls[2])
    median_one, median_two = float(np.median(walls[1])), float(np.median(walls[2]))
    quiet = {threads: [wall for wall, wait in zip(walls[threads], waits[threads])
                       if wait < QUIET_WAIT * wall] for threads in (1, 2)}
    quiet_speedup = (min(quiet[1]) / min(quiet[2])
                     if len(quiet[1]) >= 2 and len(quiet[2]) >= 2 else None)
    return dict(one=one, two=two, speedup=one / two, median_one=median_one,
                median_two=median_two, median_speedup=median_one / median_two,
                repeat=repeat, steps=steps, bitwise=same,
                quiet_runs=[len(quiet[1]), len(quiet[2])], quiet_speedup=quiet_speedup,
                median_wait_two=float(np.median(waits[2])))


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def flagship(repeat):
    """Warm: the best stepping wall time (``Simulation.wall_time``) of ``repeat`` runs and
    the least CPU time of a whole ``run`` call. Cold: ``emuscl run`` in a fresh process
    with an empty Numba cache, wall and CPU time (the compile helper's included), with
    the helper (two cores) and without it (one core)."""
    deck = ROOT / "examples" / "explosion_steel_water_gas.toml"
    problem = load_deck(deck)
    timed_run(problem, 1)
    walls, cpus = [], []
    for _ in range(repeat):
        sim = Simulation(problem)
        cpu = time.process_time()
        sim.run(None, progress=False)
        cpus.append(time.process_time() - cpu)
        walls.append(sim.wall_time)
    cold, cold_cpu = {}, {}
    for helper in ("1", "0"):  # compiling on two cores (the default), then on one
        with tempfile.TemporaryDirectory() as cache:
            env = dict(os.environ, NUMBA_CACHE_DIR=cache, EMUSCL_THREADS="1",
                       EMUSCL_PARALLEL_COMPILE=helper)
            before = _children_cpu()
            start = time.perf_counter()
            subprocess.run([sys.executable, "-m", "emuscl", "run", str(deck), "-o",
                            str(Path(cache) / "cold.nc"), "--quiet"], check=True, env=env,
                           cwd=ROOT)
            cold[helper] = time.perf_counter() - start
            cold_cpu[helper] = _children_cpu() - before
    return dict(warm=min(walls), warm_cpu=min(cpus), cold=cold["1"], cold_cpu=cold_cpu["1"],
                cold_one_core=cold["0"], cold_one_core_cpu=cold_cpu["0"], steps=sim.steps,
                load=_load())


def _load() -> str:
    try:
        return "{:.2f} {:.2f} {:.2f}".format(*os.getloadavg())
    except OSError:  # pragma: no cover
        return "n/a"


def growth(sizes, repeat):
    """Wall time and peak traced memory of Sod to t = 0.05 on one thread, for each N of
    ``sizes``: best of ``repeat`` runs up to 16,000 cells, one run above (minutes)."""
    times, memory = [], []
    for n in sizes:
        timed_run(sod(min(n, 1000)), 1, max_steps=5)
        sim, wall = timed_run(sod(n, t_end=0.05), repeat if n <= 16_000 else 1)
        times.append(wall)
        tracemalloc.start()
        Simulation(sod(n, t_end=0.05)).run(None, progress=False, max_steps=3)
        memory.append(tracemalloc.get_traced_memory()[1])
        tracemalloc.stop()
    slope_t = float(np.polyfit(np.log(sizes), np.log(times), 1)[0])
    slope_m = float(np.polyfit(np.log(sizes), np.log(memory), 1)[0])
    return dict(sizes=sizes, times=times, memory=memory, slope_time=slope_t, slope_memory=slope_m)


def mie_gruneisen_impact(n):
    """The symmetric copper impact (Mie-Grueneisen) refined to about ``n`` cells."""
    base = load_deck(ROOT / "examples" / "copper_symmetric_impact.toml")
    return base.with_refine(max(1, n // base.total_cells))


def mie_gruneisen_rate(n, repeat, steps):
    """Cell-updates per second of the MGR plate impact and of problem (I) at ``n`` cells
    (second order, ``steps`` steps from t = 0, one thread), and their ratio."""
    rates = {}
    for name, build in (("mgr", mie_gruneisen_impact), ("solid", problem_i)):
        timed_run(build(min(n, 1000)), 1, max_steps=20)  # compile/warm
        sim, wall = timed_run(build(n), repeat, max_steps=steps)
        rates[name] = (sim.grid.n_cells, sim.steps * sim.grid.n_cells / wall)
    return dict(cells=rates["mgr"][0], mgr=rates["mgr"][1], solid_cells=rates["solid"][0],
                solid=rates["solid"][1], ratio=rates["mgr"][1] / rates["solid"][1],
                steps=steps)


def machine() -> str:
    import numba

    cpu = platform.processor() or platform.machine()
    try:
        model = [line.split(":", 1)[1].strip() for line in Path("/proc/cpuinfo").read_text().splitlines()
                 if line.startswith("model name")][0]
    except Exception:
        model = cpu
    return (f"{model}, {os.cpu_count()} cores; Python {platform.python_version()}, "
            f"NumPy {np.__version__}, Numba {numba.__version__}")


RESULTS = ROOT / "benchmarks" / "results"
DOC = ROOT / "docs" / "performance.md"

#: The measured sections, in the order of the page: name -> its heading's start.
SECTIONS = {"throughput": "## Cell-updates per second", "floor": "## The Riemann-solver floor",
            "parallel": "## Two cores", "flagship": "## The flagship example",
            "growth": "## Growth", "mgr": "## Mie-Grueneisen plate impact"}
#: Sections from the other benchmarks' results: heading -> file of benchmarks/results.
INCLUDED = {"## Step rule": "step_rule.md", "## Side by side with PyClaw": "peers.md",
            "## Start-up": "startup.md", "## Sweep scaling": "sweep_scaling.md",
            "## Plots": "plots.md"}
TARGETS_HEADING = "## Targets of issue 18"


def section_lines(name, data) -> list[str]:
    """The Markdown of one measured section (its heading first)."""
    if name == "throughput":
        lines = ["## Cell-updates per second (one thread, compile time excluded)", "",
                 "| problem | cells | order | steps | wall (s) | cell-updates/s | mean Newton iterations |",
                 "|---|---:|---:|---:|---:|---:|---:|"]
        for pname, n, order, steps, wall, rate, its in data:
            lines.append(f"| {pname} | {n} | {order} | {steps} | {wall:.3f} | {rate / 1e6:.2f} M | {its:.2f} |")
        return lines + [
            "", "At 10^4 cells and above every case runs a fixed number of steps (300) from its "
            "initial state: the rate is per step, and the full end time would take minutes.", "",
            "Each node's root-finder starts from its previous P* advanced by the GRP's "
            "(dP/dt)* over the step, or from the acoustic estimate where the two states "
            "differ by less than 1e-4 (relative); a node with the same state on both "
            "sides (a quiet region) is solved without iterating and counts 0 iterations. "
            "An iteration is one evaluation of both wave curves. One thread runs "
            "the serial loop kernels; more threads run their prange twins, which Numba "
            "compiles only when a run uses them."]
    if name == "floor":
        return ["## The Riemann-solver floor (problem (I) states, 10^4 cells)", "",
                f"- bare node solves: {data['solves_per_s'] / 1e6:.2f} M/s, "
                f"{data['mean_iterations']:.2f} Newton iterations per solve with the warm start",
                f"- whole scheme: {data['scheme_updates_per_s'] / 1e6:.2f} M cell-updates/s "
                f"({data['scheme_updates_per_s'] / data['solves_per_s']:.2f} of the floor; target >= 0.5)"]
    if name == "parallel":
        lines = [f"## Two cores (Sod, 10^5 cells, {data['steps']} steps from t = 0, "
                f"{data['repeat']} interleaved runs each)", "",
                f"- best runs: one thread {data['one']:.3f} s, two threads {data['two']:.3f} s: "
                f"speed-up {data['speedup']:.2f} (target >= 1.7); results bitwise equal: {data['bitwise']}",
                f"- median runs: one thread {data['median_one']:.3f} s, two threads "
                f"{data['median_two']:.3f} s: speed-up {data['median_speedup']:.2f} (the spread is "
                "the machine: on this shared virtual machine the second core is now and then "
                "taken away for a while)"
                + (f"; load average {data['load']}" if data.get("load") else "")]
        if "quiet_runs" in data:
            quiet_one, quiet_two = data["quiet_runs"]
            lines.append(
                f"- runs whose threads waited for a core less than {QUIET_WAIT:.0%} of their "
                f"wall time (the run queue, `/proc/self/task/*/schedstat`): {quiet_one} of "
                f"{data['repeat']} with one thread, {quiet_two} with two"
                + ("" if data["quiet_speedup"] is None else
                   f"; the best of those: speed-up {data['quiet_speedup']:.2f}")
                + f"; a two-thread run's median wait {1e3 * data['median_wait_two']:.0f} ms")
        return lines
    if name == "flagship":
        lines = ["## The flagship example (explosion-steel-water-gas to 2 ms)", "",
                 f"- warm: {data['warm']:.2f} s of stepping ({data['steps']} steps; target < 1 s)"
                 + (f"; CPU time of the whole run call {data['warm_cpu']:.2f} s"
                    if "warm_cpu" in data else ""),
                 f"- cold, fresh process and empty Numba cache (JIT included): {data['cold']:.1f} s "
                 "(target < 10 s)" + (f", {data['cold_cpu']:.1f} s of CPU time on the two "
                                      "processes" if "cold_cpu" in data else "")
                 + "; the kernels compile on two cores (a helper process compiles "
                 "the passes other than the node solver, `emuscl.scheme.warmup`); with the helper "
                 f"off (`EMUSCL_PARALLEL_COMPILE=0`, one core compiling): {data['cold_one_core']:.1f} s"
                 + (f" ({data['cold_one_core_cpu']:.1f} s CPU)" if "cold_one_core_cpu" in data else "")]
        if data.get("load"):
            lines.append(f"- load average at the end: {data['load']} (2 cores)")
        return lines
    if name == "growth":
        lines = ["## Growth (Sod to t = 0.05, one thread; best of 3 up to 16,000 cells, one run above)", "",
                 "| cells | wall (s) | peak traced memory (MB) |", "|---:|---:|---:|"]
        for n, t, m in zip(data["sizes"], data["times"], data["memory"]):
            lines.append(f"| {n} | {t:.3f} | {m / 1e6:.2f} |")
        return lines + ["", f"Fitted log-log slope of time: {data['slope_time']:.2f} (target 2.0 +- 0.15); "
                        f"of memory: {data['slope_memory']:.2f} (linear = 1)."]
    if name == "mgr":
        return [f"## Mie-Grueneisen plate impact ({data['steps']} steps, order 2, one thread)",
                "", f"- copper symmetric impact, {data['cells']} cells: "
                f"{data['mgr'] / 1e6:.2f} M cell-updates/s",
                f"- problem (I) (the paper's steel), {data['solid_cells']} cells: "
                f"{data['solid'] / 1e6:.2f} M cell-updates/s",
                f"- ratio {data['ratio']:.2f} (target >= 0.40)"]
    raise KeyError(name)


def page_blocks(text: str) -> dict[str, str]:
    """The "## " sections of a page: heading line -> the block (heading included)."""
    blocks, current = {}, None
    for line in text.splitlines():
        if line.startswith("## "):
            current = line
            blocks[current] = []
        if current is not None:
            blocks[current].append(line)
    return {head: "\n".join(lines).strip() for head, lines in blocks.items()}


def _block(blocks: dict, start: str) -> str | None:
    return next((b for h, b in blocks.items() if h.startswith(start)), None)


def _number(pattern: str, text: str | None):
    match = re.search(pattern, text or "")
    return float(match.group(1)) if match else None


def _peer_targets(text: str) -> list[tuple[str, str, str, str]]:
    """(target, goal, measured wall, measured CPU) rows of benchmarks/results/peers.md."""
    rows = []
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if cells and (cells[0].startswith("time to L1") or cells[0].startswith("cell-updates/s")):
            rows.append((cells[0], cells[1], cells[2], cells[5] if len(cells) > 5 else "n/a"))
    return rows


def _met(value, goal: str) -> str:
    if value is None:
        return "n/a"
    op, bound = goal.split()
    bound = float(bound)
    return "yes" if {">=": value >= bound, "<": value < bound, "<=": value <= bound}[op] else "no"


def targets_lines(data: dict, blocks: dict) -> list[str]:
    """The table of issue 18's targets, from the sections of this page and the results
    of the other benchmarks (benchmarks/results)."""
    rows = []  # (target, goal, measured, met, where)
    peers = RESULTS / "peers.md"
    if peers.exists():
        text = peers.read_text()
        load = re.search(r"load average at start (\d+\.\d+ \d+\.\d+ \d+\.\d+)", text)
        where = "peers.md" + (f" (load {load.group(1).strip()})" if load else "")
        for target, goal, wall, cpu in _peer_targets(text):
            value = None if wall == "n/a" else float(wall)
            cpu_value = None if cpu == "n/a" else float(cpu)
            rows.append((target, goal, f"{wall} (CPU time: {cpu})", _met(value, goal)
                         + ("" if cpu_value is None else f" (CPU: {_met(cpu_value, goal)})"),
                         where))
    startup = RESULTS / "startup.json"
    if startup.exists():
        info = json.loads(startup.read_text())
        for label, c in info["commands"].items():
            if c["target"] is not None:
                goal = f"< {c['target']:g}"
                rows.append((f"`{label}`, warm", goal,
                             f"{c['wall']:.2f} s (CPU {c['cpu']:.2f} s)",
                             f"{_met(c['wall'], goal)} (CPU: {_met(c['cpu'], goal)})",
                             f"startup.md (load {info['load']})"))
    flag = data.get("flagship")
    flag_block = _block(blocks, SECTIONS["flagship"])
    if not flag and flag_block and "target < 1 s" in flag_block:  # as written by flagship()
        flag = {"warm": _number(r"warm: ([0-9.]+) s", flag_block),
                "cold": _number(r"JIT included\): ([0-9.]+) s", flag_block),
                "load": (re.search(r"load average at the end: ([0-9. ]+?) \(", flag_block)
                         or [None, "n/a"])[1]}
        cold_cpu = _number(r"([0-9.]+) s of CPU time on the two", flag_block)
        if cold_cpu is not None:
            flag["cold_cpu"] = cold_cpu
    if flag:
        rows.append(("flagship, warm stepping", "< 1", f"{flag['warm']:.2f} s",
                     _met(flag["warm"], "< 1"), f"below (load {flag.get('load', 'n/a')})"))
        rows.append(("flagship, cold (empty Numba cache, two cores)", "< 10",
                     f"{flag['cold']:.1f} s" + (f" (CPU {flag['cold_cpu']:.1f} s)"
                                                 if "cold_cpu" in flag else ""),
                     _met(flag["cold"], "< 10"), f"below (load {flag.get('load', 'n/a')})"))
    sweep = RESULTS / "sweep_scaling.json"
    if sweep.exists():
        r = json.loads(sweep.read_text())
        where = f"sweep_scaling.md (load {r['load_start']} -> {r['load_end']})"
        loaded = max(float(r[k].split()[0]) for k in ("load_start", "load_end")) >= 1.0
        caveat = " (under load: not a fair measurement)" if loaded else ""
        rows.append((f"sweep of {r['cases']} flyer-plate cases: 2 workers / 1 worker, cases/s",
                     ">= 1.7", f"{r['ratio']:.2f}", _met(r["ratio"], ">= 1.7") + caveat, where))
        cpu = r.get("cpu_overhead")
        rows.append(("Dask overhead per case against a plain loop (ms)", "< 20",
                     f"{1e3 * r['overhead']:+.1f} ({1e3 * r['outside_tasks']:.1f} outside the "
                     "tasks" + ("" if cpu is None else f"; CPU time {1e3 * cpu:+.1f}") + ")",
                     ("n/a (negative)" if r["overhead"] < 0 else
                      _met(1e3 * r["overhead"], "< 20")) + caveat
                     + ("" if cpu is None else f" (CPU: {_met(1e3 * cpu, '< 20')})"), where))
    par = data.get("parallel")
    par_block = _block(blocks, SECTIONS["parallel"])
    par_load = par.get("load") if par else (
        re.search(r"; load average ([0-9. ]+)$", par_block or "", re.M) or [None, None])[1]
    speedup = par["speedup"] if par else _number(r"speed-up ([0-9.]+) \(target", par_block)
    bitwise = (str(par["bitwise"]) if par else
               (re.search(r"bitwise equal: (\w+)", par_block or "") or [None, "n/a"])[1])
    rows.append(("two threads / one at 10^5 cells, bitwise-equal results", ">= 1.7",
                 f"{_fmt(speedup)}, bitwise equal: {bitwise}"
                 + (f" (runs that did not wait for a core: {par['quiet_speedup']:.2f})"
                    if par and par.get("quiet_speedup") is not None else ""),
                 "yes" if speedup is not None and speedup >= 1.7 and bitwise == "True" else
                 ("n/a" if speedup is None else "no"),
                 "below" + (f" (load {par_load})" if par_load else "")
                 + ("" if par else " (kept, not re-measured)")))
    grow = data.get("growth")
    grow_block = _block(blocks, SECTIONS["growth"])
    slope_t = grow["slope_time"] if grow else _number(r"slope of time: ([0-9.]+)", grow_block)
    slope_m = grow["slope_memory"] if grow else _number(r"of memory: ([0-9.]+)", grow_block)
    kept = "" if grow else " (kept, not re-measured)"
    rows.append(("O(N^2) growth: log-log slope of time", "2.0 +- 0.15", _fmt(slope_t),
                 "n/a" if slope_t is None else ("yes" if abs(slope_t - 2.0) <= 0.15 else "no"),
                 "below" + kept))
    rows.append(("linear memory: log-log slope of memory", "1 (linear)", _fmt(slope_m),
                 "n/a" if slope_m is None else ("yes" if abs(slope_m - 1.0) <= 0.1 else "no"),
                 "below" + kept))
    lines = [TARGETS_HEADING, "",
             "Every target of issue 18 with its last measurement on this machine (2 cores "
             "shared with other jobs: the load average is that of the measurement; the CPU "
             "times are less disturbed by it than the wall times).", "",
             "| target | goal | measured | met | measured by (load) |", "|---|---|---|---|---|"]
    lines += [f"| {t} | {g} | {m} | {ok} | {w} |" for t, g, m, ok, w in rows]
    notes = RESULTS / "issue18_notes.md"  # the analysis of the misses, written by hand
    if notes.exists():
        lines += ["", notes.read_text().strip()]
    return lines


def _fmt(value, spec=".2f"):
    return "n/a" if value is None else format(value, spec)


def markdown(data: dict, old: str = "") -> str:
    """The page: the measured sections of ``data`` (name -> measurement), the ones not
    measured now kept from ``old`` (the page as it was), the other benchmarks' results."""
    blocks = page_blocks(old)
    body = []
    for name, heading in SECTIONS.items():
        if name in data:
            body.append("\n".join(section_lines(name, data[name])))
        elif (kept := _block(blocks, heading)) is not None:
            body.append(kept)
    for heading, filename in INCLUDED.items():
        path = RESULTS / filename
        if path.exists():
            body.append(f"{heading}\n\n{path.read_text().strip()}")
    head = ["# Performance", "",
            "Generated by `python benchmarks/bench_scheme.py` (and `benchmarks/step_rule.py`,",
            "`benchmarks/peers.py`, `benchmarks/startup.py`, `benchmarks/sweep_scaling.py`,",
            "`benchmarks/bench_plots.py` for the sections they write to benchmarks/results);",
            "do not edit by hand. `--sections` re-measures only the sections it names and",
            "keeps the others as they were.", "",
            f"Machine: {machine()}.", "", "\n".join(targets_lines(data, blocks))]
    return "\n\n".join(["\n".join(head)] + body) + "\n"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--repeat", type=int, default=2)
    parser.add_argument("--sections", type=lambda t: [x.strip() for x in t.split(",") if x.strip()],
                        default=list(SECTIONS), metavar="NAME,...",
                        help=f"measure only these ({', '.join(SECTIONS)}; default all; "
                             "'' for none: the page is only rebuilt) and keep the others "
                             "of docs/performance.md")
    parser.add_argument("--no-write", action="store_true", help="print the page only")
    args = parser.parse_args(argv)
    unknown = set(args.sections) - set(SECTIONS)
    if unknown:
        parser.error(f"--sections: unknown {', '.join(sorted(unknown))}")
    if args.quick:
        rows = throughput_table([200], 1, 50)
        floor = solver_floor(200, 1)
        par = parallel(2000, 1, 10)
        grow = growth([200, 400], 1)
        mgr = mie_gruneisen_rate(600, 1, 20)
        for row in rows:
            print(row)
        print(floor, par, grow, mgr)
        data = {"throughput": rows, "floor": floor, "parallel": par, "growth": grow,
                "mgr": mgr}
        print(markdown(data, DOC.read_text() if DOC.exists() else ""))
        return 0
    measure = {
        "throughput": lambda: throughput_table([1_000, 10_000, 100_000], args.repeat, 300),
        "floor": lambda: solver_floor(10_000, args.repeat),
        "parallel": lambda: dict(parallel(100_000, max(args.repeat, 11), 100), load=_load()),
        "flagship": lambda: flagship(args.repeat),
        "growth": lambda: growth([1_000, 2_000, 4_000, 8_000, 16_000, 32_000, 64_000, 100_000], 3),
        "mgr": lambda: mie_gruneisen_rate(10_000, args.repeat, 300),
    }
    data = {}
    for name in args.sections:
        print(f"measuring {name}", flush=True)
        data[name] = measure[name]()
        print(data[name], flush=True)
    text = markdown(data, DOC.read_text() if DOC.exists() else "")
    if not args.no_write:
        DOC.write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
