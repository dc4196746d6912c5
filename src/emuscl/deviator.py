"""The stress deviator of a solid off the planar case: radial and hoop components
(docs/theory.md, "Solids in cylindrical and spherical symmetry"; issue 19).

``n`` is the exponent of the area ``A = x^n``: 0 planar, 1 cylindrical (plane strain),
2 spherical. A solid carries the paper's radial shear ``tau = -(3/4) s_rr`` (so that
``P_rr = w + 4/3 tau``, (2.3a)) in every geometry and, in a cylinder only, the shear of
the hoop-axial plane ``tau_tz = (s_tt - s_zz)/2``. Hooke's law over a step with the
cell's volume strain ``d ln V`` and hoop strain ``d ln x``:

    dtau    = -G (d ln V - (3n/2) d ln x),      dtau_tz = G d ln x   (n = 1 only),

then the Huber-Mises radial return onto ``sqrt(4 tau^2 + 3 tau_tz^2) <= Y``. In planar
geometry this is the paper's (5.4) bit for bit (:func:`emuscl.eos.solid_update`); in
spherical symmetry ``tau_tz`` is identically zero and the return is the planar clip.
"""

from __future__ import annotations

import math

from numba import njit

from .eos import murnaghan_w
from .jit import JIT
from .materials import SHEAR_G, YIELD_Y
from .mie_gruneisen import hydrostatic_pressure, is_mie_gruneisen

#: Area exponents n of A = x^n.
PLANAR_N, CYLINDRICAL_N, SPHERICAL_N = 0, 1, 2


@njit(**JIT)
def mean_radius(x_left, x_right):
    """The cell's mean radius for its hoop strain: the arithmetic mean, homogeneous of
    degree one (exact under a uniform dilation) and defined at the centre (x_left = 0)."""
    return 0.5 * (x_left + x_right)


@njit(**JIT)
def hoop_strain(x_left_old, x_right_old, x_left_new, x_right_new):
    """d ln x = ln(xbar_new/xbar_old): the cell's hoop strain increment over a step."""
    return math.log(mean_radius(x_left_new, x_right_new)
                    / mean_radius(x_left_old, x_right_old))


@njit(**JIT)
def mises_return(tau, tau_tz, Y):
    """Radial return onto the Huber-Mises surface sqrt(3 J2) = sqrt(4 tau^2 + 3 tau_tz^2)
    <= Y. With tau_tz = 0 (uniaxial strain, every spherical state) it is the clip of tau
    to [-Y/2, Y/2] of (2.3c)/(5.4b-d), evaluated as the paper's update does."""
    if tau_tz == 0.0:
        half_y = 0.5 * Y
        return min(max(tau, -half_y), half_y), 0.0
    f = math.sqrt(4.0 * tau * tau + 3.0 * tau_tz * tau_tz)
    if f <= Y:
        return tau, tau_tz
    scale = Y / f
    return tau * scale, tau_tz * scale


@njit(**JIT)
def deviator_update(G, Y, tau_old, tau_tz_old, dlnV, dlnx, n):
    """(tau, tau_tz) after a step of volume strain ``dlnV`` and hoop strain ``dlnx`` in
    geometry ``n``: Hooke's law dtau = -G (dlnV - (3n/2) dlnx), dtau_tz = G dlnx (n = 1
    only, plane strain), then :func:`mises_return`. n = 0 is (5.4a) with the clip."""
    if n == PLANAR_N:
        tau = tau_old - G * dlnV
        return mises_return(tau, 0.0, Y)
    if n == SPHERICAL_N:
        tau = tau_old - G * (dlnV - 3.0 * dlnx)
        return mises_return(tau, 0.0, Y)
    tau = tau_old - G * (dlnV - 1.5 * dlnx)
    tau_tz = tau_tz_old + G * dlnx
    return mises_return(tau, tau_tz, Y)


@njit(**JIT)
def hoop_pressure(P, tau, tau_tz):
    """The hoop stress P_tt (compression positive) of a cell with radial stress P = P_rr,
    radial shear tau and hoop-axial shear tau_tz: P_tt = P_rr - 2 tau - tau_tz, i.e.
    w - 2/3 tau - tau_tz. For a gas or water (tau = tau_tz = 0) it is P."""
    return P - 2.0 * tau - tau_tz


@njit(**JIT)
def solid_stress_update(params, row, V_old, tau_old, tau_tz_old, V_new, u_new, E_new, dlnx, n):
    """(P_rr, tau, tau_tz) of a solid cell after a step: :func:`deviator_update`, then
    P_rr = w(V) + 4/3 tau (the paper's solid, (5.4)) or p(V, e) + 4/3 tau with e = E -
    u^2/2 (Mie-Grueneisen: e holds the work of the radial and hoop stresses,
    docs/theory.md)."""
    G = params[row, SHEAR_G]
    Y = params[row, YIELD_Y]
    tau, tau_tz = deviator_update(G, Y, tau_old, tau_tz_old, math.log(V_new / V_old), dlnx, n)
    if is_mie_gruneisen(params, row):
        e = E_new - 0.5 * u_new * u_new
        return hydrostatic_pressure(params, row, V_new, e) + (4.0 / 3.0) * tau, tau, tau_tz
    return murnaghan_w(params, row, V_new) + (4.0 / 3.0) * tau, tau, tau_tz
