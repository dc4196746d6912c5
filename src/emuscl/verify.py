"""Verification against exact solutions: error norms, convergence studies, the report.

Two families of exact solutions are used:

* Riemann problems: the exact solver (:mod:`emuscl.riemann.solution`) sampled at the
  cells' mass coordinates; the L1 norm is taken over x, ``sum |q_j - q(mu_j)| dx_j``.
* Smooth simple waves: a right-moving simple wave of the p-system ``V_t = u_mu``,
  ``u_t = -P(V)_mu`` on an isentrope (gas), the Tait curve (water) or the elastic branch
  (solid below yield). ``V`` is constant along the characteristics
  ``mu = mu_0 + C(V_0(mu_0)) t`` and ``u = J - Phi(V)`` with ``Phi' = C``; before the
  wave breaks the solution is smooth and known exactly. Cell averages (exact Gauss
  quadrature of the initial data) are compared with exact cell averages.

On top of these norms sits the verification suite (:func:`run_suite`, ``emuscl verify
[--quick] [-o DIR]`` through :func:`verify_cli`): every Riemann problem of
:data:`RIEMANN_CASES` at three or more resolutions and both orders, the smooth-wave order
study, conservation audits, and the paper's Sections 6.2 and 6.3, each judged by
:func:`check` against a stated expectation; :func:`write_report` writes ``report.md``
and its PNG figures. The exit code is 0 when every check passes and 1 otherwise.
"""

from __future__ import annotations

import math
import operator
import os
import time
import warnings
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
from numba import njit

from . import materials as mats
from .eos import curve_lagrangian_c2, tangent_modulus
from .jit import JIT_ALLOCATING
from .errors import InputError
from .scheme.grid import BC_TRANSMISSIVE, C_DM, C_E, C_P, C_U, C_V, N_XM, N_XP, build_grid

_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(6)


# ------------------------------------------------------------------ Riemann problems


def riemann_errors(problem, order: int | None = None, refine: int = 1, *,
                   dataset: bool = True) -> dict:
    """Run a Riemann deck and measure L1 errors of rho, u, p against the exact solution.

    Returns a dict with ``n_cells``, ``L1_rho``, ``L1_u``, ``L1_p`` (SI units times m),
    ``vacuum`` (exact), and, when a vacuum opens, the computed and exact border
    positions ``x_minus``, ``x_plus``, ``x_minus_exact``, ``x_plus_exact`` and the
    largest cell width next to them, plus the dataset under ``ds``; ``final`` holds the
    last state's cell arrays ``x, rho, u, p`` and ``open_vacuums`` the number of open
    vacuum nodes at the end.

    ``dataset=False`` skips the output file: the steps are taken by
    :func:`emuscl.scheme.driver.advance_to` directly (the same kernels and time-step sequence
    as :meth:`Simulation.run` for a deck without extra frames) and ``ds`` is None. It
    saves the NetCDF writing and reading, most of the cost of a small run.
    """
    from .deck import riemann_layers
    from .riemann.solution import solve
    from .scheme.grid import NI_VAC
    from .simulation import Simulation

    problem = problem.with_refine(refine).with_run(order=order)
    (mat_l, state_l), (mat_r, state_r) = riemann_layers(problem)
    exact = solve((mat_l, state_l), (mat_r, state_r))
    sim = Simulation(problem)
    interface = sim.setup.layer_nodes[0][1]
    x0 = float(sim.grid.node_f[N_XM, interface])
    mu_edges = np.concatenate([[0.0], np.cumsum(sim.grid.cell_f[C_DM])])
    mu_edges -= mu_edges[interface]
    if dataset:
        ds = sim.run(None, progress=False)
        t = float(ds.time[-1])
        final = {name: ds[name][-1].values for name in ("x", "rho", "u", "p")}
        x_minus = ds.x_minus[-1].values
        x_plus = ds.x_plus[-1].values
        open_vacuums = int(ds.vacuum[-1].values.astype(bool).sum())
    else:
        ds = None
        t = _advance_to_end(sim)
        cells, nodes = sim.frame_arrays()
        final = {name: cells[name] for name in ("x", "rho", "u", "p")}
        x_minus = nodes["x_minus"]
        x_plus = nodes["x_plus"]
        open_vacuums = int(np.count_nonzero(sim.grid.node_i[NI_VAC]))
    mu_c = 0.5 * (mu_edges[1:] + mu_edges[:-1])
    ref = exact.sample(mu_c, t, rho_ref=1.0)
    dx = x_minus[1:] - x_plus[:-1]
    result = dict(n_cells=int(problem.total_cells), t=t, vacuum=bool(exact.vacuum), ds=ds,
                  exact=exact, steps=sim.steps, final=final, reference=ref,
                  open_vacuums=open_vacuums)
    for name in ("rho", "u", "p"):
        result[f"L1_{name}"] = float(np.sum(np.abs(final[name] - ref[name]) * dx))
    if exact.vacuum:
        result["x_minus"] = float(x_minus[interface])
        result["x_plus"] = float(x_plus[interface])
        result["x_minus_exact"] = x0 + exact.u_star_left * t
        result["x_plus_exact"] = x0 + exact.u_star_right * t
        result["dx_border"] = float(max(dx[interface - 1], dx[interface]))
    return result


def _advance_to_end(sim) -> float:
    """Step ``sim`` to its t_end without output (see :func:`riemann_errors`); returns t."""
    from .errors import NumericalFailure
    from .scheme.driver import advance_to
    from .scheme.grid import STEP_OK

    problem = sim.problem
    chunk, steps = advance_to(sim.grid, problem.t_end, sim.settings, t=sim.t)
    sim.steps += steps
    sim.t = chunk.t
    if chunk.status != STEP_OK:
        raise NumericalFailure(f"{problem.deck_path or problem.title}: step failed at "
                               f"t = {chunk.t:.6e} s (status {chunk.status})")
    return chunk.t


def observed_orders(n_cells, errors) -> list[float]:
    """log(e_k/e_{k+1}) / log(N_{k+1}/N_k) between successive refinements."""
    return [math.log(errors[k] / errors[k + 1]) / math.log(n_cells[k + 1] / n_cells[k])
            for k in range(len(errors) - 1)]


# ------------------------------------------------------------------ smooth simple waves


@dataclass(frozen=True)
class SimpleWave:
    """A right-moving simple wave on a single-valued curve P(V) of one material row."""

    params: np.ndarray
    row: int
    V_ref: float  # the undisturbed state
    P_ref: float
    amplitude: float  # relative volume perturbation
    length: float  # mass length of the domain, kg/m^2
    entropy: float = 0.0  # gas: P V^gamma

    def lagrangian_c(self, V):
        V = np.asarray(V, dtype=float)
        phase = int(self.params[self.row, mats.PHASE])
        if phase == mats.GAS:
            gamma = self.params[self.row, mats.GAMMA]
            return np.sqrt(gamma * self.entropy * V ** (-gamma - 1.0))
        a_s = tangent_modulus(self.params, self.row, self.V_ref)
        m, beta = _curve_mb(self.params, self.row)
        shear = self.params[self.row, mats.SHEAR_G] if phase == mats.SOLID else 0.0
        delta = np.ascontiguousarray(np.ravel(np.log(self.V_ref / V)), dtype=np.float64)
        c2 = _curve_c2_many(a_s, beta, shear, self.V_ref, delta).reshape(np.shape(V))
        return np.sqrt(c2)

    def pressure(self, V):
        V = np.asarray(V, dtype=float)
        phase = int(self.params[self.row, mats.PHASE])
        if phase == mats.GAS:
            gamma = self.params[self.row, mats.GAMMA]
            return self.entropy * V ** (-gamma)
        a_s = tangent_modulus(self.params, self.row, self.V_ref)
        m, beta = _curve_mb(self.params, self.row)
        shear = self.params[self.row, mats.SHEAR_G] if phase == mats.SOLID else 0.0
        delta = np.log(self.V_ref / V)
        return self.P_ref + a_s * np.expm1(beta * delta) / beta + (4.0 / 3.0) * shear * delta

    def phi(self, V):
        """Phi(V) = int_{V_ref}^{V} C dV by Gauss-Legendre (the integrand is analytic)."""
        V = np.atleast_1d(np.asarray(V, dtype=float))
        x, w = np.polynomial.legendre.leggauss(12)
        mid = 0.5 * (V + self.V_ref)
        half = 0.5 * (V - self.V_ref)
        points = mid[:, None] + half[:, None] * x[None, :]
        return (self.lagrangian_c(points) * w[None, :]).sum(axis=1) * half

    def initial_volume(self, mu):
        s = np.asarray(mu, dtype=float) / self.length
        bump = np.where((s > 0.1) & (s < 0.5), np.sin(np.pi * (s - 0.1) / 0.4) ** 4, 0.0)
        return self.V_ref * (1.0 - self.amplitude * bump)

    def volume(self, mu, t):
        """Exact V(mu, t): solve mu = mu0 + C(V0(mu0)) t for mu0 by bisection."""
        mu = np.asarray(mu, dtype=float)
        c_ref = float(self.lagrangian_c(self.V_ref))
        lo = mu - 2.0 * c_ref * t - 1e-9 * self.length
        hi = mu.copy()
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            arrived = mid + self.lagrangian_c(self.initial_volume(mid)) * t
            upper = arrived > mu
            hi = np.where(upper, mid, hi)
            lo = np.where(upper, lo, mid)
        return self.initial_volume(0.5 * (lo + hi))

    def velocity(self, V):
        return -self.phi(V)

    def cell_averages(self, mu_edges, t):
        """Exact mass averages of V, u, and (gas) E over every cell at time t."""
        left = mu_edges[:-1]
        half = 0.5 * np.diff(mu_edges)
        points = (left + half)[:, None] + half[:, None] * _GAUSS_X[None, :]
        V = self.volume(points.ravel(), t).reshape(points.shape)
        u = self.velocity(V.ravel()).reshape(points.shape)
        avg = lambda q: 0.5 * (q * _GAUSS_W[None, :]).sum(axis=1)
        out = dict(V=avg(V), u=avg(u))
        if int(self.params[self.row, mats.PHASE]) == mats.GAS:
            gamma = self.params[self.row, mats.GAMMA]
            P = self.pressure(V)
            out["E"] = avg(P * V / (gamma - 1.0) + 0.5 * u * u)
        out["P"] = avg(self.pressure(V))
        return out


