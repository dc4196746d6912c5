"""emuscl against a peer code on Sod's shock tube: PyClaw (Clawpack 5.14).

The problem: Sod's shock tube, an ideal gas with gamma = 1.4 on x in [0, 1], the diaphragm
at x = 0.5, rho/p = 1/1 | 0.125/0.1 at rest, run to t = 0.2 at CFL 0.9 with transmissive
(zero-gradient) ends. Three codes solve it at N = 1,000, 4,000 and 16,000 cells:

* **emuscl**, second order (E-MUSCL), on a deck of two air layers of N/2 cells each
  (:func:`sod_problem`, built by :func:`emuscl.deck.parse_deck`), run by
  ``emuscl.simulation.Simulation(problem).run(None, progress=False)`` and timed by its
  ``.wall_time`` (the stepping loop; the initial frame, the set-up and the final load of
  the temporary NetCDF file are outside it). The L1 error comes from
  ``emuscl.verify.riemann_errors(problem, order=2)`` (L1 over x of the cells against the
  exact solution at their mass coordinates); that run is also the warm-up (Numba's
  compilation or cache loading).
* **PyClaw Roe**: ``pyclaw.ClawSolver1D`` (the classic Lax-Wendroff-LeVeque wave-
  propagation method, Fortran ``step1``), second order with the MC limiter, the Fortran
  Roe solver ``clawpack.riemann.euler_with_efix_1D`` (with its entropy fix).
* **PyClaw HLLE**: the same with the Fortran HLLE solver ``clawpack.riemann.euler_hlle_1D``.

PyClaw runs x in [0, 1] with N cells, ``BC.extrap`` ends, ``cfl_desired = 0.9``,
``cfl_max = 1.0``, ``max_steps`` raised to 10^7, no output files; it is timed around
``Controller.run()``, the set-up excluded. Its L1(rho) is ``sum |rho_j - rho(x_j)| dx``
against the exact solution of :func:`exact_sod` (p*, u* from
:func:`emuscl.riemann.solution.solve`, the ideal-gas wave formulas in x/t).

Reported for every code and N: steps, the best wall time, cell-updates per second
(N x steps / wall), L1(rho). Each case is run once first (warm-up, and the L1), then
timed ``--repeat`` times (default 3), interleaving the codes (emuscl, Roe, HLLE, emuscl,
...) so that a change in the machine's load does not favour one of them; the best is
kept. **Time to accuracy**: for each code the smallest N of 1,000, 1,400, 2,000, 2,800,
4,000, 5,600, 8,000 (``--search``) with L1(rho) <= 2e-4, and the best wall time of that
run. Sizes of the search that are not in the table are first run once for their L1 (the
warm-up); the one that reaches the tolerance is then timed like the table's, but its
repeats stop once they add up to ``--budget`` seconds (default 60). The sizes that reach
it are then timed again, all codes interleaved (:func:`retime_together`: their first
timings come from different phases of the run, under different loads); those times are
the table's.

emuscl runs on one thread (``EMUSCL_THREADS=1``, read by
:func:`emuscl.scheme.driver.threads_for`; ``--threads`` changes it); PyClaw is serial. The
two CFL numbers are not the same bound: emuscl's is (5.10) of the paper,
``dt <= CFL dm / (2 W)`` with W = rho c (half the Lagrangian acoustic bound), PyClaw's is
the Courant number max(|u| + c) dt / dx; at CFL 0.9 emuscl takes about 2.5 times as many
steps for the same N. Cell-updates per second do not see this; the time to accuracy does.
``--step-rule godunov`` adds the rows "emuscl godunov 0.8": ``step_rule = "godunov"``,
``dt <= CFL dm / W``, at CFL 0.8 (half the paper's steps at equal CFL; docs/performance.md,
"Step rule"), beside the paper's rule at 0.9, and "emuscl godunov 0.8 + adaptive": the
same with ``[run] limiter = "adaptive"`` (docs/theory.md, "The adaptive limiter").

Targets (issue 18), for every emuscl row: PyClaw Roe's time to L1(rho) <= 2e-4 at least
twice emuscl's; emuscl's cell-updates/s at 16,000 cells on one core at least PyClaw Roe's.

Installing the peer (clawpack builds its Fortran extensions at install time with meson,
in pip's isolated build environment; it needs a Fortran compiler):

    apt-get install gfortran                  # Debian/Ubuntu: /usr/bin/gfortran
    pip install 'emuscl[bench]'               # or: pip install clawpack==5.14.0

Verified on Debian 12 (gfortran 12.2, Python 3.11, numpy 2.4): plain
``.venv/bin/pip install clawpack==5.14.0`` builds and installs (about 3 minutes on two
cores); no ``--no-build-isolation`` and no prior ``pip install meson ninja numpy`` needed.
Without clawpack the PyClaw rows are skipped with a message.

    python benchmarks/peers.py           # N = 1,000 / 4,000 / 16,000 (about 20 minutes)
    python benchmarks/peers.py --quick   # N = 200 / 400, once; search 100-400 to 5e-3 (smoke)

Prints a plain table, then the same as Markdown (:func:`markdown_rows`), and writes the
Markdown to ``benchmarks/results/peers.md`` (not with ``--quick`` unless ``--output`` is
given). ``markdown_rows()`` without a report returns that file's text, for the docs.
"""

