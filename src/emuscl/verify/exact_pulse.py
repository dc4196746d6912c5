"""A small acoustic pulse converging on the centre and diverging: the linear exact
solution in planar and spherical symmetry.

At rest at t = 0 (u = 0) with the pressure perturbation ``P0(r) = A b(r - r0)``, the bump
``b(s) = (1 - (s/w)²)^m`` on |s| < w (r0 > w: clear of the centre), a gas of density rho0
and sound speed c follows linear acoustics, ``rho0 u_t = -p'_r``,
``p'_t = -rho0 c² r^-n (r^n u)_r``. With Q the odd extension of ``r P0(r)``
(spherical, n = 2) or the even extension of ``P0`` (planar, n = 0), d'Alembert's formula
with u = 0 at t = 0 gives

    spherical:  r p' = [Q(r - ct) + Q(r + ct)] / 2 = F(r - ct) - F(-r - ct),  F = Q/2,
                u = [Q(r - ct) - Q(r + ct)] / (2 rho0 c r)
                    - [S(r - ct) - S(r + ct)] / (2 rho0 c r²),
    planar:     p' = [Q(x - ct) + Q(x + ct)] / 2,  u = [Q(x - ct) - Q(x + ct)] / (2 rho0 c),

where S(s) = int_-inf^s Q (even, zero at infinity) is the velocity potential's profile:
``r phi = [S(r - ct) - S(r + ct)] / (2 rho0 c)``, ``u = phi_r``, ``p' = -rho0 phi_t``.
The spherical solution is regular at the centre (r p' = 0 and u = 0 at r = 0): the pulse
passes through the centre, changes sign and diverges. Nonlinear terms are of relative
size A / (rho0 c²); the cell averages (:meth:`AcousticPulse.cell_averages`) are
Gauss-Legendre averages over the cells' volumes.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.polynomial import Polynomial

#: Gauss-Legendre points of a cell average.
GAUSS_POINTS = 6


@dataclass(frozen=True)
class AcousticPulse:
    """The pulse of amplitude ``amplitude`` (Pa) at ``r0`` of half-width ``width`` (m)."""

    geometry: str = "spherical"  # "planar" or "spherical"
    rho0: float = 1.0
    c: float = 1.0
    amplitude: float = 1e-6
    r0: float = 0.4
    width: float = 0.2
    power: int = 6

    def __post_init__(self):
        if self.geometry not in ("planar", "spherical"):
            raise ValueError(f"the acoustic pulse is planar or spherical, not {self.geometry!r}")
        if self.r0 <= self.width:
            raise ValueError("the pulse must start clear of the centre (r0 > width)")

    @cached_property
    def _pieces(self):
        """Q and its antiderivative on the support as polynomials in z = (|s| - r0)/w
        (the bump's own variable, which keeps the coefficients of order one)."""
        bump = self.amplitude * Polynomial([1.0, 0.0, -1.0]) ** self.power
        q = Polynomial([self.r0, self.width]) * bump if self.geometry == "spherical" else bump
        integral = self.width * q.integ(lbnd=-1.0)  # ds = w dz
        return q, integral, float(integral(1.0))

    def q(self, s):
        """Q(s): odd (spherical) or even (planar) in s."""
        s = np.asarray(s, dtype=float)
        q, _, _ = self._pieces
        z = (np.abs(s) - self.r0) / self.width
        value = np.where(np.abs(z) < 1.0, q(np.clip(z, -1.0, 1.0)), 0.0)
        return np.sign(s) * value if self.geometry == "spherical" else value

    def s_integral(self, s):
        """S(s) = int_-inf^s Q (spherical; even, zero outside the support)."""
        s = np.asarray(s, dtype=float)
        _, integral, total = self._pieces
        z = np.clip((np.abs(s) - self.r0) / self.width, -1.0, 1.0)
        return -(total - integral(z))

    def state(self, r, t: float) -> dict:
        """p' and u at the radii ``r`` (> 0 in spherical) and time ``t``."""
        r = np.asarray(r, dtype=float)
        ct = self.c * t
        qm, qp = self.q(r - ct), self.q(r + ct)
        z = 2.0 * self.rho0 * self.c
        if self.geometry == "planar":
            return dict(p=0.5 * (qm + qp), u=(qm - qp) / z)
        sm, sp = self.s_integral(r - ct), self.s_integral(r + ct)
        return dict(p=0.5 * (qm + qp) / r, u=(qm - qp) / (z * r) - (sm - sp) / (z * r * r))

    def cell_averages(self, edges, t: float) -> dict:
        """Volume averages of p' and u over the cells between ``edges`` (m)."""
        edges = np.asarray(edges, dtype=float)
        nodes, weights = np.polynomial.legendre.leggauss(GAUSS_POINTS)
        lo, hi = edges[:-1, None], edges[1:, None]
        r = 0.5 * (lo + hi) + 0.5 * (hi - lo) * nodes[None, :]
        n = 2 if self.geometry == "spherical" else 0
        w = weights[None, :] * r ** n
        values = self.state(r, t)
        return {k: np.sum(v * w, axis=1) / np.sum(w, axis=1) for k, v in values.items()}