@njit(**JIT_ALLOCATING)
def _curve_c2_many(a_s, beta, shear, v_ref, delta):
    """:func:`emuscl.eos.curve_lagrangian_c2` on the elastic branch at every delta."""
    out = np.empty(delta.size)
    for i in range(delta.size):
        out[i] = curve_lagrangian_c2(a_s, beta, shear, -1.0, 1.0, v_ref, delta[i])
    return out


def _curve_mb(params, row):
    phase = int(params[row, mats.PHASE])
    if phase == mats.SOLID:
        return params[row, mats.BULK_M], params[row, mats.BETA]
    alpha = params[row, mats.TAIT_ALPHA]
    return alpha * params[row, mats.TAIT_K] * params[row, mats.P_A], alpha


SMOOTH_CASES = {
    # material, rho, p, relative amplitude; t_end is 25 % of the domain's crossing time
    "gas": (mats.IdealGas(gamma=1.4), 1.0, 1.0e5, 0.02),
    "water": (mats.LIBRARY["water"], None, 1.0e6, 2.0e-3),
    "solid": (mats.LIBRARY["steel"], None, 1.0e5, 1.0e-3),
}


def smooth_wave(case: str) -> SimpleWave:
    material, rho, p, amplitude = SMOOTH_CASES[case]
    params = mats.pack([material])
    if isinstance(material, mats.Water):
        from .eos import water_volume

        rho = 1.0 / water_volume(params, 0, p)
    elif rho is None:  # solid at the reference state with zero shear
        rho = material.rho_a * (1.0 + (p - material.p_a) * material.beta / material.m) ** (1.0 / material.beta)
    V = 1.0 / rho
    entropy = p * V ** material.gamma if isinstance(material, mats.IdealGas) else 0.0
    return SimpleWave(params=params, row=0, V_ref=V, P_ref=p, amplitude=amplitude,
                      length=rho * 1.0, entropy=entropy)


def smooth_errors(case: str, n_cells: int, order: int, cfl: float = 0.8) -> dict:
    """Run the smooth simple wave of ``case`` on ``n_cells`` and return L1 errors of the
    cell averages of V and u (in mass, integrated over x-length 1 m of domain)."""
    from .scheme.driver import StepSettings, advance_to
    from .scheme.grid import STEP_OK

    wave = smooth_wave(case)
    mu_edges = np.linspace(0.0, wave.length, n_cells + 1)
    init = wave.cell_averages(mu_edges, 0.0)
    is_gas = "E" in init
    grid = build_grid(wave.params, np.zeros(n_cells, dtype=np.int64), np.zeros(n_cells, dtype=np.int64),
                      np.diff(mu_edges), init["V"], init["u"], init["E"] if is_gas else None,
                      init["P"], 0.0, [BC_TRANSMISSIVE, BC_TRANSMISSIVE], [[0.0, 0.0]], [[0.0, 0.0]])
    if not is_gas:
        # pressure of the averaged volume on the curve through the reference state
        grid.cell_f[C_P] = wave.pressure(grid.cell_f[C_V])
    c_ref = float(wave.lagrangian_c(wave.V_ref))
    t_end = 0.25 * wave.length / c_ref
    settings = StepSettings(cfl=cfl, order=order, vacuum_epsilon=1e-12)
    chunk, steps = advance_to(grid, t_end, settings)
    if chunk.status != STEP_OK:
        raise RuntimeError(f"smooth {case} run failed at t = {chunk.t}: status {chunk.status}")
    exact = wave.cell_averages(mu_edges, t_end)
    dm = np.diff(mu_edges)
    return dict(n_cells=n_cells, steps=steps, t=t_end,
                L1_V=float(np.sum(np.abs(grid.cell_f[C_V] - exact["V"]) * dm)),
                L1_u=float(np.sum(np.abs(grid.cell_f[C_U] - exact["u"]) * dm) / wave.length),
                scale_u=float(np.max(np.abs(exact["u"]))))


# ================================================================== the verification suite
#
# ``emuscl verify`` runs the studies below, turns every result into pass/fail checks with
# a stated expectation (:func:`check`), and writes ``report.md`` with PNG figures.

#: The report's file name inside the output directory.
REPORT_NAME = "report.md"
#: The report's first line (also how an existing report is recognised before cleaning).
REPORT_HEADING = "# emuscl verification report"


@dataclass(frozen=True)
class Check:
    """One pass/fail verdict: ``measured`` against ``expectation``."""

    section: str
    name: str
    expectation: str
    measured: str
    passed: bool


_RELATIONS = {"<": operator.lt, "<=": operator.le, ">": operator.gt, ">=": operator.ge}
_RELATION_TEXT = {"<": "<", "<=": "≤", ">": ">", ">=": "≥"}


def _fmt(value, digits: int = 3) -> str:
    """A number for the report: ``%.{digits}g``, with None/NaN spelled out."""
    if value is None:
        return "none"
    if isinstance(value, (bool, np.bool_)):
        return "yes" if value else "no"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    try:
        value = float(value)
    except (TypeError, ValueError):
        return str(value)
    if math.isnan(value):
        return "nan"
    if math.isinf(value):
        return "inf" if value > 0 else "-inf"
    return f"{value:.{digits}g}"


def check(section: str, name: str, value, relation: str, bound, *, unit: str = "",
          digits: int = 3, expectation: str | None = None, measured: str | None = None) -> Check:
    """Judge ``value relation bound`` and return the :class:`Check`.

    ``relation`` is one of ``<``, ``<=``, ``>``, ``>=`` (``bound`` a number), ``within``
    (``bound = (target, tolerance)``: ``|value - target| <= tolerance``), ``between``
    (``bound = (lo, hi)``: ``lo <= value <= hi``) or ``is`` (``bound`` a bool: the value's
    truth must equal it). A value that is None, NaN or infinite fails every numeric
    relation. ``expectation`` / ``measured`` replace the generated texts.

    >>> check("demo", "order", 1.95, ">=", 1.8).passed
    True
    >>> check("demo", "deliberately failing", 2.0, "<=", 1.0).passed
    False
    """
    u = f" {unit}" if unit else ""
    if relation == "is":
        passed = bool(value) == bool(bound)
        text = f"{'yes' if bound else 'no'}"
        shown = _fmt(bool(value))
    else:
        number = None
        try:
            number = float(value)
        except (TypeError, ValueError):
            pass
        finite = number is not None and math.isfinite(number)
        if relation in _RELATIONS:
            passed = finite and bool(_RELATIONS[relation](number, float(bound)))
            text = f"{_RELATION_TEXT[relation]} {_fmt(bound, digits)}{u}"
        elif relation == "within":
            target, tol = bound
            passed = finite and abs(number - float(target)) <= float(tol)
            text = f"{_fmt(target, max(digits, 6))} ± {_fmt(tol, 2)}{u}"
        elif relation == "between":
            lo, hi = bound
            passed = finite and float(lo) <= number <= float(hi)
            text = f"in [{_fmt(lo, digits)}, {_fmt(hi, digits)}]{u}"
        else:
            raise ValueError(f"unknown relation {relation!r}")
        shown = f"{_fmt(value, digits)}{u}"
    return Check(section, name, expectation if expectation is not None else text,
                 measured if measured is not None else shown, bool(passed))


def exit_code(checks) -> int:
    """0 when every check passed, 1 otherwise (also 1 for no checks at all)."""
    checks = list(checks)
    return 0 if checks and all(c.passed for c in checks) else 1


# ------------------------------------------------------------------ the problems