from __future__ import annotations

import argparse
import contextlib
import datetime
import logging
import math
import os
import platform
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results" / "peers.md"

GAMMA = 1.4
X0, X1, X_DIAPHRAGM = 0.0, 1.0, 0.5
T_END = 0.2
CFL = 0.9
SOD_LEFT = {"rho": 1.0, "u": 0.0, "p": 1.0}
SOD_RIGHT = {"rho": 0.125, "u": 0.0, "p": 0.1}

SIZES = (1_000, 4_000, 16_000)
QUICK_SIZES = (200, 400)
QUICK_SEARCH = (100, 200, 400)  # 100 is not in the table: exercises the search's own runs
SEARCH = (1_000, 1_400, 2_000, 2_800, 4_000, 5_600, 8_000)  # issue 18's grid, factors sqrt 2
TOLERANCE = 2e-4
QUICK_TOLERANCE = 5e-3
TARGET_N = 16_000  # throughput target size
TARGET_TIME_RATIO = 2.0  # PyClaw Roe / emuscl time to accuracy, at least
TARGET_RATE_RATIO = 1.0  # emuscl / PyClaw Roe cell-updates/s, at least

EMUSCL = "emuscl"
GODUNOV_CFL = 0.8  # emuscl's second row with --step-rule godunov
ADAPTIVE = "adaptive"  # the limiter of emuscl's third row with --step-rule godunov
ROE = "PyClaw Roe"
HLLE = "PyClaw HLLE"

INSTALL_HINT = ("install it with: apt-get install gfortran && pip install 'emuscl[bench]' "
                "(clawpack==5.14.0 builds its Fortran extensions at install)")

_SOD_DECK = """\
title = "Sod shock tube, {n} cells (benchmarks/peers.py)"

[run]
t_end = {t_end!r}
cfl = {cfl!r}
order = 2
step_rule = "{step_rule}"
limiter = "{limiter}"

[boundary]
left = {{ type = "transmissive" }}
right = {{ type = "transmissive" }}

[[layers]]
material = "air"
x = [{x0!r}, {xd!r}]
cells = {half}
state = {{ rho = 1.0, u = 0.0, p = 1.0 }}

[[layers]]
material = "air"
x = [{xd!r}, {x1!r}]
cells = {half}
state = {{ rho = 0.125, u = 0.0, p = 0.1 }}
"""


# ------------------------------------------------------------------ the peer, optional


def load_pyclaw():
    """``(pyclaw, riemann, version, None)`` or ``(None, None, None, reason)``.

    PyClaw's logging configuration opens ``pyclaw.log`` in the current directory on
    import; the import is done in a temporary directory and that file handler closed
    (replaced by a NullHandler in place: ``Controller.verbosity`` indexes the handlers).
    """
    cwd = os.getcwd()
    scratch = tempfile.mkdtemp(prefix="emuscl-peers-")
    try:
        os.chdir(scratch)
        import clawpack
        from clawpack import pyclaw, riemann
        from clawpack.riemann import euler_hlle_1D, euler_with_efix_1D  # noqa: F401
        from clawpack.pyclaw.classic import classic1  # noqa: F401  (the Fortran step1)
    except Exception as exc:  # ImportError, or a broken Fortran extension
        return None, None, None, f"{type(exc).__name__}: {exc}"
    finally:
        os.chdir(cwd)
        for name in [None, *logging.root.manager.loggerDict]:
            logger = logging.getLogger(name)
            handlers = getattr(logger, "handlers", [])
            for k, handler in enumerate(handlers):
                if isinstance(handler, logging.FileHandler):  # in place: Controller
                    handler.close()                           # indexes these handlers
                    handlers[k] = logging.NullHandler()
        shutil.rmtree(scratch, ignore_errors=True)
    logging.getLogger("pyclaw").setLevel(logging.WARNING)
    version = getattr(clawpack, "__version__", None)
    if version is None:
        from importlib.metadata import version as dist_version

        version = dist_version("clawpack")
    return pyclaw, riemann, version, None


