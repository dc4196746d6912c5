"""Smooth simple waves of the p-system with their exact solution.

A right-moving simple wave of ``V_t = u_mu``, ``u_t = -P(V)_mu`` on a single-valued curve
P(V): the isentrope of a gas (``P V^gamma`` constant), the Tait curve of water or the
elastic branch of a solid below yield. ``V`` is constant along the characteristics
``mu = mu_0 + C(V_0(mu_0)) t`` and ``u = J - Phi(V)`` with ``Phi' = C``; before the wave
breaks the solution is smooth and known exactly. Cell averages come from 6-point
Gauss-Legendre quadrature.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import materials as mats
from ..eos import curve_constants, curve_lagrangian_c2_elastic, tangent_modulus, water_volume

_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(6)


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
        _, beta, shear, _, _, _ = curve_constants(self.params, self.row)
        delta = np.ascontiguousarray(np.ravel(np.log(self.V_ref / V)), dtype=np.float64)
        c2 = curve_lagrangian_c2_elastic(a_s, beta, shear, self.V_ref, delta).reshape(np.shape(V))
        return np.sqrt(c2)

    def pressure(self, V):
        V = np.asarray(V, dtype=float)
        phase = int(self.params[self.row, mats.PHASE])
        if phase == mats.GAS:
            gamma = self.params[self.row, mats.GAMMA]
            return self.entropy * V ** (-gamma)
        a_s = tangent_modulus(self.params, self.row, self.V_ref)
        _, beta, shear, _, _, _ = curve_constants(self.params, self.row)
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


SMOOTH_CASES = {
    # material, rho, p, relative amplitude; t_end is 25 % of the domain's crossing time
    "gas": (mats.IdealGas(gamma=1.4), 1.0, 1.0e5, 0.02),
    "water": (mats.LIBRARY["water"], None, 1.0e6, 2.0e-3),
    "solid": (mats.LIBRARY["steel"], None, 1.0e5, 1.0e-3),
}


def smooth_wave(case: str) -> SimpleWave:
    """The simple wave of ``case`` (a key of :data:`SMOOTH_CASES`) on 1 m of material."""
    material, rho, p, amplitude = SMOOTH_CASES[case]
    params = mats.pack([material])
    if isinstance(material, mats.Water):
        rho = 1.0 / water_volume(params, 0, p)
    elif rho is None:  # solid at the reference state with zero shear
        compression = 1.0 + (p - material.p_a) * material.beta / material.m
        rho = material.rho_a * compression ** (1.0 / material.beta)
    V = 1.0 / rho
    entropy = p * V ** material.gamma if isinstance(material, mats.IdealGas) else 0.0
    return SimpleWave(params=params, row=0, V_ref=V, P_ref=p, amplitude=amplitude,
                      length=rho * 1.0, entropy=entropy)