def examples_dir() -> Path:
    """The directory of the example decks: ``$EMUSCL_EXAMPLES``, the source tree's
    ``examples/`` next to ``src/``, or ``./examples``."""
    candidates = []
    if os.environ.get("EMUSCL_EXAMPLES"):
        candidates.append(Path(os.environ["EMUSCL_EXAMPLES"]))
    candidates += [Path(__file__).resolve().parents[2] / "examples", Path.cwd() / "examples"]
    for candidate in candidates:
        if (candidate / "riemann_I.toml").is_file():
            return candidate
    raise InputError("emuscl verify: the example decks were not found (looked for "
                     "examples/riemann_I.toml in " + ", ".join(str(c) for c in candidates)
                     + "); run from the source tree or set EMUSCL_EXAMPLES")


@dataclass(frozen=True)
class RiemannCase:
    """A Riemann problem of the test set: a two-layer deck under ``examples/``."""

    key: str  # figure and anchor names
    deck: str  # relative to examples/
    label: str  # short name for tables
    materials: str  # e.g. "steel | water"
    structure: str  # the exact wave pattern in words
    quick: bool = False  # part of ``--quick``
    #: Published exact star state: (p*, u*, tolerance of p*, tolerance of u*, source).
    published: tuple | None = None
    #: The paper's figures of this problem: (order 2, order 1, 3x the cells); a paper
    #: problem gets all three figures in the full report.
    paper: tuple = ()
    note: str = ""  # what to look at in this problem (Markdown)


_TORO = "Toro (2009), Table 4.2"

#: The Riemann problems of the report, in report order.
RIEMANN_CASES: tuple[RiemannCase, ...] = (
    RiemannCase("riemann_I", "riemann_I.toml", "Paper (I)", "steel | steel",
                "elastic + plastic rarefaction, vacuum (spall), elastic shock",
                quick=True, paper=("Fig. 2", "Fig. 5a", "Fig. 6a")),
    RiemannCase("riemann_II", "riemann_II.toml", "Paper (II)", "steel | water",
                "elastic precursor + plastic shock, water shock", quick=True,
                paper=("Fig. 3", "Fig. 5b", "Fig. 6b")),
    RiemannCase("riemann_III", "riemann_III.toml", "Paper (III)", "steel | gas",
                "elastic shock, gas shock", quick=True,
                paper=("Fig. 4", "Fig. 5c", "Fig. 6c")),
    RiemannCase("toro_1", "verification/toro_1.toml", "Toro 1 (Sod)", "gas | gas",
                "rarefaction, contact, shock", quick=True,
                published=(0.30313, 0.92745, 5e-6, 5e-6, _TORO)),
    RiemannCase("toro_2", "verification/toro_2.toml", "Toro 2 (123)", "gas | gas",
                "two strong rarefactions, near-vacuum centre",
                published=(0.00189, 0.0, 5e-6, 5e-6, _TORO),
                note="The density at the centre is 0.0219, 2 % of the initial one; the "
                     "largest errors sit in the cells next to the contact there."),
    RiemannCase("toro_3", "verification/toro_3.toml", "Toro 3", "gas | gas",
                "rarefaction, contact, strong shock",
                published=(460.894, 19.5975, 5e-4, 5e-5, _TORO),
                note="A pressure ratio of 1e5. The contact is a node of the Lagrangian mesh "
                     "and stays sharp; the cells next to it carry the start-up (entropy) "
                     "error of the strong shock, reported as the density excursion below."),
    RiemannCase("toro_4", "verification/toro_4.toml", "Toro 4", "gas | gas",
                "strong shock, contact, rarefaction",
                published=(46.0950, -6.19633, 5e-5, 5e-6, _TORO),
                note="The mirror image of test 3 at a lower pressure level; the same "
                     "start-up error next to the contact."),
    RiemannCase("toro_5", "verification/toro_5.toml", "Toro 5", "gas | gas",
                "two colliding strong shocks, contact",
                published=(1691.64, 8.68975, 5e-3, 5e-6, _TORO),
                note="The right shock has a pressure ratio of 37: compare the order-2 "
                     "density behind it with the exact plateau (31.04 kg/m³) in the figure, "
                     "and the order-2 L1(ρ) orders on the finest meshes."),
    RiemannCase("gas_vacuum", "verification/gas_vacuum.toml", "Gas vacuum", "gas | gas",
                "two rarefactions into a vacuum",
                note="The exact solution has a vacuum between x = 0.5 ∓ 0.258 t, with "
                     "rho = p = 0 at its borders; the vacuum checks test whether the scheme "
                     "keeps it open. The cells next to a gas-vacuum border average a wide "
                     "range of velocities (the docs' theory page, Section 9, discusses "
                     "what this does to them)."),
    RiemannCase("water_water", "verification/water_water.toml", "Water shock tube",
                "water | water", "rarefaction, shock", quick=True),
    RiemannCase("rock_rock", "verification/rock_rock.toml", "Rock impact", "rock | rock",
                "elastic precursor + plastic shock on both sides", quick=True),
    RiemannCase("air_rock", "verification/air_rock.toml", "Air | rock", "air | rock",
                "rarefaction, plastic shock + elastic precursor"),
    RiemannCase("water_steel", "verification/water_steel.toml", "Water | steel",
                "water | steel", "rarefaction, elastic shock"),
)


def _case_title(case: RiemannCase) -> str:
    if case.label.lower() == case.materials.lower():
        return case.label
    return f"{case.label}: {case.materials}"


def _load(path) -> tuple:
    """load_deck with the InputWarnings collected instead of shown."""
    from .deck import load_deck

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        problem = load_deck(path)
    notes = [str(w.message) for w in caught if issubclass(w.category, Warning)]
    return problem, notes


# ------------------------------------------------------------------ results


@dataclass
class Figure:
    file: str  # name inside the report directory
    caption: str


@dataclass
class Section:
    """One part of the report: its checks, Markdown body and figures."""

    key: str
    title: str
    checks: list = field(default_factory=list)
    body: list = field(default_factory=list)  # Markdown lines
    figures: list = field(default_factory=list)
    seconds: float = 0.0
    data: dict = field(default_factory=dict)

    def add(self, c: Check) -> Check:
        self.checks.append(c)
        return c


@dataclass
class SuiteResult:
    quick: bool
    output: Path
    sections: list
    seconds: float = 0.0

    @property
    def checks(self) -> list:
        return [c for s in self.sections for c in s.checks]

    @property
    def passed(self) -> bool:
        return exit_code(self.checks) == 0


def _table(header, rows) -> list[str]:
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    out += ["| " + " | ".join(str(c).replace("|", "\\|") for c in row) + " |" for row in rows]
    return out


# ------------------------------------------------------------------ figures


def _compact_png(path: Path, colors: int = 128) -> None:
    """Re-encode a PNG with an adaptive palette (about 3x smaller for these line plots)."""
    try:
        from PIL import Image
    except ImportError:  # pragma: no cover - Pillow comes with matplotlib
        return
    try:
        with Image.open(path) as img:
            small = img.convert("RGB").quantize(colors=colors, method=Image.Quantize.MEDIANCUT)
        small.save(path, optimize=True)
    except Exception:  # pragma: no cover - a failed recompression keeps the original
        pass


def _save_figure(fig, directory: Path, name: str) -> str:
    from . import plot

    with plot.plot_style() as plt:
        try:
            plot.save(fig, directory / name)
        finally:
            plt.close(fig)
    _compact_png(directory / name)
    return name


_X_UNITS = {"m": 1.0, "mm": 1e-3, "µm": 1e-6, "nm": 1e-9}


def _limit_x(fig, lo: float, hi: float) -> None:
    """Set the x range (in m) of every axes of ``fig`` whose x axis reads ``x (unit)``
    (shared axes follow), and fit each y range to the data drawn inside it."""
    factor = None
    for ax in fig.axes:
        label = ax.get_xlabel()
        if label.startswith("x (") and label.endswith(")"):
            factor = _X_UNITS.get(label[3:-1])
            if factor:
                ax.set_xlim(lo / factor, hi / factor)
    if not factor:
        return
    a, b = lo / factor, hi / factor
    for ax in fig.axes:
        ys = []
        for line in ax.get_lines():
            if line.get_transform() != ax.transData:  # axvline & co.
                continue
            x = np.asarray(line.get_xdata(), dtype=float)
            y = np.asarray(line.get_ydata(), dtype=float)
            if x.shape != y.shape:
                continue
            keep = (x >= a) & (x <= b) & np.isfinite(y)
            ys.append(y[keep])
        ys = np.concatenate(ys) if ys else np.zeros(0)
        if ys.size:
            y0, y1 = float(ys.min()), float(ys.max())
            pad = 0.06 * (y1 - y0) if y1 > y0 else max(abs(y0) * 0.05, 1e-12)
            ax.set_ylim(y0 - pad, y1 + pad)


def _riemann_figure(result: dict, problem, directory: Path, name: str, heading: str) -> str:
    from . import plot

    sol = result["exact"]
    (x_l0, x_l1), (x_r0, x_r1) = problem.layers[0].x, problem.layers[1].x
    exact = plot.exact_from_solution(sol, result["t"], x_l1, x_l1 - x_l0, x_r1 - x_r0)
    fig = plot.profiles(result["ds"], exact=exact, title=heading)
    return _save_figure(fig, directory, name)