# ------------------------------------------------------------------ exact solution


def exact_sod(x, t, left=SOD_LEFT, right=SOD_RIGHT, x0=X_DIAPHRAGM, gamma=GAMMA):
    """Exact ideal-gas Riemann solution at Eulerian points ``x`` and time ``t > 0``.

    p* and u* come from :func:`emuscl.riemann.solution.solve`; each side is a shock or a
    centred rarefaction (Toro, Sections 4.4-4.5). Returns ``{"rho", "u", "p"}`` arrays.
    """
    from emuscl.materials import IdealGas
    from emuscl.riemann.solution import solve

    gas = IdealGas(gamma=gamma, source="benchmarks/peers.py")
    sol = solve((gas, dict(left)), (gas, dict(right)))
    if sol.vacuum:  # pragma: no cover - not for Sod
        raise ValueError("a vacuum opens: exact_sod samples only the star-state case")
    p_star, u_star = sol.p_star, sol.u_star
    xi = (np.asarray(x, dtype=float) - x0) / t
    out = {k: np.empty_like(xi) for k in ("rho", "u", "p")}
    on_left = xi < u_star
    # the right side is the left side mirrored: x -> -x, u -> -u
    for mask, state, sign in ((on_left, left, 1.0), (~on_left, right, -1.0)):
        rho, u, p = _left_side(sign * xi[mask], state["rho"], sign * state["u"], state["p"],
                               p_star, sign * u_star, gamma)
        out["rho"][mask], out["u"][mask], out["p"][mask] = rho, sign * u, p
    return out


def _left_side(xi, rho_k, u_k, p_k, p_star, u_star, g):
    """Sample the left wave (xi < u*) of the Riemann fan for the state (rho_k, u_k, p_k)."""
    c_k = math.sqrt(g * p_k / rho_k)
    rho = np.full_like(xi, rho_k)
    u = np.full_like(xi, u_k)
    p = np.full_like(xi, p_k)
    ratio = p_star / p_k
    if ratio > 1.0:  # shock
        gm = (g - 1.0) / (g + 1.0)
        rho_star = rho_k * (ratio + gm) / (gm * ratio + 1.0)
        speed = u_k - c_k * math.sqrt((g + 1.0) / (2.0 * g) * ratio + (g - 1.0) / (2.0 * g))
        star = xi >= speed
    else:  # rarefaction
        rho_star = rho_k * ratio ** (1.0 / g)
        c_star = c_k * ratio ** ((g - 1.0) / (2.0 * g))
        head, tail = u_k - c_k, u_star - c_star
        fan = (xi >= head) & (xi < tail)
        c = 2.0 / (g + 1.0) * (c_k + 0.5 * (g - 1.0) * (u_k - xi[fan]))
        u[fan] = 2.0 / (g + 1.0) * (c_k + 0.5 * (g - 1.0) * u_k + xi[fan])
        rho[fan] = rho_k * (c / c_k) ** (2.0 / (g - 1.0))
        p[fan] = p_k * (c / c_k) ** (2.0 * g / (g - 1.0))
        star = xi >= tail
    rho[star], u[star], p[star] = rho_star, u_star, p_star
    return rho, u, p


# ------------------------------------------------------------------ the codes


def sod_problem(n: int, step_rule: str = "paper", cfl: float = CFL, limiter: str = "paper"):
    """The emuscl deck: Sod on [0, 1], two air layers of n/2 cells, transmissive ends."""
    from emuscl.deck import parse_deck

    if n % 2:
        raise ValueError(f"N must be even (two layers of N/2 cells), got {n}")
    text = _SOD_DECK.format(n=n, half=n // 2, t_end=T_END, cfl=cfl, x0=X0, xd=X_DIAPHRAGM,
                            x1=X1, step_rule=step_rule, limiter=limiter)
    return parse_deck(text, f"sod-{n} (benchmarks/peers.py)", Path.cwd())


def emuscl_code(step_rule: str, cfl: float = CFL, limiter: str = "paper") -> str:
    """The table's name of an emuscl row: "emuscl" for the paper's rule at CFL and the
    paper's limiter; another limiter is added as " + NAME"."""
    code = EMUSCL if step_rule == "paper" and cfl == CFL else f"emuscl {step_rule} {cfl:g}"
    return code if limiter == "paper" else f"{code} + {limiter}"


