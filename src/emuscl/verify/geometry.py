"""Cylindrical and spherical symmetry against exact solutions (issue 19): Noh's implosion
(:mod:`.exact_noh`), the Sedov-Taylor blast wave (:mod:`.exact_sedov`) and a small
acoustic pulse through the centre (:mod:`.exact_pulse`).

Every run is a deck (``[run] geometry``, x the radius, the centre a ``wall`` at x = 0)
stepped to its end without output; the measurements read the cells at the end:

* Noh (gamma = 5/3, rho = 1, u = -1, p = 1e-6 on [0, 1], inflow u = -1 at x = 1,
  t = 0.6): the shock position (where the density crosses the mean of its exact values
  on both sides), the plateau density between :data:`NOH_PLATEAU` (clear of the wall
  heating next to the centre and of the shock), the density at x = 0.5, and the extent
  of the wall-heating dip (the cells next to the centre below 0.9 of the plateau);
* Sedov-Taylor (spherical, gamma = 1.4, rho0 = 1, E = 1 deposited as pressure in the
  first :data:`SEDOV_DEPOSIT_CELLS` cells, ambient pressure :data:`SEDOV_AMBIENT`):
  the shock radius against ``R(t) = xi0 (E t² / rho0)^(1/5)`` and the L1 error of the
  density against the exact cell averages;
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

#: Check bounds (measured values in the module's report section; docs/gallery.md).
NOH_SHOCK_TOLERANCE = 0.01  # m, |R - 0.2|
NOH_PLATEAU_TOLERANCE = 0.02  # relative
NOH_PRESHOCK_TOLERANCE = 0.01  # relative
SEDOV_RADIUS_TOLERANCE = 0.01  # relative
SEDOV_L1_BOUND = 0.05  # kg/m^2: L1(rho) over [0, 1]
PULSE_ORDER_2 = 1.8
PULSE_ORDER_1 = (0.8, 1.3)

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
    """Noh's implosion on [0, 1] with ``cells`` cells in ``geometry``."""
    text = _deck("Noh's implosion", NOH_T, order, geometry,
                 '{ type = "velocity", value = -1.0 }', NOH_GAMMA,
                 [dict(x0=0.0, x1=1.0, cells=cells, rho=1.0, u=-1.0, p=NOH_P0)])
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