def _convergence_figure(panels, directory: Path, name: str, title: str, ylabel: str,
                        slopes=(1.0, 2.0)) -> str:
    """Log-log L1 error against N, one panel per problem, order 1 and 2 (and reference
    slopes). ``panels``: list of (label, n_cells, {order: errors})."""
    from . import plot

    with plot.plot_style() as plt:
        n = len(panels)
        cols = 3 if n > 4 else n
        rows = (n + cols - 1) // cols
        fig, axes = plt.subplots(rows, cols, figsize=(plot.PROFILE_WIDTH, 0.6 + 1.9 * rows),
                                 layout="constrained", squeeze=False)
        styles = {1: dict(color="0.45", ls="--", marker="s", mfc="white"),
                  2: dict(color="black", ls="-", marker="o", mfc="black")}
        for k, ax in enumerate(axes.ravel()):
            if k >= n:
                ax.set_visible(False)
                continue
            label, ns, errors = panels[k]
            ns = np.asarray(ns, dtype=float)
            for order, errs in errors.items():
                ax.loglog(ns, errs, ms=3.5, lw=1.1, label=f"order {order}", **styles[order])
            top = max(max(e) for e in errors.values())
            for s in slopes:
                ref = top * (ns / ns[0]) ** (-s)
                ax.loglog(ns, ref, color="0.7", lw=0.8, ls=":")
                ax.annotate(f"N^-{s:g}", (ns[-1], ref[-1]), fontsize=6.5, color="0.45",
                            xytext=(2, 0), textcoords="offset points", va="center")
            ax.set_title(label, fontsize=8)
            ax.tick_params(labelsize=7)
            ax.set_xticks(ns, [str(int(v)) for v in ns])
            ax.xaxis.set_minor_locator(plt.NullLocator())
            ax.yaxis.set_major_locator(plt.LogLocator(base=10.0, subs=(1.0, 2.0, 5.0)))
            ax.yaxis.set_major_formatter(plt.FuncFormatter(lambda v, _pos: f"{v:.2g}"))
            ax.yaxis.set_minor_formatter(plt.NullFormatter())
            if k % cols == 0:
                ax.set_ylabel(ylabel, fontsize=8)
            if k >= n - cols:
                ax.set_xlabel("N (cells)", fontsize=8)
        axes.ravel()[0].legend(loc="lower left", fontsize=6.5)
        fig.suptitle(title)
    return _save_figure(fig, directory, name)


# ------------------------------------------------------------------ 1. Riemann problems


def riemann_study(case: RiemannCase, refines, examples: Path, directory: Path | None,
                  figures: bool = True, extra_figures: bool = True) -> Section:
    """Errors of ``case`` at ``refines`` x the deck's cells, orders 1 and 2, with checks
    and (``figures``) the order-2 profile figure at the deck's cells; ``extra_figures``
    adds, for the paper's problems, order 1 and order 2 at 3x the cells (Figs. 5, 6)."""
    sec = Section(case.key, _case_title(case))
    name = f"Riemann {case.label}"
    problem, notes = _load(examples / case.deck)
    notes = [n.replace(str(examples.resolve()), "examples").replace(str(examples), "examples")
             for n in notes]
    extra = bool(case.paper) and figures and extra_figures
    wanted = {(2, refines[0])}
    if extra:
        wanted |= {(1, refines[0]), (2, 3)}
    runs = {}
    for order in (1, 2):
        for k in sorted(set(refines) | ({3} if extra and order == 2 else set())):
            dataset = figures and directory is not None and (order, k) in wanted
            runs[order, k] = riemann_errors(problem, order=order, refine=k, dataset=dataset)
    ns = [runs[1, k]["n_cells"] for k in refines]
    errors = {o: {q: [runs[o, k][f"L1_{q}"] for k in refines] for q in ("rho", "u", "p")}
              for o in (1, 2)}
    orders = {o: {q: observed_orders(ns, errors[o][q]) for q in ("rho", "u", "p")}
              for o in (1, 2)}
    exact = runs[1, refines[0]]["exact"]
    sec.data.update(problem=problem, ns=ns, errors=errors, orders=orders, exact=exact,
                    case=case, notes=notes)

    # order 2 more accurate than order 1
    worst = max(((errors[2][q][i] / errors[1][q][i], q, ns[i]) for q in ("rho", "u", "p")
                 for i in range(len(ns))), key=lambda r: r[0])
    sec.add(check(name, "order 2 more accurate than order 1", worst[0], "<", 1.0,
                  expectation="L1(order 2) / L1(order 1) < 1 for ρ, u, p at every N",
                  measured=f"largest ratio {worst[0]:.3f} ({worst[1]}, N = {worst[2]})"))
    # convergence
    lowest = min(((min(orders[o]["rho"]), o) for o in (1, 2)), key=lambda r: r[0])
    sec.add(check(name, "L1(ρ) falls at every refinement", lowest[0], ">", 0.0,
                  expectation="observed order of L1(ρ) > 0 between successive N, both orders",
                  measured=f"lowest observed order {lowest[0]:.2f} (order {lowest[1]})"))
    # no oscillations (pressure)
    fine = runs[2, refines[-1]]
    ref_p = fine["reference"]["p"]
    lo, hi = float(np.nanmin(ref_p)), float(np.nanmax(ref_p))
    jump = hi - lo
    p = fine["final"]["p"]
    overshoot = max(float(p.max()) - hi, lo - float(p.min()), 0.0) / jump
    sec.add(check(name, "no pressure oscillations (order 2, finest N)", 100 * overshoot, "<=",
                  3.0, unit="%",
                  expectation="p within the exact range ± 3 % of the pressure jump"))
    ref_rho = fine["reference"]["rho"]
    rlo, rhi = float(np.nanmin(ref_rho)), float(np.nanmax(ref_rho))
    rho = fine["final"]["rho"]
    sec.data["rho_excursion"] = max(float(rho.max()) - rhi, rlo - float(rho.min()), 0.0) / (
        rhi - rlo) if rhi > rlo else 0.0
    sec.data["p_overshoot"] = overshoot
    # the published star state
    if case.published:
        # Toro's table comes from his iterative solver (relative pressure tolerance 1e-6),
        # printed to about 6 digits: accept half a unit of the last digit or 1e-5 relative
        p_pub, u_pub, p_half, u_half, source = case.published
        p_tol = max(p_half, 1e-5 * abs(p_pub))
        u_tol = max(u_half, 1e-5 * abs(u_pub))
        sec.add(check(name, f"exact p* against {source}", exact.p_star, "within", (p_pub, p_tol),
                      digits=8, expectation=f"{p_pub:g} ± {p_tol:.2g} (half a unit of the "
                                            "last printed digit or 1e-5 relative)"))
        sec.add(check(name, f"exact u* against {source}", exact.u_star, "within", (u_pub, u_tol),
                      digits=8, expectation=f"{u_pub:g} ± {u_tol:.2g}"))
    # vacuum borders
    if exact.vacuum:
        opened = [runs[2, k]["open_vacuums"] for k in refines]
        sec.add(check(name, "the vacuum is open at t_end (order 2, every N)", min(opened), ">=", 1,
                      expectation="one open vacuum node at every N, as in the exact solution",
                      measured="open vacuum nodes: " + ", ".join(str(v) for v in opened)))
        dev = []
        for k in refines:
            r = runs[2, k]
            dev.append(max(abs(r["x_minus"] - r["x_minus_exact"]),
                           abs(r["x_plus"] - r["x_plus_exact"])) / r["dx_border"])
        sec.data["vacuum_dev"] = dev
        sec.add(check(name, "vacuum borders (order 2, every N)", max(dev), "<=", 2.0,
                      unit="cells", expectation="computed borders within 2 cell widths of the "
                      "exact x0 + u*_left t and x0 + u*_right t"))
    # figures
    if figures and directory is not None:
        base = refines[0]
        r = runs[2, base]
        heading = f"{problem.title}\nE-MUSCL (order 2), N = {r['n_cells']}"
        sec.figures.append(Figure(_riemann_figure(r, problem, directory, f"{case.key}_o2.png",
                                                  heading),
                                  f"{case.label}: order 2, N = {r['n_cells']}, circles = cell "
                                  f"averages, line = exact solution"
                                  + (f" (the paper's {case.paper[0]})" if case.paper else "")))
        if extra:
            r = runs[1, base]
            heading = f"{problem.title}\nfirst-order Godunov (order 1), N = {r['n_cells']}"
            sec.figures.append(Figure(_riemann_figure(r, problem, directory,
                                                      f"{case.key}_o1.png", heading),
                                      f"{case.label}: order 1 (all slopes zero), "
                                      f"N = {r['n_cells']} (the paper's {case.paper[1]})"))
            r = runs[2, 3]
            heading = f"{problem.title}\nE-MUSCL (order 2), N = {r['n_cells']} (mesh refinement)"
            sec.figures.append(Figure(_riemann_figure(r, problem, directory,
                                                      f"{case.key}_o2_fine.png", heading),
                                      f"{case.label}: order 2, N = {r['n_cells']} "
                                      f"(the paper's {case.paper[2]})"))
    _riemann_body(sec)
    return sec