class EmusclCase:
    def __init__(self, n: int, step_rule: str = "paper", cfl: float = CFL,
                 limiter: str = "paper"):
        self.n = n
        self.code = emuscl_code(step_rule, cfl, limiter)
        self.problem = sod_problem(n, step_rule, cfl, limiter)

    def warm_up(self) -> dict:
        """One run through riemann_errors: compiles (or loads) the kernels, gives L1."""
        from emuscl.verify import riemann_errors

        result = riemann_errors(self.problem, order=2)
        return {"L1_rho": result["L1_rho"], "steps": int(result["steps"]),
                "t": float(result["t"])}

    def timed(self) -> tuple[float, float, int]:
        """(wall and CPU time of the stepping loop, steps)."""
        from emuscl.simulation import Simulation

        sim = Simulation(self.problem)
        loop, cpu = sim._loop, []

        def timed_loop(*args, **kwargs):  # the loop .wall_time measures, on the CPU clock
            start = time.process_time()
            try:
                return loop(*args, **kwargs)
            finally:
                cpu.append(time.process_time() - start)

        sim._loop = timed_loop
        sim.run(None, progress=False)
        if abs(sim.t - T_END) > 1e-12:
            raise RuntimeError(f"emuscl stopped at t = {sim.t} instead of {T_END}")
        return sim.wall_time, cpu[0], sim.steps


class PyclawCase:
    def __init__(self, n: int, pyclaw, rs, code: str):
        self.n = n
        self.pyclaw = pyclaw
        self.rs = rs
        self.code = code

    def controller(self):
        pyclaw = self.pyclaw
        solver = pyclaw.ClawSolver1D(self.rs)
        solver.kernel_language = "Fortran"
        solver.order = 2
        solver.limiters = pyclaw.limiters.tvd.MC
        solver.cfl_desired = CFL
        solver.cfl_max = 1.0
        solver.max_steps = 10_000_000
        solver.dt_initial = 0.4 * (X1 - X0) / self.n  # CFL about 0.75 at the start
        solver.bc_lower[0] = pyclaw.BC.extrap
        solver.bc_upper[0] = pyclaw.BC.extrap
        x = pyclaw.Dimension(X0, X1, self.n, name="x")
        domain = pyclaw.Domain([x])
        state = pyclaw.State(domain, 3)
        state.problem_data["gamma"] = GAMMA
        state.problem_data["gamma1"] = GAMMA - 1.0
        xc = state.grid.x.centers
        left = xc < X_DIAPHRAGM
        rho = np.where(left, SOD_LEFT["rho"], SOD_RIGHT["rho"])
        u = np.where(left, SOD_LEFT["u"], SOD_RIGHT["u"])
        p = np.where(left, SOD_LEFT["p"], SOD_RIGHT["p"])
        state.q[0, :] = rho
        state.q[1, :] = rho * u
        state.q[2, :] = p / (GAMMA - 1.0) + 0.5 * rho * u * u
        claw = pyclaw.Controller()
        claw.tfinal = T_END
        claw.solution = pyclaw.Solution(state, domain)
        claw.solver = solver
        claw.num_output_times = 1
        claw.output_format = None
        claw.keep_copy = False
        claw.verbosity = 0
        return claw

    def _run(self):
        claw = self.controller()
        cpu = time.process_time()
        start = time.perf_counter()
        claw.run()
        wall = time.perf_counter() - start
        cpu = time.process_time() - cpu
        if abs(claw.solution.t - T_END) > 1e-12:
            raise RuntimeError(f"{self.code} stopped at t = {claw.solution.t}")
        return claw, wall, cpu

    def warm_up(self) -> dict:
        claw, _, _ = self._run()
        state = claw.solution.state
        xc = state.grid.x.centers
        dx = state.grid.delta[0]
        exact = exact_sod(xc, claw.solution.t)
        return {"L1_rho": float(np.sum(np.abs(state.q[0] - exact["rho"])) * dx),
                "steps": int(claw.solver.status["numsteps"]), "t": float(claw.solution.t)}

    def timed(self) -> tuple[float, float, int]:
        claw, wall, cpu = self._run()
        return wall, cpu, int(claw.solver.status["numsteps"])


