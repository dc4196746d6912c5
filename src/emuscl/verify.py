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
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import materials as mats
from .eos import curve_lagrangian_c2, tangent_modulus
from .scheme.grid import BC_TRANSMISSIVE, C_DM, C_E, C_P, C_U, C_V, N_XM, N_XP, build_grid

_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(6)


# ------------------------------------------------------------------ Riemann problems


def riemann_errors(problem, order: int | None = None, refine: int = 1) -> dict:
    """Run a Riemann deck and measure L1 errors of rho, u, p against the exact solution.

    Returns a dict with ``n_cells``, ``L1_rho``, ``L1_u``, ``L1_p`` (SI units times m),
    ``vacuum`` (exact), and, when a vacuum opens, the computed and exact border
    positions ``x_minus``, ``x_plus``, ``x_minus_exact``, ``x_plus_exact`` and the
    largest cell width next to them, plus the dataset under ``ds``.
    """
    from .deck import riemann_layers
    from .riemann.solution import solve
    from .simulation import Simulation

    problem = problem.with_refine(refine).with_run(order=order)
    (mat_l, state_l), (mat_r, state_r) = riemann_layers(problem)
    exact = solve((mat_l, state_l), (mat_r, state_r))
    sim = Simulation(problem)
    interface = sim.setup.layer_nodes[0][1]
    x0 = float(sim.grid.node_f[N_XM, interface])
    mu_edges = np.concatenate([[0.0], np.cumsum(sim.grid.cell_f[C_DM])])
    mu_edges -= mu_edges[interface]
    ds = sim.run(None, progress=False)
    t = float(ds.time[-1])
    mu_c = 0.5 * (mu_edges[1:] + mu_edges[:-1])
    ref = exact.sample(mu_c, t, rho_ref=1.0)
    x_minus = ds.x_minus[-1].values
    x_plus = ds.x_plus[-1].values
    dx = x_minus[1:] - x_plus[:-1]
    result = dict(n_cells=int(problem.total_cells), t=t, vacuum=bool(exact.vacuum), ds=ds,
                  exact=exact, steps=sim.steps)
    for name in ("rho", "u", "p"):
        result[f"L1_{name}"] = float(np.sum(np.abs(ds[name][-1].values - ref[name]) * dx))
    if exact.vacuum:
        result["x_minus"] = float(x_minus[interface])
        result["x_plus"] = float(x_plus[interface])
        result["x_minus_exact"] = x0 + exact.u_star_left * t
        result["x_plus_exact"] = x0 + exact.u_star_right * t
        result["dx_border"] = float(max(dx[interface - 1], dx[interface]))
    return result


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
        delta = np.log(self.V_ref / V)
        c2 = np.array([curve_lagrangian_c2(a_s, beta, shear, -1.0, 1.0, self.V_ref, d)
                       for d in np.ravel(delta)]).reshape(np.shape(V))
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
    from .scheme.grid import STEP_OK
    from .scheme.step import advance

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
    faces = np.zeros((6, n_cells))
    events = np.zeros((2 * (n_cells + 1), 3))
    diag = np.zeros(2, dtype=np.int64)
    t = 0.0
    steps = 0
    while t < t_end:
        status, dt, _ = advance(wave.params, grid.cell_f, grid.cell_i, grid.node_f, grid.node_i,
                                grid.bc_kind, grid.bc_left, grid.bc_right, faces, t, t_end - t,
                                cfl, order, 1e-12, events, diag)
        if status != STEP_OK:
            raise RuntimeError(f"smooth {case} run failed at t = {t}: status {status}")
        t = t_end if dt >= (t_end - t) * (1 - 1e-12) else t + dt
        steps += 1
    exact = wave.cell_averages(mu_edges, t_end)
    dm = np.diff(mu_edges)
    return dict(n_cells=n_cells, steps=steps, t=t_end,
                L1_V=float(np.sum(np.abs(grid.cell_f[C_V] - exact["V"]) * dm)),
                L1_u=float(np.sum(np.abs(grid.cell_f[C_U] - exact["u"]) * dm) / wave.length),
                scale_u=float(np.max(np.abs(exact["u"]))))