def _riemann_body(sec: Section) -> None:
    d = sec.data
    case, problem, exact = d["case"], d["problem"], d["exact"]
    lines = sec.body
    lines.append(f"Deck: `examples/{case.deck}`. {problem.title}. Exact waves: "
                 f"{case.structure}.")
    lines.append("")
    if case.note:
        lines += [case.note, ""]
    rows = []
    for i, layer in enumerate(problem.layers):
        st = layer.state
        rows.append([("left" if i == 0 else "right"), layer.material,
                     f"[{_fmt(layer.x[0], 4)}, {_fmt(layer.x[1], 4)}]", layer.cells,
                     _fmt(st.rho, 6), _fmt(st.u, 6), _fmt(st.p, 6)])
    lines += _table(["side", "material", "x (m)", "cells", "ρ (kg/m³)", "u (m/s)", "p (Pa)"],
                    rows)
    lines.append("")
    star = (f"p* = {_fmt(exact.p_star, 6)} Pa, "
            + (f"u* = {_fmt(exact.u_star, 6)} m/s" if exact.u_star is not None else
               f"vacuum between u*_left = {_fmt(exact.u_star_left, 6)} and u*_right = "
               f"{_fmt(exact.u_star_right, 6)} m/s")
            + f"; t_end = {_fmt(problem.t_end, 4)} s.")
    lines.append("Exact star state (emuscl's exact solver): " + star)
    for note in d["notes"]:
        lines.append(f"Deck note: {note}")
    lines.append("")
    rows = []
    for i, n in enumerate(d["ns"]):
        row = [n]
        for q in ("rho", "u", "p"):
            for o in (1, 2):
                row.append(_fmt(d["errors"][o][q][i]))
        rows.append(row)
    lines += _table(["N", "L1(ρ) o1", "L1(ρ) o2", "L1(u) o1", "L1(u) o2", "L1(p) o1",
                     "L1(p) o2"], rows)
    lines.append("")
    rows = []
    for i in range(len(d["ns"]) - 1):
        row = [f"{d['ns'][i]} → {d['ns'][i + 1]}"]
        for q in ("rho", "u", "p"):
            for o in (1, 2):
                row.append(f"{d['orders'][o][q][i]:.2f}")
        rows.append(row)
    lines += _table(["N", "order(ρ) o1", "order(ρ) o2", "order(u) o1", "order(u) o2",
                     "order(p) o1", "order(p) o2"], rows)
    lines.append("")
    extra = (f"Order 2 on the finest mesh: pressure overshoot "
             f"{100 * d['p_overshoot']:.2f} % of the pressure jump; density excursion beyond "
             f"the exact range {100 * d['rho_excursion']:.1f} % of the density range.")
    if "vacuum_dev" in d:
        extra += (" Vacuum border error (order 2) in cell widths: "
                  + ", ".join(f"{v:.2f}" for v in d["vacuum_dev"]) + ".")
    lines.append(extra)


# ------------------------------------------------------------------ 2. smooth simple waves

_SMOOTH_LABELS = {"gas": "ideal gas (γ = 1.4, isentrope)", "water": "water (Tait)",
                  "solid": "steel (elastic branch)"}


def smooth_study(ns, directory: Path | None, figures: bool = True) -> Section:
    """The order study of :func:`smooth_errors` for gas, water and the elastic solid."""
    sec = Section("smooth", "Smooth simple waves: order of accuracy")
    rows, panels = [], []
    for case in ("gas", "water", "solid"):
        errs = {o: [smooth_errors(case, n, o)["L1_V"] for n in ns] for o in (1, 2)}
        ords = {o: observed_orders(ns, errs[o]) for o in (1, 2)}
        name = f"smooth {case}"
        label = _SMOOTH_LABELS[case]
        sec.add(check(name, f"{label}, order 2: observed order of L1(V)", min(ords[2]), ">=", 1.8,
                      digits=3, expectation="≥ 1.8 between every pair of N",
                      measured="lowest " + f"{min(ords[2]):.2f} (" + ", ".join(
                          f"{o:.2f}" for o in ords[2]) + ")"))
        first = ords[1][1:] if len(ords[1]) > 1 else ords[1]
        sec.add(check(name, f"{label}, order 1: observed order of L1(V)", min(first), "between",
                      (0.8, 1.2), expectation="in [0.8, 1.2]"
                      + (" beyond the coarsest pair" if len(ords[1]) > 1 else ""),
                      measured=", ".join(f"{o:.2f}" for o in ords[1])))
        sec.add(check(name, f"{label}: order 2 error / order 1 error at N = {ns[-1]}",
                      errs[2][-1] / errs[1][-1], "<", 0.1))
        for i, n in enumerate(ns):
            rows.append([_SMOOTH_LABELS[case], n, _fmt(errs[1][i]), _fmt(errs[2][i]),
                         "" if i == 0 else f"{ords[1][i - 1]:.2f}",
                         "" if i == 0 else f"{ords[2][i - 1]:.2f}"])
        panels.append((_SMOOTH_LABELS[case], ns, errs))
    sec.body.append(
        "A right-moving simple wave of the p-system (`V_t = u_mu`, `u_t = -P(V)_mu`) on a "
        "single-valued curve P(V): the isentrope of an ideal gas, the Tait curve of water, "
        "the elastic branch of steel. Its exact solution is known by characteristics until "
        "it breaks; the run stops at a quarter of the domain's crossing time, before that. "
        "Cell averages of the specific volume V are compared with exact cell averages "
        "(6-point Gauss quadrature), L1 over the mass coordinate. Domain: 1 m of material "
        "at rest at the reference state, a sin⁴ bump of relative amplitude 2 % (gas), "
        "0.2 % (water), 0.1 % (steel), transmissive ends, CFL 0.8.")
    sec.body.append("")
    sec.body += _table(["material", "N", "L1(V) order 1", "L1(V) order 2", "observed o1",
                        "observed o2"], rows)
    if figures and directory is not None:
        sec.figures.append(Figure(_convergence_figure(
            panels, directory, "smooth_convergence.png",
            "Smooth simple waves: L1 error of V against N", "L1(V) (m³/kg · kg/m²)"),
            "Smooth simple waves: L1(V) against N; dotted lines show slopes N^-1 and N^-2."))
    return sec


# ------------------------------------------------------------------ 3. conservation

_SOD_DECK = """
title = "Sod shock tube (t = 0.2), {left} | {right} ends"
[run]
t_end = 0.2
cfl = 0.9
[boundary]
left = {{ type = "{left}" }}
right = {{ type = "{right}" }}
[[layers]]
material = "air"
x = [0.0, 0.5]
cells = 100
state = {{ rho = 1.0, u = 0.0, p = 1.0 }}
[[layers]]
material = "air"
x = [0.5, 1.0]
cells = 100
state = {{ rho = 0.125, u = 0.0, p = 0.1 }}
"""


def _sod(left: str, right: str):
    from .deck import parse_deck

    return parse_deck(_SOD_DECK.format(left=left, right=right), "sod (emuscl.verify)", Path.cwd())


def _total_energy(grid) -> float:
    return float(np.sum(grid.cell_f[C_E] * grid.cell_f[C_DM]))


def _momentum_balance(problem, ds) -> float:
    """Largest |momentum(t) - M0 - (p_left - p_right) t| over the steps, relative to the
    momentum scale sum |u0| dm + |p_left - p_right| t_end, for a run whose end states
    stay the deck's (no wave reaches a transmissive end)."""
    dm = ds.dr.values * problem.ref_density
    u0 = ds.u[0].values
    m0 = float(np.sum(u0 * dm))
    p_left = float(problem.layers[0].state.p)
    p_right = float(problem.layers[-1].state.p)
    t = ds.t_step.values
    expected = m0 + (p_left - p_right) * t
    scale = float(np.sum(np.abs(u0) * dm)) + abs(p_left - p_right) * problem.t_end
    return float(np.max(np.abs(ds.momentum.values - expected))) / max(scale, 1e-300)