def make_cases(n: int, peer, rules=(("paper", CFL, "paper"),)) -> list:
    cases = [EmusclCase(n, rule, cfl, limiter) for rule, cfl, limiter in rules]
    pyclaw, riemann = peer[0], peer[1]
    if pyclaw is not None:
        cases.append(PyclawCase(n, pyclaw, riemann.euler_with_efix_1D, ROE))
        cases.append(PyclawCase(n, pyclaw, riemann.euler_hlle_1D, HLLE))
    return cases


def measure(cases, repeat: int, budget: float | None = None, log=print,
            warm: list[dict] | None = None) -> list[dict]:
    """Warm up every case (and take its L1), then time them interleaved; best of repeat.

    With ``budget`` (seconds), a case stops repeating once its timed runs add up to more
    than that (it always has at least one). ``warm`` gives the warm-up results
    (:meth:`warm_up`) of cases already run once."""
    rows = []
    for k, case in enumerate(cases):
        if warm is not None:
            info = warm[k]
        else:
            start = time.perf_counter()
            info = dict(case.warm_up(), warm_s=time.perf_counter() - start)
            log(f"  {case.code:<12} N = {case.n:>6}: L1(rho) = {info['L1_rho']:.3e}, "
                f"{info['steps']} steps (warm-up {info['warm_s']:.2f} s)")
        rows.append({"code": case.code, "N": case.n, "L1_rho": info["L1_rho"],
                     "steps": info["steps"], "walls": [], "cpus": [], "warm_s": info.get("warm_s")})
    for _ in range(repeat):
        for case, row in zip(cases, rows):
            if budget is not None and row["walls"] and sum(row["walls"]) > budget:
                continue
            wall, cpu, steps = case.timed()
            if steps != row["steps"]:
                raise RuntimeError(f"{case.code}, N = {case.n}: {steps} steps timed, "
                                   f"{row['steps']} in the warm-up")
            row["walls"].append(wall)
            row["cpus"].append(cpu)
    for row in rows:
        best = min(row["walls"])
        row["wall_s"] = best
        row["cpu_s"] = min(row["cpus"])
        row["spread"] = max(row["walls"]) / best - 1.0
        row["cell_updates_per_s"] = row["N"] * row["steps"] / best
        log(f"  {row['code']:<12} N = {row['N']:>6}: best {best:.3f} s of "
            f"{len(row['walls'])} ({', '.join(f'{w:.3f}' for w in row['walls'])}), "
            f"{row['cell_updates_per_s'] / 1e6:.2f} M cell-updates/s")
    return rows


def time_to_accuracy(code: str, make_case, rows: list[dict], search, tolerance: float,
                     repeat: int, budget: float, log=print) -> dict:
    """The smallest N of ``search`` whose L1(rho) <= tolerance, with its best wall time.

    Reuses the measured ``rows`` (same code and N); other sizes are run once for their L1
    (the warm-up) and only the one that reaches the tolerance is then timed
    (:func:`measure`)."""
    known = {r["N"]: r for r in rows if r["code"] == code}
    tried = []
    for n in search:
        row = known.get(n)
        if row is None:
            case = make_case(n)
            start = time.perf_counter()
            info = dict(case.warm_up(), warm_s=time.perf_counter() - start)
            log(f"  {code:<12} N = {n:>6}: L1(rho) = {info['L1_rho']:.3e}, "
                f"{info['steps']} steps ({info['warm_s']:.1f} s, warm-up)")
            if info["L1_rho"] <= tolerance:  # that run was its warm-up: now time it
                row = measure([case], repeat, budget, log=log, warm=[info])[0]
            else:
                tried.append((n, info["L1_rho"]))
                continue
        if row["L1_rho"] <= tolerance:
            return {"code": code, "reached": True, "N": n, "L1_rho": row["L1_rho"],
                    "steps": row["steps"], "wall_s": row["wall_s"], "cpu_s": row["cpu_s"],
                    "runs": len(row["walls"]), "tried": tried}
        tried.append((n, row["L1_rho"]))
    n, err = tried[-1]
    return {"code": code, "reached": False, "N": n, "L1_rho": err, "steps": None,
            "wall_s": math.nan, "cpu_s": math.nan, "runs": 0, "tried": tried}


