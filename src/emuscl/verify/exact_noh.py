"""Noh's implosion: the exact solution (Noh, J. Comput. Phys. 72 (1987) 78).

A polytropic gas (gamma) of density rho0 streams towards the centre (the plane, axis or
point r = 0) at the speed |u0|, cold (p0 = 0). A shock leaves the centre at once with the
constant speed ``D = (gamma - 1) |u0| / 2``; behind it the gas is at rest, and in front
of it the converging flow compresses the gas by the geometry alone:

    r < D t:  rho = rho0 ((gamma + 1)/(gamma - 1))^(n + 1),  u = 0,
              p = rho0 u0² (gamma + 1)/2 ((gamma + 1)/(gamma - 1))^n,
    r > D t:  rho = rho0 (1 + |u0| t / r)^n,  u = u0,  p = p0 (rho / rho0)^gamma,

with n = k - 1 = 0, 1, 2 in planar, cylindrical and spherical symmetry. The pre-shock
density follows from mass conservation along the straight particle paths
``r = r0 - |u0| t`` (``rho r^n = rho0 r0^n``); the shocked state from the
Rankine-Hugoniot conditions of a strong shock at rest behind (mass flux
``rho1 (|u0| + D)``, momentum ``p2 = rho1 |u0| (|u0| + D)``), which give
``rho2 = rho1 (gamma + 1)/(gamma - 1)`` and ``e2 = u0² / 2``. For gamma = 5/3 the
shocked density is 4, 16 and 64. A positive p0 keeps the exact pre-shock gas on its
isentrope (``p0 (rho/rho0)^gamma``); the shocked state is that of p0 = 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: The exponent n = k - 1 of the area x^n of each geometry.
GEOMETRY_EXPONENT = {"planar": 0, "cylindrical": 1, "spherical": 2}


def exponent(geometry: str) -> int:
    """n = k - 1 of ``geometry`` ("planar", "cylindrical" or "spherical")."""
    try:
        return GEOMETRY_EXPONENT[geometry]
    except KeyError:
        raise ValueError(f"unknown geometry {geometry!r} (planar, cylindrical or spherical)") \
            from None


@dataclass(frozen=True)
class NohSolution:
    """Noh's problem in one geometry: the constants and the profiles at a time t."""

    geometry: str = "spherical"
    gamma: float = 5.0 / 3.0
    rho0: float = 1.0
    u0: float = -1.0  # the inflow velocity (negative: towards the centre)
    p0: float = 0.0

    @property
    def n(self) -> int:
        return exponent(self.geometry)

    @property
    def shock_speed(self) -> float:
        """D = (gamma - 1) |u0| / 2."""
        return 0.5 * (self.gamma - 1.0) * abs(self.u0)

    @property
    def compression(self) -> float:
        """The strong-shock density ratio (gamma + 1) / (gamma - 1)."""
        return (self.gamma + 1.0) / (self.gamma - 1.0)

    @property
    def shocked_density(self) -> float:
        """rho0 ((gamma + 1)/(gamma - 1))^(n + 1)."""
        return self.rho0 * self.compression ** (self.n + 1)

    @property
    def shocked_pressure(self) -> float:
        """rho0 u0² (gamma + 1)/2 ((gamma + 1)/(gamma - 1))^n."""
        return self.rho0 * self.u0 ** 2 * 0.5 * (self.gamma + 1.0) * self.compression ** self.n

    @property
    def shocked_energy(self) -> float:
        """The specific internal energy behind the shock, u0² / 2."""
        return 0.5 * self.u0 ** 2

    def shock_radius(self, t: float) -> float:
        return self.shock_speed * t

    def preshock_density(self, r, t: float):
        """rho0 (1 + |u0| t / r)^n in front of the shock (r > 0)."""
        r = np.asarray(r, dtype=float)
        return self.rho0 * (1.0 + abs(self.u0) * t / r) ** self.n

    def profiles(self, r, t: float) -> dict:
        """rho, u, p and e at the radii ``r`` and the time ``t`` (arrays)."""
        r = np.asarray(r, dtype=float)
        inside = r < self.shock_radius(t)
        with np.errstate(divide="ignore"):
            outside_rho = self.preshock_density(np.where(inside, 1.0, r), t)
        rho = np.where(inside, self.shocked_density, outside_rho)
        u = np.where(inside, 0.0, self.u0)
        p = np.where(inside, self.shocked_pressure, self.p0 * (rho / self.rho0) ** self.gamma)
        e = p / ((self.gamma - 1.0) * rho)
        return dict(rho=rho, u=u, p=p, e=e)