def conservation_audits(examples: Path) -> Section:
    """Mass, momentum and (gas) energy budgets to round-off."""
    from .simulation import Simulation

    sec = Section("conservation", "Conservation audits")
    rows = []
    name = "conservation"
    # Sod between walls: total energy and mass exactly, walls at rest
    sim = Simulation(_sod("wall", "wall"))
    e0 = _total_energy(sim.grid)
    ds = sim.run(None, progress=False)
    g = sim.grid
    rel_e = abs(_total_energy(g) - e0) / e0
    mass = ds.mass.values
    rel_m = float(np.max(np.abs(mass - mass[0]))) / float(mass[0])
    wall = max(abs(float(g.node_f[N_XM, 0])), abs(float(g.node_f[N_XP, -1]) - 1.0))
    sec.add(check(name, "Sod between walls: total energy", rel_e, "<=", 1e-12,
                  expectation="relative change ≤ 1e-12 (round-off)"))
    sec.add(check(name, "Sod between walls: mass", rel_m, "<=", 1e-14,
                  expectation="relative change ≤ 1e-14"))
    sec.add(check(name, "Sod between walls: wall positions", wall, "<=", 1e-14, unit="m"))
    rows.append(["Sod, wall | wall", "energy, mass", f"{rel_e:.2e}, {rel_m:.2e}",
                 f"{ds.sizes['step']}"])
    # Sod with transmissive ends: momentum = (p_l - p_r) t, energy constant (u = 0 at ends)
    problem = _sod("transmissive", "transmissive")
    sim = Simulation(problem)
    e0 = _total_energy(sim.grid)
    ds = sim.run(None, progress=False)
    rel_p = _momentum_balance(problem, ds)
    rel_e = abs(_total_energy(sim.grid) - e0) / e0
    sec.add(check(name, "Sod, transmissive ends: momentum = (p_l - p_r) t", rel_p, "<=", 1e-12,
                  expectation="max deviation / momentum scale ≤ 1e-12"))
    sec.add(check(name, "Sod, transmissive ends: total energy (no work: u = 0 at the ends)",
                  rel_e, "<=", 1e-12, expectation="relative change ≤ 1e-12"))
    rows.append(["Sod, transmissive", "momentum, energy", f"{rel_p:.2e}, {rel_e:.2e}",
                 f"{ds.sizes['step']}"])
    # solids and water: momentum balance with the deck's end stresses
    for deck, label in (("riemann_I.toml", "Paper (I), steel | steel with spall"),
                        ("riemann_II.toml", "Paper (II), steel | water"),
                        ("verification/water_water.toml", "water | water"),
                        ("verification/rock_rock.toml", "rock | rock")):
        problem, _ = _load(examples / deck)
        ds = Simulation(problem).run(None, progress=False)
        rel_p = _momentum_balance(problem, ds)
        mass = ds.mass.values
        rel_m = float(np.max(np.abs(mass - mass[0]))) / float(mass[0])
        sec.add(check(name, f"{label}: momentum = M0 + (p_l - p_r) t", rel_p, "<=", 1e-10,
                      expectation="max deviation / momentum scale ≤ 1e-10"))
        sec.add(check(name, f"{label}: mass", rel_m, "<=", 1e-14,
                      expectation="relative change ≤ 1e-14"))
        rows.append([label, "momentum, mass", f"{rel_p:.2e}, {rel_m:.2e}", f"{ds.sizes['step']}"])
    sec.body.append(
        "The scheme is conservative in the mass coordinate (5.1): mass is exact by "
        "construction, momentum changes only by the end stresses, and for a gas the total "
        "energy only by the work at the ends. With walls (u = 0) and with transmissive ends "
        "whose states no wave reaches (u and p stay the deck's), the budgets are known "
        "exactly: momentum M(t) = M0 + (p_left - p_right) t, energy constant. The momentum "
        "deviation is measured relative to the scale sum |u0| dm + |p_left - p_right| t_end; "
        "for solids and water the bound is 1e-10 rather than round-off, because the "
        "numerical foot of the fastest (elastic) wave reaches the end cells and shifts "
        "their stress by ~1e-6 of the jump (Paper (II): 6 Pa of 2.5e9). Solids and "
        "water use only the first two equations of (2.1) (no energy equation), so there "
        "is no energy budget for them. p is the normal stress (r-direction) of a solid.")
    sec.body.append("")
    sec.body += _table(["problem", "budget", "relative deviation", "steps"], rows)
    return sec


# ------------------------------------------------------------------ 4. Section 6.2


def _with_frames(problem, n: int):
    """The problem with n evenly spaced extra frames (for x-t diagrams)."""
    extra = np.linspace(0.0, problem.t_end, n + 2)[1:-1]
    frames = set(problem.frames) | {float(t) for t in extra}
    return replace(problem, frames=tuple(sorted(frames)))


def section_62(examples: Path, directory: Path | None, figures: bool = True,
               xt: bool = True) -> Section:
    """The paper's Section 6.2 (Fig. 8): water-rock-air, HEL and plastic shock checks."""
    from .riemann.solution import solve
    from .riemann.wavecurves import S_P2, side_state
    from .simulation import Simulation

    sec = Section("section_6_2", "Section 6.2: water-rock-air (Fig. 8)")
    name = "Section 6.2"
    problem, _ = _load(examples / "water_rock_air.toml")
    paper_frames = sorted(problem.frames) + [problem.t_end]
    rock = problem.material_of(2)
    water = problem.material_of(0)
    # the checks on a 3x finer mesh (150 rock cells): the precursor plateau needs cells
    fine = problem.with_refine(3)
    sim = Simulation(fine)
    ds = sim.run(None, progress=False)
    hel = side_state(mats.pack([rock]), 0, 1.0 / rock.rho_a, problem.layers[2].state.p)[S_P2]
    frame = int(np.argmin(np.abs(ds.time.values - 4.97e-4)))
    p_rock = ds.p[frame].values[ds.layer.values == 2]
    plateau = p_rock[np.abs(p_rock / hel - 1.0) < 0.1]
    sec.add(check(name, "elastic precursor plateau: cells within 10 % of the HEL", len(plateau),
                  ">=", 5, expectation="≥ 5 cells (t = 4.97e-4 s, 150 rock cells)"))
    median = float(np.median(plateau)) if plateau.size else float("nan")
    sec.add(check(name, "precursor plateau at the Hugoniot elastic limit",
                  100 * (median / hel - 1.0), "within", (0.0, 2.0), unit="%",
                  expectation=f"median within 2 % of the HEL {hel:.4g} Pa (2.5c)"))
    state_w = problem.layers[0].state
    exact = solve((water, {"u": state_w.u, "p": state_w.p}),
                  (rock, problem.layers[2].state.as_dict()))
    kinds = sorted(w["kind"] for w in exact.waves if w["side"] == "right")
    sec.add(check(name, "exact water|rock problem: precursor + plastic shock in the rock",
                  kinds == ["elastic_shock", "plastic_shock"], "is", True,
                  expectation="waves elastic_shock + plastic_shock",
                  measured=" + ".join(kinds)))
    behind = float(np.median(p_rock[:15]))
    sec.add(check(name, "pressure behind the plastic shock", 100 * (behind / exact.p_star - 1),
                  "within", (0.0, 2.0), unit="%",
                  expectation=f"median of the first 15 rock cells within 2 % of the exact "
                              f"P* = {exact.p_star:.4g} Pa"))
    mass = ds.mass.values
    sec.add(check(name, "mass", float(np.max(np.abs(mass - mass[0])) / mass[0]), "<=", 1e-14,
                  expectation="relative change ≤ 1e-14"))
    sec.data.update(hel=hel, median=median, p_star=exact.p_star, behind=behind)
    sec.body.append(
        "Deck `examples/water_rock_air.toml` (Table II, rock of Table III): a water shock "
        "hits a rock wall at x = 0, drives an elastic precursor and a plastic shock into "
        "it, which reflect at the rock-air face and drive a shock into the air. The "
        "figures use the deck's mesh (25 + 25 water, 50 rock, 50 air cells, as the "
        "paper's 50 x 50 x 50) at the paper's times; the checks use 3x the cells. "
        f"Hugoniot elastic limit of the rock from the ambient state: {hel:.5g} Pa; computed "
        f"plateau median {median:.5g} Pa. Exact water|rock problem: P* = "
        f"{exact.p_star:.5g} Pa; computed behind the plastic shock {behind:.5g} Pa.")
    if figures and directory is not None:
        from . import plot

        coarse = _with_frames(problem, 60) if xt else problem
        ds1 = Simulation(coarse).run(None, progress=False)
        letters = ("a, b", "c, d", "e, f")
        for k, t in enumerate(paper_frames):
            fig = plot.profiles(ds1, time=t, title=f"Water-rock-air (Section 6.2), Fig. "
                                                   f"8{letters[k]}")
            file = _save_figure(fig, directory, f"water_rock_air_t{k + 1}.png")
            sec.figures.append(Figure(file, f"Water-rock-air at t = {t:.3g} s "
                                            f"(the paper's Fig. 8{letters[k]})"))
        if xt:
            fig = plot.xt_diagram(ds1, "p")
            sec.figures.append(Figure(_save_figure(fig, directory, "water_rock_air_xt.png"),
                                      f"Water-rock-air: pressure in the x-t plane "
                                      f"({ds1.sizes['time']} frames)"))
    return sec


# ------------------------------------------------------------------ 5. Section 6.3


def _first_events(ds):
    layer = ds.layer.values
    n = len(layer)
    t, node, kind = ds.event_t.values, ds.event_node.values, ds.event_kind.values
    inner = (node > 0) & (node < n)
    left = np.where(inner, layer[np.clip(node - 1, 0, n - 1)], -1)
    right = np.where(inner, layer[np.clip(node, 0, n - 1)], -1)
    spall = inner & (kind == 1) & (left == 1) & (right == 1)
    cavitation = inner & (kind == 1) & (left == 2) & (right == 2)
    return t, node, spall, cavitation


