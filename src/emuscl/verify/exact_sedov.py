"""The Sedov-Taylor blast wave: the self-similar solution of a point explosion.

An energy E released at t = 0 at the centre (plane, axis or point) of a polytropic gas
(gamma) of uniform density rho0 and zero pressure drives a strong shock of radius

    R(t) = xi0 (E t² / rho0)^(1 / (k + 2)),   k = 1, 2, 3 (planar, cylindrical, spherical)

(Sedov, *Similarity and Dimensional Methods in Mechanics*, 1959, ch. IV; Taylor, Proc.
R. Soc. A 201 (1950) 159; Kamm & Timmes, LA-UR-07-2849, 2007). With lambda = r / R,
delta = 2 / (k + 2) (R ~ t^delta) and

    u = R' f(lambda),   rho = rho0 g(lambda),   p = rho0 R'² h(lambda),

the Euler equations (mass, momentum, and the entropy p rho^-gamma carried by the gas)
become the ordinary differential equations

    (f - lambda) g' + g f' + (k - 1) g f / lambda = 0,
    (f - lambda) f' + h' / g + (delta - 1)/delta f = 0,
    (f - lambda) (h'/h - gamma g'/g) + 2 (delta - 1)/delta = 0,

started at the shock (lambda = 1) by the strong-shock Rankine-Hugoniot conditions
``f = h = 2/(gamma + 1)``, ``g = (gamma + 1)/(gamma - 1)``, and integrated inwards
towards the centre (here by SciPy's DOP853; the flow behind the shock stays subsonic
relative to the similarity lines, so ``(f - lambda)² < gamma h / g`` and the system is
regular on 0 < lambda <= 1). The energy behind the shock,

    E = sigma_k rho0 R^(k+2) / t² delta² integral_0^1 (g f²/2 + h/(gamma - 1)) lambda^(k-1) dlambda
      = alpha rho0 R^(k+2) / t²,

gives ``xi0 = alpha^(-1/(k+2))``; sigma_k is 2 (planar: per unit area, the slab on both
sides of the plane), 2 pi (cylindrical: per unit length) and 4 pi (spherical). Spherical
gamma = 1.4: alpha = 0.851, xi0 = 1.033; gamma = 5/3: xi0 = 1.152.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy.integrate import solve_ivp

#: The dimension k of each geometry (the area grows as r^(k-1)).
GEOMETRY_DIMENSION = {"planar": 1, "cylindrical": 2, "spherical": 3}
#: sigma_k: the measure of the unit sphere in k dimensions (planar: both sides).
GEOMETRY_MEASURE = {"planar": 2.0, "cylindrical": 2.0 * math.pi, "spherical": 4.0 * math.pi}
#: The integration stops at this lambda; below it the centre's asymptotic state holds.
LAMBDA_MIN = 1e-6
#: Relative and absolute tolerances of the ODE integration.
ODE_RTOL = 1e-11
ODE_ATOL = 1e-14


def _derivatives(lam: float, y, k: int, gamma: float, delta: float):
    """d(f, g, h, I)/dlambda of the similarity ODEs (the module docstring); I is the
    energy integral's integrand accumulated from lambda = 1."""
    f, g, h, _ = y
    w = f - lam
    q = (delta - 1.0) / delta
    c2 = gamma * h / g
    df = (-q * f * w + (h / g) * (2.0 * q + gamma * (k - 1) * f / lam)) / (w * w - c2)
    dg = -g * ((k - 1) * f / lam + df) / w
    dh = h * (-2.0 * q / w + gamma * dg / g)
    de = (0.5 * g * f * f + h / (gamma - 1.0)) * lam ** (k - 1)
    return [df, dg, dh, de]