def retime_together(accuracy: list[dict], makers: dict, repeat: int, budget: float,
                    log=print) -> None:
    """Time the sizes that reached the tolerance again, all codes interleaved in one
    :func:`measure` (their first timings come from different phases of the run, the table
    or the search, under whatever load each phase had), and keep these times."""
    reached = [a for a in accuracy if a["reached"]]
    if len(reached) < 2:
        return
    log("time to accuracy, the sizes that reach it timed again together:")
    cases = [makers[a["code"]](a["N"]) for a in reached]
    warm = [{"L1_rho": a["L1_rho"], "steps": a["steps"]} for a in reached]
    for a, row in zip(reached, measure(cases, repeat, budget, log=log, warm=warm)):
        a.update(wall_s=row["wall_s"], cpu_s=row["cpu_s"], runs=len(row["walls"]))


# ------------------------------------------------------------------ report


def targets(rows: list[dict], accuracy: list[dict], target_n: int) -> list[dict]:
    """The issue's two targets for every emuscl row, with the measured ratios (None where
    not measurable)."""
    by = {(r["code"], r["N"]): r for r in rows}
    acc = {a["code"]: a for a in accuracy}
    codes = [a["code"] for a in accuracy if a["code"].startswith(EMUSCL)]
    out = []
    for code in codes:
        e, roe = acc.get(code), acc.get(ROE)
        ratio = ratio_cpu = None
        if e and roe and e["reached"] and roe["reached"]:
            ratio = roe["wall_s"] / e["wall_s"]
            ratio_cpu = roe["cpu_s"] / e["cpu_s"]
        out.append({"target": f"time to L1(rho) <= tol: PyClaw Roe / {code}",
                    "goal": f">= {TARGET_TIME_RATIO:g}", "ratio": ratio, "ratio_cpu": ratio_cpu,
                    "met": None if ratio is None else ratio >= TARGET_TIME_RATIO,
                    "factor": None if ratio is None else TARGET_TIME_RATIO / ratio})
    for code in codes:
        e, roe = by.get((code, target_n)), by.get((ROE, target_n))
        ratio = ratio_cpu = None
        if e and roe:
            ratio = e["cell_updates_per_s"] / roe["cell_updates_per_s"]
            ratio_cpu = roe["cpu_s"] / roe["steps"] * e["steps"] / e["cpu_s"]
        out.append({"target": f"cell-updates/s at N = {target_n:,}, one core: {code} / "
                              "PyClaw Roe", "goal": ">= 1", "ratio": ratio,
                    "ratio_cpu": ratio_cpu,
                    "met": None if ratio is None else ratio >= TARGET_RATE_RATIO,
                    "factor": None if ratio is None else TARGET_RATE_RATIO / ratio})
    return out


def machine() -> str:
    cpu = platform.processor() or platform.machine()
    with contextlib.suppress(OSError):
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    return f"{cpu}, {os.cpu_count()} logical cores"


def _fmt(value, spec, missing="n/a"):
    return missing if value is None or (isinstance(value, float) and math.isnan(value)) \
        else format(value, spec)


def _table_lines(report) -> tuple[list, list[list[str]]]:
    heads = ["code", "N", "steps", "best wall (s)", "best CPU (s)", "M cell-updates/s",
             "L1(rho)", "runs", "spread"]
    cells = [[r["code"], f"{r['N']:,}", f"{r['steps']:,}", f"{r['wall_s']:.3f}",
              f"{r['cpu_s']:.3f}", f"{r['cell_updates_per_s'] / 1e6:.2f}", f"{r['L1_rho']:.3e}",
              str(len(r["walls"])), f"{100 * r['spread']:.0f}%"] for r in report["rows"]]
    return heads, cells


def _accuracy_lines(report) -> tuple[list, list[list[str]]]:
    heads = ["code", f"smallest N with L1(rho) <= {report['tolerance']:g}", "L1(rho)",
             "steps", "best wall (s)", "best CPU (s)", "runs"]
    cells = []
    for a in report["accuracy"]:
        if a["reached"]:
            cells.append([a["code"], f"{a['N']:,}", f"{a['L1_rho']:.3e}", f"{a['steps']:,}",
                          f"{a['wall_s']:.3f}", f"{a['cpu_s']:.3f}", str(a["runs"])])
        else:
            cells.append([a["code"], f"not reached (N <= {a['N']:,})", f"{a['L1_rho']:.3e}",
                          "-", "-", "-", "-"])
    return heads, cells


def _target_lines(report) -> tuple[list, list[list[str]]]:
    heads = ["target", "goal", "measured (wall)", "met", "factor to go",
             "measured (CPU time)"]
    cells = []
    for t in report["targets"]:
        met = "n/a" if t["met"] is None else ("yes" if t["met"] else "no")
        factor = "-" if t["met"] in (None, True) else f"{t['factor']:.2f}x"
        cells.append([t["target"], t["goal"], _fmt(t["ratio"], ".3f"), met, factor,
                      _fmt(t.get("ratio_cpu"), ".3f")])
    return heads, cells