def section_63(examples: Path, directory: Path | None, figures: bool = True,
               refinement: bool = True, xt: bool = True) -> Section:
    """The paper's Section 6.3 (Fig. 10): spall and cavitation by an explosion."""
    from .simulation import Simulation

    sec = Section("section_6_3", "Section 6.3: explosion-steel-water-gas (Fig. 10)")
    name = "Section 6.3"
    problem, _ = _load(examples / "explosion_steel_water_gas.toml")
    paper_frames = sorted(problem.frames) + [problem.t_end]
    run = _with_frames(problem, 80) if figures and xt else problem
    sim = Simulation(run)
    ds = sim.run(None, progress=False)
    t, node, spall, cav = _first_events(ds)
    first_plate, last_plate = sim.setup.layer_nodes[1]
    water_first, water_last = sim.setup.layer_nodes[2]
    sec.add(check(name, "the plate spalls", int(spall.sum()), ">=", 1,
                  expectation="≥ 1 vacuum opening inside the steel"))
    sec.add(check(name, "water cavitates", int(cav.sum()), ">=", 1,
                  expectation="≥ 1 vacuum opening inside the water"))
    data = dict(n_spall=int(spall.sum()), n_cav=int(cav.sum()))
    if spall.any():
        i = int(np.argmax(spall))
        depth = (last_plate - node[i]) / (last_plate - first_plate)
        sec.add(check(name, "first spall near the plate's water face", depth, "<=", 0.25,
                      expectation="in the upper quarter of the plate (fraction of its cells "
                      "below the water face ≤ 0.25)"))
        spread = int(node[i] - node[spall].min())
        sec.add(check(name, "the spall zone spreads down", spread, ">", 5, unit="nodes",
                      expectation="the deepest spall > 5 nodes below the first"))
        onset = float(t[i])
        after = ds.t_step.values > onset + 1e-6
        sec.add(check(name, "SCS > 0 after the spall onset", bool(np.all(ds.scs.values[after] > 0)),
                      "is", True))
        data.update(spall_onset=onset, spall_node=int(node[i]))
    if cav.any() and spall.any():
        j = int(np.argmax(cav))
        sec.add(check(name, "cavitation starts after the spall", float(t[j]) - data["spall_onset"],
                      ">", 0.0, unit="s"))
        depth = (water_last - node[j]) / (water_last - water_first)
        sec.add(check(name, "first cavitation near the gas", depth, "<=", 0.25,
                      expectation="in the upper quarter of the water"))
        data.update(cavitation_onset=float(t[j]))
    sec.add(check(name, "cracked nodes never carry tension", float(sim.monitor[0]), ">=", 0.0,
                  unit="Pa", expectation="lowest P* at a closed node that had cracked ≥ 0"))
    mass = ds.mass.values
    sec.add(check(name, "mass", float(np.max(np.abs(mass - mass[0])) / mass[0]), "<=", 1e-14,
                  expectation="relative change ≤ 1e-14"))
    data.update(scs_max=float(ds.scs.values.max()), scs_solid=float(ds.scs_solid.values[-1]),
                scs_water=float(ds.scs_water.values[-1]), steps=int(sim.steps))
    if refinement and "spall_onset" in data and "cavitation_onset" in data:
        fine_sim = Simulation(problem.with_refine(2))
        fine = fine_sim.run(None, progress=False)
        tf, _, sf, cf = _first_events(fine)
        if sf.any() and cf.any():
            ts, tc = float(tf[np.argmax(sf)]), float(tf[np.argmax(cf)])
        else:
            ts = tc = float("nan")
        sec.add(check(name, "2x mesh: spall onset time", 100 * (ts / data["spall_onset"] - 1),
                      "within", (0.0, 10.0), unit="%", expectation="within 10 % of the "
                      "deck's mesh (the paper: finer meshes give a similar process)"))
        sec.add(check(name, "2x mesh: first cavitation time",
                      100 * (tc / data["cavitation_onset"] - 1), "within", (0.0, 10.0), unit="%",
                      expectation="within 10 % of the deck's mesh"))
        data.update(spall_onset_fine=ts, cavitation_onset_fine=tc)
    sec.data.update(data)
    text = ("Deck `examples/explosion_steel_water_gas.toml` (Table IV): detonation products "
            "(a CJ Taylor wave) under a steel plate, water above it and a compressed gas under "
            "a rigid wall; 30 x 80 x 40 x 40 cells as the paper. ")
    if "spall_onset" in data:
        text += (f"Spall onset t = {data['spall_onset']:.4g} s ({data['n_spall']} openings in "
                 "the steel)")
    if "cavitation_onset" in data:
        text += (f", first cavitation t = {data['cavitation_onset']:.4g} s ({data['n_cav']} "
                 "openings in the water)")
    text += (f"; largest SCS {data['scs_max']:.4g} m; at t_end spall {data['scs_solid']:.4g} m, "
             f"cavitation {data['scs_water']:.4g} m.")
    if "spall_onset_fine" in data:
        text += (f" On 2x the cells: spall onset {data['spall_onset_fine']:.4g} s, first "
                 f"cavitation {data['cavitation_onset_fine']:.4g} s.")
    sec.body.append(text)
    if figures and directory is not None:
        from . import plot

        x_plate = ds.x_minus.values[:, first_plate]
        x_top = ds.x_minus.values[:, -1]
        lo = float(np.min(x_plate)) - 0.1
        hi = float(np.max(x_top)) + 0.05
        letters = ("a", "b", "c")
        for k, tt in enumerate(paper_frames):
            fig = plot.profiles(ds, time=tt, title=f"Explosion-steel-water-gas (Section 6.3), "
                                                  f"Fig. 10{letters[k]}")
            _limit_x(fig, lo, hi)
            file = _save_figure(fig, directory, f"explosion_t{k + 1}.png")
            sec.figures.append(Figure(file, f"Explosion at t = {tt:.3g} s (the paper's Fig. "
                                            f"10{letters[k]}; x from 0.1 m below the plate, "
                                            "the products extend further down)"))
        fig = plot.scs(ds)
        sec.figures.append(Figure(_save_figure(fig, directory, "explosion_scs.png"),
                                  "SCS(t), the sum of the vacuum widths (the paper's Fig. 10d)"))
        fig = plot.zones(ds)
        _limit_x(fig, lo, hi)
        sec.figures.append(Figure(_save_figure(fig, directory, "explosion_zones.png"),
                                  "Spall and cavitation zones (the paper's Fig. 10e)"))
        if xt:
            fig = plot.xt_diagram(ds, "p")
            _limit_x(fig, lo, hi)
            sec.figures.append(Figure(_save_figure(fig, directory, "explosion_xt.png"),
                                      f"Explosion: pressure in the x-t plane "
                                      f"({ds.sizes['time']} frames)"))
    return sec


# ------------------------------------------------------------------ the suite and report

#: Refinement factors of the Riemann study (x the decks' 100 cells).
FULL_REFINES = (1, 2, 4, 8)
QUICK_REFINES = (1, 2, 4)
FULL_SMOOTH_N = (100, 200, 400, 800)
QUICK_SMOOTH_N = (100, 200, 400)


def _version() -> str:
    try:
        from importlib.metadata import version

        return version("emuscl")
    except Exception:  # pragma: no cover - not installed
        return "unknown"


def _prepare_directory(directory: Path) -> None:
    """Create ``directory``; remove the figures of a report written there before."""
    try:
        directory.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"{directory}: cannot create the report directory: "
                         f"{exc.strerror or exc}") from None
    old = directory / REPORT_NAME
    if old.is_file():
        try:
            text = old.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError):
            return
        if text.startswith(REPORT_HEADING):
            import re

            for name in set(re.findall(r"\]\(([\w.-]+\.png)\)", text)):
                try:
                    (directory / name).unlink()
                except OSError:
                    pass


def _failed_section(key: str, title: str, exc: BaseException, seconds: float) -> Section:
    sec = Section(key, title, seconds=seconds)
    message = " ".join(f"{type(exc).__name__}: {exc}".split())
    sec.add(Check(title, "the study ran to the end", "completes without an error", message, False))
    sec.body.append(f"The study failed: `{message}`")
    return sec