@dataclass(frozen=True)
class SedovSolution:
    """The Sedov-Taylor blast wave of one geometry and gamma (uniform rho0, p0 = 0)."""

    geometry: str = "spherical"
    gamma: float = 1.4

    @property
    def k(self) -> int:
        try:
            return GEOMETRY_DIMENSION[self.geometry]
        except KeyError:
            raise ValueError(f"unknown geometry {self.geometry!r} (planar, cylindrical or "
                             "spherical)") from None

    @property
    def delta(self) -> float:
        """The exponent of R ~ t^delta, 2 / (k + 2)."""
        return 2.0 / (self.k + 2)

    @cached_property
    def _ode(self):
        g1 = self.gamma
        y1 = [2.0 / (g1 + 1.0), (g1 + 1.0) / (g1 - 1.0), 2.0 / (g1 + 1.0), 0.0]
        sol = solve_ivp(_derivatives, (1.0, LAMBDA_MIN), y1, method="DOP853",
                        args=(self.k, g1, self.delta), rtol=ODE_RTOL, atol=ODE_ATOL,
                        dense_output=True)
        if not sol.success:  # pragma: no cover - the system is regular for 1 < gamma < 7
            raise ArithmeticError(f"Sedov ODEs (gamma = {g1}, k = {self.k}): {sol.message}")
        return sol

    @cached_property
    def energy_integral(self) -> float:
        """integral_0^1 (g f²/2 + h/(gamma - 1)) lambda^(k-1) dlambda."""
        f, g, h, partial = self._ode.y[:, -1]
        core = h / (self.gamma - 1.0) * LAMBDA_MIN ** self.k / self.k  # the centre's rest
        return -partial + core

    @property
    def alpha(self) -> float:
        """E = alpha rho0 R^(k+2) / t²."""
        return GEOMETRY_MEASURE[self.geometry] * self.delta ** 2 * self.energy_integral

    @property
    def xi0(self) -> float:
        """R(t) = xi0 (E t² / rho0)^(1/(k+2))."""
        return self.alpha ** (-1.0 / (self.k + 2))

    def shock_radius(self, t: float, energy: float, rho0: float) -> float:
        return self.xi0 * (energy * t * t / rho0) ** (1.0 / (self.k + 2))

    def shock_speed(self, t: float, energy: float, rho0: float) -> float:
        return self.delta * self.shock_radius(t, energy, rho0) / t

    def similarity(self, lam) -> tuple:
        """(f, g, h) at lambda = r / R in [0, 1]; below LAMBDA_MIN the centre's limits
        (f linear in lambda, g -> the value at LAMBDA_MIN scaled to zero, h constant)."""
        lam = np.clip(np.asarray(lam, dtype=float), 0.0, 1.0)
        inner = lam < LAMBDA_MIN
        values = self._ode.sol(np.where(inner, LAMBDA_MIN, lam).ravel())
        f, g, h = (v.reshape(lam.shape) for v in values[:3])
        scale = np.where(inner, lam / LAMBDA_MIN, 1.0)
        return f * scale, np.where(inner, g * scale, g), h

    def profiles(self, r, t: float, energy: float, rho0: float) -> dict:
        """rho, u, p at the radii ``r`` and the time ``t`` for the energy ``energy``
        (the whole blast's, see the module docstring) in the gas of density ``rho0``;
        outside the shock the gas at rest (rho0, 0, 0)."""
        r = np.asarray(r, dtype=float)
        radius = self.shock_radius(t, energy, rho0)
        speed = self.delta * radius / t
        lam = r / radius
        f, g, h = self.similarity(lam)
        inside = lam <= 1.0
        return dict(rho=np.where(inside, rho0 * g, rho0),
                    u=np.where(inside, speed * f, 0.0),
                    p=np.where(inside, rho0 * speed ** 2 * h, 0.0))

    def post_shock(self, t: float, energy: float, rho0: float) -> dict:
        """The strong-shock state behind the shock: rho, u, p."""
        speed = self.shock_speed(t, energy, rho0)
        g = self.gamma
        return dict(rho=rho0 * (g + 1.0) / (g - 1.0), u=2.0 * speed / (g + 1.0),
                    p=2.0 * rho0 * speed ** 2 / (g + 1.0))

    @property
    def centre_pressure_ratio(self) -> float:
        """p(centre) / p(behind the shock), h(0) / h(1)."""
        return float(self.similarity(0.0)[2]) / (2.0 / (self.gamma + 1.0))