def _plain(heads, cells) -> str:
    widths = [max(len(h), *(len(c[i]) for c in cells)) if cells else len(h)
              for i, h in enumerate(heads)]
    lines = ["  ".join(h.ljust(w) for h, w in zip(heads, widths)),
             "  ".join("-" * w for w in widths)]
    lines += ["  ".join(c.ljust(w) for c, w in zip(row, widths)) for row in cells]
    return "\n".join(lines)


def _markdown(heads, cells) -> str:
    esc = lambda text: str(text).replace("|", "\\|")
    lines = ["| " + " | ".join(esc(h) for h in heads) + " |",
             "|" + "|".join("---" for _ in heads) + "|"]
    lines += ["| " + " | ".join(esc(c) for c in row) + " |" for row in cells]
    return "\n".join(lines)


def _header(report) -> str:
    peer = (f"clawpack {report['clawpack']}" if report["clawpack"]
            else f"PyClaw skipped ({report['skip_reason']})")
    rules = ", ".join(f"{rule} at {cfl:g}" + ("" if limiter == "paper" else f" + {limiter}")
                      for rule, cfl, limiter in report["rules"])
    return (f"Sod's shock tube (gamma {GAMMA}, [0, 1], t = {T_END}, CFL {CFL}; emuscl's "
            f"step rules: {rules}); "
            f"{report['machine']}; Python {platform.python_version()}, numba "
            f"{report['numba']}, emuscl {report['emuscl']}, {peer}; emuscl on "
            f"{report['threads']} thread(s); best of {report['repeat']} after a warm-up; "
            f"{report['date']}; load average at start {report['load']}.")


def plain_text(report) -> str:
    parts = [_header(report), "", _plain(*_table_lines(report)), "",
             _plain(*_accuracy_lines(report))]
    if report["targets"]:
        parts += ["", _plain(*_target_lines(report))]
    return "\n".join(parts)


def markdown_rows(report: dict | None = None) -> str:
    """The Markdown of a report (tables and a line on the set-up).

    Without a report: the text of ``benchmarks/results/peers.md`` as last written by a
    full run (FileNotFoundError if there is none)."""
    if report is None:
        return RESULTS.read_text(encoding="utf-8")
    parts = [_header(report), "", _markdown(*_table_lines(report)), "",
             _markdown(*_accuracy_lines(report))]
    if report["targets"]:
        parts += ["", _markdown(*_target_lines(report))]
    parts += ["", "Cell-updates/s = N x steps / best wall time. emuscl's CFL bound is "
              "dt <= CFL dm / (2 rho c) with the paper's rule (5.10) and dt <= CFL dm / (rho c) "
              "with `step_rule = \"godunov\"`, PyClaw's max(|u| + c) dt / dx <= CFL: at the "
              "same CFL emuscl's paper rule takes about 2.5x the steps. L1(rho) is over x against the exact "
              "solution; \"runs\" counts the timed runs after the warm-up, \"spread\" is the "
              "slowest over the best, minus one. \"best CPU\" is the least process CPU "
              "time of a timed run (emuscl: the run loop of `Simulation.run` that its "
              "wall time measures, the file's creation and reading back excluded; PyClaw: "
              "`Controller.run`): on a machine "
              "shared with other jobs it is less disturbed than the wall time, which counts "
              "the time the process waits for a core. "
              "Generated by `python benchmarks/peers.py`."]
    return "\n".join(parts) + "\n"


def _emuscl_version(module) -> str:
    version = getattr(module, "__version__", None)
    if version is None:
        from importlib.metadata import PackageNotFoundError, version as dist_version

        try:
            version = dist_version("emuscl")
        except PackageNotFoundError:  # pragma: no cover - run from a source tree
            version = "?"
    return version