def run_suite(directory, quick: bool = False, log=None) -> SuiteResult:
    """Run every study, write the figures into ``directory`` and return the results
    (:func:`write_report` writes the Markdown). ``log(text)`` reports progress."""
    log = log or (lambda text: None)
    directory = Path(directory)
    examples = examples_dir()
    _prepare_directory(directory)
    wall = time.perf_counter()
    refines = QUICK_REFINES if quick else FULL_REFINES
    cases = [c for c in RIEMANN_CASES if c.quick or not quick]
    sections: list[Section] = []

    def run(key, title, function, *args, **kwargs):
        start = time.perf_counter()
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                sec = function(*args, **kwargs)
            sec.seconds = time.perf_counter() - start
        except (KeyboardInterrupt, InputError):
            raise
        except Exception as exc:  # a failed study is a failed check, the rest still runs
            sec = _failed_section(key, title, exc, time.perf_counter() - start)
        failed = sum(not c.passed for c in sec.checks)
        log(f"{title}: {len(sec.checks)} checks, {failed} failed ({sec.seconds:.1f} s)")
        sections.append(sec)
        return sec

    for case in cases:
        sec = run(case.key, _case_title(case), riemann_study, case, refines,
                  examples, directory, figures=bool(case.paper) or not quick,
                  extra_figures=not quick)
        sec.data.setdefault("case", case)
    run("smooth", "Smooth simple waves: order of accuracy", smooth_study,
        QUICK_SMOOTH_N if quick else FULL_SMOOTH_N, directory)
    run("conservation", "Conservation audits", conservation_audits, examples)
    run("section_6_2", "Section 6.2: water-rock-air (Fig. 8)", section_62, examples, directory,
        xt=not quick)
    run("section_6_3", "Section 6.3: explosion-steel-water-gas (Fig. 10)", section_63, examples,
        directory, refinement=not quick, xt=not quick)
    riemann = [s for s in sections if "errors" in s.data]
    if riemann:
        start = time.perf_counter()
        try:
            panels = [(s.data["case"].label, s.data["ns"],
                       {o: s.data["errors"][o]["rho"] for o in (1, 2)}) for s in riemann]
            name = _convergence_figure(panels, directory, "riemann_convergence.png",
                                       "Riemann problems: L1 error of ρ against N",
                                       "L1(ρ) (kg/m²)", slopes=(0.5, 1.0))
            riemann[0].data["convergence_figure"] = name
        except Exception as exc:  # pragma: no cover - a figure never fails the suite
            log(f"convergence figure skipped: {exc}")
        riemann[0].seconds += time.perf_counter() - start
    return SuiteResult(quick=quick, output=directory, sections=sections,
                       seconds=time.perf_counter() - wall)


def _check_rows(checks) -> list[str]:
    return _table(["check", "expectation", "measured", "result"],
                  [[c.name, c.expectation, c.measured, "pass" if c.passed else "**FAIL**"]
                   for c in checks])


def _headline_rows(riemann) -> list[list]:
    rows = []
    for s in riemann:
        d = s.data
        for i, n in enumerate(d["ns"]):
            o1 = "" if i == 0 else f"{d['orders'][1]['rho'][i - 1]:.2f}"
            o2 = "" if i == 0 else f"{d['orders'][2]['rho'][i - 1]:.2f}"
            rows.append([d["case"].label if i == 0 else "", d["case"].materials if i == 0 else "",
                         n, _fmt(d["errors"][1]["rho"][i]), _fmt(d["errors"][2]["rho"][i]), o1, o2])
    return rows


def headline_table(result: SuiteResult) -> list[str]:
    """The Markdown table problem | N | L1(ρ) orders 1 and 2 | observed orders."""
    riemann = [s for s in result.sections if "errors" in s.data]
    return _table(["problem", "materials", "N", "L1(ρ) order 1", "L1(ρ) order 2",
                   "observed order 1", "observed order 2"], _headline_rows(riemann))


def write_report(result: SuiteResult) -> Path:
    """Write ``report.md`` into the result's directory; returns its path."""
    import datetime
    import platform

    import numba

    checks = result.checks
    failed = [c for c in checks if not c.passed]
    riemann = [s for s in result.sections if "errors" in s.data]
    others = [s for s in result.sections if "errors" not in s.data]
    mode = "quick (`emuscl verify --quick`)" if result.quick else "full (`emuscl verify`)"
    now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    out = [REPORT_HEADING, ""]
    if failed:
        out.append(f"**Result: {len(failed)} of {len(checks)} checks FAILED.**")
    else:
        out.append(f"**Result: all {len(checks)} checks passed.**")
    out += ["", f"Mode: {mode}. emuscl {_version()}, Python {platform.python_version()}, "
                f"NumPy {np.__version__}, Numba {numba.__version__}; {now}; wall time "
                f"{result.seconds:.0f} s ({os.cpu_count()} CPUs; the time includes Numba "
                "compilation when its caches are cold).", ""]
    out += [
        "This report compares emuscl's Lagrangian E-MUSCL scheme (Tang & Sotiropoulos, "
        "J. Comput. Phys. 151 (1999), \"the paper\"; equation numbers are the paper's) "
        "with exact solutions. Every check states its expectation and is marked pass or "
        "FAIL; `emuscl verify` exits with status 1 when any check fails.", "",
        "*Definitions.* Order 1 is the first-order Godunov scheme (all slopes zero, the "
        "paper's Fig. 5), order 2 the E-MUSCL scheme. N is the total number of cells. The "
        "L1 error of a quantity q is `sum_j |q_j - q_exact(mu_j, t)| dx_j` over the cells "
        "at the final time, with the exact solution sampled at the cells' centres in the "
        "mass coordinate mu (kg/m², SI units of q times m). The observed order between two "
        "meshes is `log(e_k / e_k+1) / log(N_k+1 / N_k)`. For discontinuous solutions the "
        "L1 error of a convergent scheme falls like N^-1/2 to N^-1 (contacts and shocks); "
        "only the smooth problems can show second order.", ""]
    out += ["## Summary", ""]
    rows = [[f"[{s.title}](#{_anchor(s.title)})", len(s.checks),
             sum(c.passed for c in s.checks), sum(not c.passed for c in s.checks),
             f"{s.seconds:.1f}"] for s in result.sections]
    out += _table(["study", "checks", "passed", "failed", "time (s)"], rows)
    out.append("")
    if failed:
        out += ["### Failed checks", ""]
        out += _table(["study", "check", "expectation", "measured"],
                      [[c.section, c.name, c.expectation, c.measured] for c in failed])
        out.append("")
    if riemann:
        out += ["## Riemann problems: headline", "",
                "L1(ρ) for both orders at every N and the observed order from the "
                "previous N. Every problem runs at "
                + ", ".join(str(n) for n in riemann[0].data["ns"]) + " cells (the decks' "
                "cells times " + ", ".join(str(k) for k in
                                           (QUICK_REFINES if result.quick else FULL_REFINES))
                + ").", ""]
        out += headline_table(result)
        out.append("")
        name = riemann[0].data.get("convergence_figure")
        if name:
            out += [f"![Riemann problems: L1(ρ) against N]({name})", "",
                    "*L1(ρ) against N for every Riemann problem; dotted lines show slopes "
                    "N^-1/2 and N^-1.*", ""]
        out += ["## 1. Riemann problems", "",
                "Each problem is a two-layer deck under `examples/` (run it with `emuscl "
                "run`, or get its exact solution with `emuscl riemann --json`). The ends are "
                "transmissive and far enough away that no wave reaches them by t_end, so the "
                "exact solution of the infinite problem applies. Figures: order 2 (and for "
                "the paper's problems order 1 and 3x the cells, as the paper's Figs. 5 and "
                "6) at the final time, cells as circles over the exact solution.", ""]
        for s in riemann:
            out += _section_markdown(s, level=3)
    numbers = {"smooth": "2", "conservation": "3", "section_6_2": "4", "section_6_3": "5"}
    for s in others:
        prefix = numbers.get(s.key)
        out += _section_markdown(s, level=2, prefix=f"{prefix}. " if prefix else "")
    out += ["## Run times", ""]
    out += _table(["study", "time (s)"], [[s.title, f"{s.seconds:.1f}"] for s in result.sections]
                  + [["total", f"{result.seconds:.1f}"]])
    out.append("")
    path = result.output / REPORT_NAME
    try:
        path.write_text("\n".join(out), encoding="utf-8")
    except OSError as exc:
        raise InputError(f"{path}: cannot write the report: {exc.strerror or exc}") from None
    return path


def _anchor(title: str) -> str:
    """GitHub's heading anchor of ``title``."""
    import re

    text = title.strip().lower()
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def _section_markdown(sec: Section, level: int, prefix: str = "") -> list[str]:
    out = ["#" * level + f" {prefix}{sec.title}", ""]
    out += sec.body
    out.append("")
    for fig in sec.figures:
        caption = fig.caption.rstrip(".")
        out += [f"![{caption}]({fig.file})", "", f"*{caption}.*", ""]
    if sec.checks:
        out += _check_rows(sec.checks)
        out.append("")
    return out


def verify_cli(args) -> int:
    """``emuscl verify [--quick] [-o DIR]``: run the suite, write DIR/report.md (default
    ``verification_report/``) with its figures, print a summary; 0 if every check
    passed, 1 otherwise."""
    import sys

    quick = bool(getattr(args, "quick", False))
    directory = Path(getattr(args, "output", None) or "verification_report")

    def log(text):
        print(f"emuscl verify: {text}", flush=True)

    result = run_suite(directory, quick=quick, log=log)
    path = write_report(result)
    checks = result.checks
    failed = [c for c in checks if not c.passed]
    for c in failed:
        print(f"FAIL  {c.section}: {c.name}: expected {c.expectation}, measured {c.measured}",
              file=sys.stderr)
    print(f"emuscl verify: {len(checks) - len(failed)} of {len(checks)} checks passed in "
          f"{result.seconds:.0f} s; report: {path}")
    return exit_code(checks)
