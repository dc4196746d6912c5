"""Cylindrical and spherical symmetry against exact solutions (issue 19): Noh's implosion
(:mod:`.exact_noh`), the Sedov-Taylor blast wave (:mod:`.exact_sedov`) and a small
acoustic pulse through the centre (:mod:`.exact_pulse`).

Every run is a deck (``[run] geometry``, x the radius, the centre a ``wall`` at x = 0)
stepped to its end without output; the measurements read the cells at the end:

* Noh (gamma = 5/3, rho = 1, u = -1, p = 1e-6 on [0, 1], inflow u = -1 at x = 1,
  t = 0.6; on the Lagrangian mesh the gas starts on [0, 1.6], :func:`noh_problem`):
  the shock position (where the density crosses the mean of its exact values
  on both sides), the plateau density between :data:`NOH_PLATEAU` (clear of the wall
  heating next to the centre and of the shock), the density at x = 0.5, and the extent
  of the wall-heating dip (the cells next to the centre below 0.9 of the plateau);
* Sedov-Taylor (spherical, gamma = 1.4, rho0 = 1, E = 1 deposited as pressure in the
  first :data:`SEDOV_DEPOSIT_CELLS` cells, ambient pressure :data:`SEDOV_AMBIENT`):
  the shock radius against ``R(t) = xi0 (E t² / rho0)^(1/5)``, the L1 error of the
  density against the exact cell averages and the pressure at the centre;
* the acoustic pulse (gamma = 1.4, rho0 = p0 = 1, amplitude :data:`PULSE_AMPLITUDE` p0,
  at rest at t = 0, one layer per cell carrying the exact cell averages) after it has
  passed through the centre: L1 errors of p' and u and their observed orders.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..deck import parse_deck
from ..errors import NumericalFailure
from ..scheme.driver import advance_to
from ..scheme.grid import STEP_OK
from ..simulation import Simulation
from .checks import Figure, Section, check, format_value, markdown_table
from .exact_noh import NohSolution
from .exact_pulse import AcousticPulse
from .exact_sedov import SedovSolution
from .norms import observed_orders

#: Noh's problem (Noh 1987; the issue's parameters).
NOH_GAMMA = 5.0 / 3.0
NOH_T = 0.6
NOH_P0 = 1e-6
NOH_CELLS = (200, 400)
NOH_GEOMETRIES = ("cylindrical", "spherical")
#: The plateau density is averaged over these radii (the shock sits at 0.2).
NOH_PLATEAU = (0.05, 0.15)
#: The pre-shock density is read here.
NOH_PRESHOCK_X = 0.5
#: A cell next to the centre belongs to the wall-heating dip below this fraction of the
#: exact plateau.
WALL_HEATING_FRACTION = 0.9

#: The Sedov-Taylor blast (spherical, gamma = 1.4; the issue's problem).
SEDOV_GAMMA = 1.4
SEDOV_ENERGY = 1.0  # J, the whole sphere's
SEDOV_RHO0 = 1.0
SEDOV_AMBIENT = 1e-6  # Pa: 3e-6 of the pressure behind the shock at t_end
SEDOV_T = 0.45  # R(t) = 0.750
SEDOV_CELLS = (200, 400)
SEDOV_DEPOSIT_CELLS = 2

#: The acoustic pulse (a gas at rest, p0 = rho0 = 1).
PULSE_GAMMA = 1.4
PULSE_AMPLITUDE = 1e-6
PULSE_LENGTH = 1.5  # m: the outgoing half stays inside up to the end
PULSE_CT = 0.7  # c t_end: the converging half has passed the centre (r0 = 0.4, w = 0.2)
PULSE_CELLS = (150, 300, 600)

#: Check bounds, each about twice the error measured at the coarser mesh (200 cells; the
#: measured values are in docs/gallery.md, "Geometry"), far inside what a wrong geometric
#: term would give (a planar-like compression puts the plateau at 4, the pre-shock
#: density at 1; gamma = 5/3's xi0 moves the Sedov shock by 11 %).
NOH_SHOCK_TOLERANCE = 0.005  # m, |R - 0.2|; measured 0.0028 (spherical, 200 cells)
#: Relative plateau tolerance per geometry; measured -1.1 % and -3.8 % at 200 cells.
NOH_PLATEAU_TOLERANCE = {"cylindrical": 0.02, "spherical": 0.05}
#: The plateau error at 400 cells over the one at 200 (first order: 0.5, measured 0.49).
NOH_PLATEAU_CONVERGENCE = 0.7
NOH_PRESHOCK_TOLERANCE = 1e-3  # relative; measured 3e-5
SEDOV_RADIUS_TOLERANCE = 0.006  # relative; measured 0.29 % at 200 cells
SEDOV_L1_BOUND = 0.04  # kg/m^2: L1(rho) over [0, 1]; measured 0.020 at 200 cells
SEDOV_L1_ORDER = 0.7  # measured 0.98
#: p(centre) / p(behind the shock) against the exact 0.3655; measured -0.8 % at 200 cells.
SEDOV_CENTRE_TOLERANCE = 0.02
PULSE_ORDER_2 = 1.8  # measured 2.07
#: First order approaches 1 from below on these meshes (measured 0.70 then 0.80; planar
#: 0.75 then 0.85).
PULSE_ORDER_1 = (0.7, 1.2)

_GAS = """
[materials.gas]
model = "gas"
gamma = {gamma!r}
"""

_HEAD = """
title = "{title} (emuscl.verify)"
[run]
t_end = {t_end!r}
order = {order}
{geometry}
[boundary]
left = {{ type = "wall" }}
right = {right}
"""

_LAYER = """
[[layers]]
material = "gas"
x = [{x0!r}, {x1!r}]
cells = {cells}
state = {{ rho = {rho!r}, u = {u!r}, p = {p!r} }}
"""


def _deck(title, t_end, order, geometry, right, gamma, layers) -> str:
    key = "" if geometry == "planar" else f'geometry = "{geometry}"'
    text = _HEAD.format(title=title, t_end=t_end, order=order, geometry=key, right=right)
    text += _GAS.format(gamma=gamma)
    return text + "".join(_LAYER.format(**layer) for layer in layers)


def noh_problem(geometry: str, cells: int, order: int = 2):
    """Noh's implosion in ``geometry`` with cells of width 1/``cells`` at t = 0.

    The mesh is Lagrangian: the outer face moves in with the gas (a ``velocity``
    boundary, u = -1), so the gas starts on [0, 1 + NOH_T] and its outer face is at
    x = 1 at t = NOH_T: the gas on [0, 1] then is the gas of the Eulerian problem on
    [0, 1] with inflow at x = 1."""
    length = 1.0 + NOH_T
    text = _deck("Noh's implosion", NOH_T, order, geometry,
                 '{ type = "velocity", value = -1.0 }', NOH_GAMMA,
                 [dict(x0=0.0, x1=length, cells=round(cells * length), rho=1.0, u=-1.0,
                       p=NOH_P0)])
    return parse_deck(text, "noh (emuscl.verify)", Path.cwd())


def sedov_deposit_pressure(cells: int, geometry: str = "spherical") -> float:
    """The pressure that puts SEDOV_ENERGY into the first SEDOV_DEPOSIT_CELLS cells of
    [0, 1] (the whole blast's energy: 4 pi r^3/3, 2 pi r^2/2 per unit length, or both
    sides of the plane 2 r)."""
    radius = SEDOV_DEPOSIT_CELLS / cells
    volume = {"spherical": 4.0 * math.pi * radius ** 3 / 3.0,
              "cylindrical": math.pi * radius ** 2, "planar": 2.0 * radius}[geometry]
    return (SEDOV_GAMMA - 1.0) * SEDOV_ENERGY / volume


def sedov_problem(cells: int, order: int = 2, geometry: str = "spherical"):
    """The Sedov-Taylor blast on [0, 1] with ``cells`` cells."""
    a = SEDOV_DEPOSIT_CELLS / cells
    layers = [dict(x0=0.0, x1=a, cells=SEDOV_DEPOSIT_CELLS, rho=SEDOV_RHO0, u=0.0,
                   p=sedov_deposit_pressure(cells, geometry)),
              dict(x0=a, x1=1.0, cells=cells - SEDOV_DEPOSIT_CELLS, rho=SEDOV_RHO0, u=0.0,
                   p=SEDOV_AMBIENT)]
    text = _deck("Sedov-Taylor blast wave", SEDOV_T, order, geometry,
                 '{ type = "wall" }', SEDOV_GAMMA, layers)
    return parse_deck(text, "sedov (emuscl.verify)", Path.cwd())


def pulse_solution(geometry: str = "spherical") -> AcousticPulse:
    c = math.sqrt(PULSE_GAMMA)
    return AcousticPulse(geometry, rho0=1.0, c=c, amplitude=PULSE_AMPLITUDE)


def pulse_problem(cells: int, order: int, geometry: str = "spherical"):
    """The pulse at rest on [0, PULSE_LENGTH]: one layer per cell holding the exact cell
    averages of p (and the isentropic rho = rho0 + p'/c²)."""
    pulse = pulse_solution(geometry)
    edges = np.linspace(0.0, PULSE_LENGTH, cells + 1)
    p = pulse.cell_averages(edges, 0.0)["p"]
    layers = [dict(x0=float(edges[j]), x1=float(edges[j + 1]), cells=1,
                   rho=1.0 + float(p[j]) / pulse.c ** 2, u=0.0, p=1.0 + float(p[j]))
              for j in range(cells)]
    text = _deck("acoustic pulse through the centre", PULSE_CT / pulse.c, order, geometry,
                 '{ type = "transmissive" }', PULSE_GAMMA, layers)
    return parse_deck(text, "pulse (emuscl.verify)", Path.cwd())


def final_state(problem) -> dict:
    """Run ``problem`` to its end without output: the cells' x, rho, u, p and edges."""
    sim = Simulation(problem)
    chunk, _ = advance_to(sim.grid, problem.t_end, sim.settings)
    if chunk.status != STEP_OK:
        raise NumericalFailure(f"{problem.title}: step failed at t = {chunk.t:.6e} s "
                               f"(status {chunk.status})")
    cells, nodes = sim.frame_arrays()
    edges = np.concatenate([[nodes["x_plus"][0]], nodes["x_minus"][1:]])
    return dict(cells, edges=edges, t=chunk.t)


def crossing(x, q, level: float) -> float:
    """Where ``q`` last falls through ``level`` going out in x (linear between cells)."""
    above = np.nonzero(q > level)[0]
    if above.size == 0 or above[-1] == len(q) - 1:
        return math.nan
    j = above[-1]
    return float(x[j] + (x[j + 1] - x[j]) * (q[j] - level) / (q[j] - q[j + 1]))


def noh_measure(geometry: str, cells: int) -> dict:
    """Shock position, plateau density, pre-shock density at x = 0.5 and the wall-heating
    dip of Noh's problem."""
    exact = NohSolution(geometry, NOH_GAMMA, p0=NOH_P0)
    end = final_state(noh_problem(geometry, cells))
    x, rho = end["x"], end["rho"]
    radius = exact.shock_radius(NOH_T)
    level = 0.5 * (exact.shocked_density + float(exact.preshock_density(radius, NOH_T)))
    plateau = (x >= NOH_PLATEAU[0]) & (x <= NOH_PLATEAU[1])
    low = rho < WALL_HEATING_FRACTION * exact.shocked_density
    dip = int(np.argmax(~low)) if low[0] else 0  # the cells from the centre below 0.9
    return dict(x=x, rho=rho, u=end["u"], p=end["p"], shock=crossing(x, rho, level),
                plateau=float(np.mean(rho[plateau])), plateau_exact=exact.shocked_density,
                preshock=float(np.interp(NOH_PRESHOCK_X, x, rho)),
                preshock_exact=float(exact.preshock_density(NOH_PRESHOCK_X, NOH_T)),
                dip_cells=dip, dip_radius=float(end["edges"][dip]), rho_centre=float(rho[0]),
                exact=exact)


def _volume_average(function, lo, hi, n: int, split: float) -> np.ndarray:
    """Volume averages (weight r^n) of ``function(r)`` over [lo, hi], each cell cut at
    ``split`` (a discontinuity) and integrated by Gauss-Legendre on both pieces."""
    nodes, weights = np.polynomial.legendre.leggauss(6)
    total = np.zeros_like(lo)
    volume = np.zeros_like(lo)
    for a, b in ((lo, np.minimum(hi, split)), (np.maximum(lo, split), hi)):
        b = np.maximum(a, b)
        r = 0.5 * (a + b)[:, None] + 0.5 * (b - a)[:, None] * nodes[None, :]
        w = 0.5 * (b - a)[:, None] * weights[None, :] * r ** n
        total += np.sum(function(r) * w, axis=1)
        volume += np.sum(w, axis=1)
    return total / volume


def sedov_measure(cells: int, geometry: str = "spherical") -> dict:
    """Shock radius and L1(rho) of the Sedov-Taylor blast."""
    exact = SedovSolution(geometry, SEDOV_GAMMA)
    end = final_state(sedov_problem(cells, geometry=geometry))
    x, rho, edges = end["x"], end["rho"], end["edges"]
    t = end["t"]
    radius = exact.shock_radius(t, SEDOV_ENERGY, SEDOV_RHO0)
    jump = exact.post_shock(t, SEDOV_ENERGY, SEDOV_RHO0)
    shock = crossing(x, rho, 0.5 * (SEDOV_RHO0 + jump["rho"]))
    average = _volume_average(lambda r: exact.profiles(r, t, SEDOV_ENERGY, SEDOV_RHO0)["rho"],
                              edges[:-1], edges[1:], exact.k - 1, radius)
    l1 = float(np.sum(np.abs(rho - average) * np.diff(edges)))
    return dict(x=x, rho=rho, u=end["u"], p=end["p"], t=t, radius=radius, shock=shock,
                error=shock / radius - 1.0, L1_rho=l1, peak=float(np.max(rho)),
                p_centre=float(end["p"][0]), jump=jump, exact=exact)


def pulse_errors(cells: int, order: int, geometry: str = "spherical") -> dict:
    """L1 errors of p' and u (over x, divided by the amplitude) of the pulse."""
    pulse = pulse_solution(geometry)
    end = final_state(pulse_problem(cells, order, geometry))
    exact = pulse.cell_averages(end["edges"], end["t"])
    dx = np.diff(end["edges"])
    return dict(cells=cells, x=end["x"], p=end["p"] - 1.0, u=end["u"], exact=exact,
                L1_p=float(np.sum(np.abs(end["p"] - 1.0 - exact["p"]) * dx)) / PULSE_AMPLITUDE,
                L1_u=float(np.sum(np.abs(end["u"] - exact["u"]) * dx)) / PULSE_AMPLITUDE,
                t=end["t"], pulse=pulse)


def _noh_checks(sec: Section, name: str, results: dict) -> None:
    for (geometry, cells), m in results.items():
        label = f"Noh {geometry}, {cells} cells"
        sec.add(check(name, f"{label}: shock position", m["shock"], "within",
                      (0.2, NOH_SHOCK_TOLERANCE), unit="m", digits=4))
        tolerance = NOH_PLATEAU_TOLERANCE[geometry]
        sec.add(check(name, f"{label}: plateau density on {NOH_PLATEAU}",
                      m["plateau"] / m["plateau_exact"] - 1.0, "within",
                      (0.0, tolerance), digits=3,
                      expectation=f"ρ = {m['plateau_exact']:g} within {100 * tolerance:g} %",
                      measured=f"{m['plateau']:.4g} ({100 * (m['plateau'] / m['plateau_exact'] - 1):+.2f} %)"))
        sec.add(check(name, f"{label}: pre-shock density at x = {NOH_PRESHOCK_X}",
                      m["preshock"] / m["preshock_exact"] - 1.0, "within",
                      (0.0, NOH_PRESHOCK_TOLERANCE),
                      expectation=f"(1 + t/r)^n = {m['preshock_exact']:.4g} within "
                      f"{100 * NOH_PRESHOCK_TOLERANCE:g} %",
                      measured=f"{m['preshock']:.6g} ({100 * (m['preshock'] / m['preshock_exact'] - 1):+.4f} %)"))
        sec.add(check(name, f"{label}: the wall-heating dip ends before the plateau",
                      m["dip_radius"], "<", NOH_PLATEAU[0], unit="m", digits=3,
                      expectation=f"cells below {WALL_HEATING_FRACTION:g} of the plateau end "
                      f"at r < {NOH_PLATEAU[0]:g} m"))
    coarse, fine = NOH_CELLS
    for geometry in NOH_GEOMETRIES:
        if (geometry, coarse) not in results or (geometry, fine) not in results:
            continue
        errors = [abs(results[(geometry, n)]["plateau"] / results[(geometry, n)]["plateau_exact"]
                      - 1.0) for n in (coarse, fine)]
        sec.add(check(name, f"Noh {geometry}: the plateau error falls with N",
                      errors[1] / errors[0], "<=", NOH_PLATEAU_CONVERGENCE,
                      expectation=f"error at {fine} cells ≤ {NOH_PLATEAU_CONVERGENCE:g} of the "
                      f"error at {coarse}"))


def _noh_table(results: dict) -> list[str]:
    rows = []
    for (geometry, cells), m in results.items():
        rows.append([geometry, cells, f"{m['shock']:.4f}", f"{m['plateau']:.3f}",
                     f"{m['plateau_exact']:g}", f"{m['preshock']:.4f}",
                     f"{m['preshock_exact']:.4g}", f"{m['rho_centre']:.3g}", m["dip_cells"],
                     f"{m['dip_radius']:.4f}"])
    return markdown_table(["geometry", "N", "shock (exact 0.2)", f"plateau ρ on {NOH_PLATEAU}",
                           "exact", "ρ(0.5)", "exact", "ρ, cell at the centre",
                           "dip (cells)", "dip ends at r (m)"], rows)


def _pulse_rows(errors: dict) -> list[list]:
    rows = []
    for (geometry, order), res in errors.items():
        ns = [r["cells"] for r in res]
        orders_p = observed_orders(ns, [r["L1_p"] for r in res])
        orders_u = observed_orders(ns, [r["L1_u"] for r in res])
        for i, r in enumerate(res):
            rows.append([geometry if i == 0 else "", order if i == 0 else "", r["cells"],
                         format_value(r["L1_p"]), "" if i == 0 else f"{orders_p[i - 1]:.2f}",
                         format_value(r["L1_u"]), "" if i == 0 else f"{orders_u[i - 1]:.2f}"])
    return rows


def geometry_study(directory: Path | None = None, figures: bool = True,
                   pulse_cells=PULSE_CELLS) -> Section:
    """Noh (cylindrical, spherical), Sedov-Taylor (spherical) and the acoustic pulse
    (spherical, planar for comparison), checked and drawn."""
    title = "Geometry: Noh, Sedov-Taylor, acoustic pulse"
    sec = Section("geometry", title)
    name = "geometry"
    noh = {(g, n): noh_measure(g, n) for g in NOH_GEOMETRIES for n in NOH_CELLS}
    _noh_checks(sec, name, noh)
    sedov = {n: sedov_measure(n) for n in SEDOV_CELLS}
    for n, m in sedov.items():
        sec.add(check(name, f"Sedov-Taylor, {n} cells: shock radius", 100.0 * m["error"],
                      "within", (0.0, 100.0 * SEDOV_RADIUS_TOLERANCE), unit="%",
                      expectation=f"R = {m['radius']:.4f} m within "
                      f"{100 * SEDOV_RADIUS_TOLERANCE:g} %"))
        sec.add(check(name, f"Sedov-Taylor, {n} cells: L1(ρ) against the self-similar "
                      "profile", m["L1_rho"], "<=", SEDOV_L1_BOUND, unit="kg/m²"))
        ratio = m["p_centre"] / m["jump"]["p"]
        exact_ratio = m["exact"].centre_pressure_ratio
        sec.add(check(name, f"Sedov-Taylor, {n} cells: p(centre) / p(shock)",
                      ratio / exact_ratio - 1.0, "within", (0.0, SEDOV_CENTRE_TOLERANCE),
                      expectation=f"{exact_ratio:.4f} within {100 * SEDOV_CENTRE_TOLERANCE:g} %",
                      measured=f"{ratio:.4f} ({100 * (ratio / exact_ratio - 1):+.2f} %)"))
    l1 = [sedov[n]["L1_rho"] for n in SEDOV_CELLS]
    sedov_order = observed_orders(list(SEDOV_CELLS), l1)[-1]
    sec.add(check(name, "Sedov-Taylor: L1(ρ) falls with N", sedov_order, ">=", SEDOV_L1_ORDER,
                  expectation=f"observed order ≥ {SEDOV_L1_ORDER:g} (a shock: 1 at best)"))
    pulse = {(g, o): [pulse_errors(n, o, g) for n in pulse_cells]
             for g in ("spherical", "planar") for o in (1, 2)}
    ns = list(pulse_cells)
    for order, bound in ((2, PULSE_ORDER_2), (1, PULSE_ORDER_1)):
        for q in ("p", "u"):
            value = observed_orders(ns, [r[f"L1_{q}"] for r in pulse[("spherical", order)]])[-1]
            relation = ">=" if order == 2 else "between"
            sec.add(check(name, f"spherical acoustic pulse, order {order}: observed order "
                          f"of L1({q}') {ns[-2]} → {ns[-1]}" if q == "p" else
                          f"spherical acoustic pulse, order {order}: observed order of "
                          f"L1(u) {ns[-2]} → {ns[-1]}", value, relation, bound, digits=3))
    sec.data.update(noh=noh, sedov=sedov, pulse=pulse, sedov_order=sedov_order)
    sedov_rows = [[n, f"{m['radius']:.4f}", f"{m['shock']:.4f}", f"{100 * m['error']:+.2f} %",
                   f"{m['peak']:.3f}", format_value(m["L1_rho"])] for n, m in sedov.items()]
    s = sedov[SEDOV_CELLS[-1]]
    sec.body += _body(noh, sedov_rows, pulse, s)
    if figures and directory is not None:
        sec.figures += _figures(noh, sedov, pulse, directory)
    return sec


def _body(noh, sedov_rows, pulse, s) -> list[str]:
    exact = s["exact"]
    out = [
        "Cylindrical and spherical symmetry (docs/theory.md): x is the radius, the centre a "
        "wall at x = 0. Exact solutions written apart from the scheme "
        "(`emuscl.verify.exact_noh`, `exact_sedov`, `exact_pulse`).", "",
        f"**Noh's implosion** (γ = 5/3, ρ = 1, u = -1, p = {NOH_P0:g} on [0, 1], inflow "
        f"u = -1 at x = 1, t = {NOH_T}; on the Lagrangian mesh the gas starts on "
        f"[0, {1 + NOH_T:g}] in cells of width 1/N and its outer face, a velocity boundary, "
        f"reaches x = 1 at t = {NOH_T}): the shock at r = 0.2, ρ = 16 (cylindrical) / 64 "
        "(spherical) behind it, (1 + t/r)^n in front (2.2 / 4.84 at x = 0.5). The shock "
        "position is where ρ crosses the mean of the exact values on both sides of it; the "
        f"plateau is the mean over {NOH_PLATEAU[0]:g} ≤ x ≤ {NOH_PLATEAU[1]:g}. *Wall "
        "heating*: the cells next to the centre were shocked first, by a shock that had not "
        "yet reached its similarity speed, and hold too much entropy and too little density "
        f"(Noh 1987); the dip (cells below {WALL_HEATING_FRACTION:g} of the plateau) and the "
        "centre cell's density are in the table, not in the plateau's mean.", ""]
    out += _noh_table(noh)
    out += ["", f"**Sedov-Taylor** (spherical, γ = {SEDOV_GAMMA}, ρ0 = {SEDOV_RHO0:g}, "
            f"E = {SEDOV_ENERGY:g} J as pressure in the first {SEDOV_DEPOSIT_CELLS} cells, "
            f"ambient p = {SEDOV_AMBIENT:g} Pa, t = {SEDOV_T}): ξ0 = {exact.xi0:.4f} "
            f"(α = {exact.alpha:.4f}; the issue's ξ0 ≈ 1.15 is γ = 5/3's, 1.1517), "
            f"R(t) = {s['radius']:.4f} m; behind the shock ρ = "
            f"{s['jump']['rho']:.3g} ρ0, p(centre)/p(shock) = "
            f"{exact.centre_pressure_ratio:.4f} (computed {s['p_centre'] / s['jump']['p']:.4f} "
            f"at {SEDOV_CELLS[-1]} cells). The shock radius is where ρ crosses "
            "(ρ0 + 6 ρ0)/2; L1(ρ) is over [0, 1] against the exact cell averages.", ""]
    out += markdown_table(["N", "R exact (m)", "R computed (m)", "error", "peak ρ", "L1(ρ)"],
                          sedov_rows)
    out += ["", f"**Acoustic pulse** (γ = {PULSE_GAMMA}, ρ0 = p0 = 1, at rest, p' = "
            f"{PULSE_AMPLITUDE:g} (1 - ((r - 0.4)/0.2)²)^6, run to c t = {PULSE_CT}: the "
            "converging half has passed through the centre and diverges; the exact solution "
            "is r p' = F(r - ct) - F(-r - ct)). L1 errors over x divided by the amplitude; "
            "planar (a wall at x = 0) for comparison.", ""]
    out += markdown_table(["geometry", "order", "N", "L1(p')/A (m)", "order", "L1(u)/A",
                           "order"], _pulse_rows(pulse))
    return out


def _figures(noh, sedov, pulse, directory: Path) -> list:
    from ..plot.verification import exact_lines_figure

    coarse, fine = NOH_CELLS
    r = np.linspace(1e-4, 1.0, 2000)
    panels = []
    for geometry in NOH_GEOMETRIES:
        exact = noh[(geometry, fine)]["exact"].profiles(r, NOH_T)
        panels.append((f"Noh, {geometry}", "r (m)", "ρ (kg/m³)", [
            (noh[(geometry, coarse)]["x"], noh[(geometry, coarse)]["rho"], f"{coarse} cells",
             "cells_coarse"),
            (noh[(geometry, fine)]["x"], noh[(geometry, fine)]["rho"], f"{fine} cells", "cells"),
            (r, exact["rho"], "exact", "exact")]))
    figures = [Figure(exact_lines_figure(panels, directory, "geometry_noh.png",
                                         f"Noh's implosion at t = {NOH_T}"),
                      "Noh's implosion, cylindrical and spherical: density against the exact "
                      "solution; the dip at the centre is the wall heating")]
    s_coarse, s_fine = (sedov[n] for n in SEDOV_CELLS)
    exact = s_fine["exact"].profiles(r, s_fine["t"], SEDOV_ENERGY, SEDOV_RHO0)
    panels = [(f"Sedov-Taylor, {q}", "r (m)", unit, [
        (s_coarse["x"], s_coarse[q], f"{SEDOV_CELLS[0]} cells", "cells_coarse"),
        (s_fine["x"], s_fine[q], f"{SEDOV_CELLS[1]} cells", "cells"),
        (r, exact[q], "self-similar", "exact")])
        for q, unit in (("rho", "ρ (kg/m³)"), ("p", "p (Pa)"), ("u", "u (m/s)"))]
    figures.append(Figure(exact_lines_figure(panels, directory, "geometry_sedov.png",
                                             f"Sedov-Taylor blast wave (spherical, γ = "
                                             f"{SEDOV_GAMMA}) at t = {SEDOV_T}"),
                          "Sedov-Taylor blast wave: density, pressure and velocity against "
                          "the self-similar solution"))
    runs = pulse[("spherical", 2)]
    first, last = runs[0], runs[-1]
    rr = np.linspace(1e-3, PULSE_LENGTH, 1500)
    state = last["pulse"].state(rr, last["t"])
    panels = [(f"pulse, {q}" + "'" * (q == "p"), "r (m)", f"{q}" + "'" * (q == "p") + " / A", [
        (first["x"], first[q] / PULSE_AMPLITUDE, f"{first['cells']} cells", "cells_coarse"),
        (last["x"], last[q] / PULSE_AMPLITUDE, f"{last['cells']} cells", "cells"),
        (rr, state[q] / PULSE_AMPLITUDE, "linear exact", "exact")]) for q in ("p", "u")]
    figures.append(Figure(exact_lines_figure(panels, directory, "geometry_pulse.png",
                                             "Spherical acoustic pulse after the centre "
                                             "(order 2)"),
                          "Spherical acoustic pulse after its passage through the centre: p' "
                          "and u (order 2) against the linear exact solution"))
    return figures