def run(quick: bool = False, repeat: int | None = None, threads: int = 1,
        budget: float = 60.0, tolerance: float | None = None, log=print,
        step_rule: str = "paper", search=None, sizes=None) -> dict:
    os.environ["EMUSCL_THREADS"] = str(threads)
    import numba

    import emuscl

    peer = load_pyclaw()
    pyclaw, riemann, version, reason = peer
    if pyclaw is None:
        log(f"PyClaw not available ({reason}): its rows are skipped; {INSTALL_HINT}.")
    sizes = sizes or (QUICK_SIZES if quick else SIZES)
    search = search or (QUICK_SEARCH if quick else SEARCH)
    rules = [("paper", CFL, "paper")]
    if step_rule == "godunov":
        rules += [("godunov", GODUNOV_CFL, "paper"), ("godunov", GODUNOV_CFL, ADAPTIVE)]
    repeat = repeat if repeat is not None else (1 if quick else 3)
    tolerance = tolerance if tolerance is not None else (QUICK_TOLERANCE if quick else TOLERANCE)
    try:
        load = "{:.2f} {:.2f} {:.2f}".format(*os.getloadavg())
    except OSError:  # pragma: no cover
        load = "n/a"
    report = {"machine": machine(), "numba": numba.__version__,
              "emuscl": _emuscl_version(emuscl), "clawpack": version,
              "skip_reason": reason, "threads": threads, "repeat": repeat, "load": load,
              "date": datetime.date.today().isoformat(), "tolerance": tolerance,
              "rules": rules, "rows": [], "accuracy": [], "targets": []}
    for n in sizes:
        log(f"N = {n:,}")
        report["rows"] += measure(make_cases(n, peer, rules), repeat, log=log)
    log(f"time to L1(rho) <= {tolerance:g} (N in {', '.join(f'{n:,}' for n in search)})")
    makers = [(emuscl_code(rule, cfl, limiter),
               lambda n, rule=rule, cfl=cfl, limiter=limiter: EmusclCase(n, rule, cfl, limiter))
              for rule, cfl, limiter in rules]
    if pyclaw is not None:
        makers += [(ROE, lambda n: PyclawCase(n, pyclaw, riemann.euler_with_efix_1D, ROE)),
                   (HLLE, lambda n: PyclawCase(n, pyclaw, riemann.euler_hlle_1D, HLLE))]
    for code, make in makers:
        report["accuracy"].append(time_to_accuracy(code, make, report["rows"], search,
                                                   tolerance, repeat, budget, log=log))
    retime_together(report["accuracy"], dict(makers), repeat, budget, log=log)
    if pyclaw is not None:
        report["targets"] = targets(report["rows"], report["accuracy"], max(sizes))
    return report


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true",
                        help="N = 200 / 400, once, tolerance 5e-3 (smoke test)")
    parser.add_argument("--repeat", type=int, default=None,
                        help="timed runs per case, the best kept (default 3; 1 with --quick)")
    parser.add_argument("--threads", type=int, default=1,
                        help="emuscl threads (EMUSCL_THREADS; default 1, like PyClaw)")
    parser.add_argument("--budget", type=float, default=60.0,
                        help="seconds of repeats for a time-to-accuracy size not in the table")
    parser.add_argument("--tolerance", type=float, default=None,
                        help="L1(rho) of the time to accuracy (default 2e-4; 5e-3 with --quick)")
    parser.add_argument("--output", type=Path, default=None,
                        help=f"Markdown file (default {RESULTS.relative_to(HERE.parent)}; "
                             "none with --quick)")
    parser.add_argument("--no-write", action="store_true", help="write no Markdown file")
    parser.add_argument("--step-rule", choices=("paper", "godunov"), default="paper",
                        help=f"godunov: also emuscl with step_rule = \"godunov\" at cfl "
                             f"{GODUNOV_CFL:g}, with the paper's limiter and with "
                             f"limiter = \"{ADAPTIVE}\", beside the paper's rule at {CFL:g}")
    parser.add_argument("--search", type=lambda t: tuple(int(n) for n in t.split(",")),
                        default=None, metavar="N,N,...",
                        help="the sizes of the time to accuracy (default "
                             f"{','.join(map(str, SEARCH))})")
    parser.add_argument("--sizes", type=lambda t: tuple(int(n) for n in t.split(",")),
                        default=None, metavar="N,N,...",
                        help=f"the table's sizes (default {','.join(map(str, SIZES))})")
    args = parser.parse_args(argv)
    start = time.perf_counter()
    report = run(quick=args.quick, repeat=args.repeat, threads=args.threads,
                 budget=args.budget, tolerance=args.tolerance, step_rule=args.step_rule,
                 search=args.search, sizes=args.sizes)
    print()
    print(plain_text(report))
    print()
    text = markdown_rows(report)
    print(text)
    output = args.output if args.output is not None else (None if args.quick else RESULTS)
    if output is not None and not args.no_write:
        output.parent.mkdir(parents=True, exist_ok=True)
        output.write_text(text, encoding="utf-8")
        print(f"wrote {output}")
    print(f"total {time.perf_counter() - start:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
