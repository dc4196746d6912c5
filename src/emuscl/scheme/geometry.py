"""Cylindrical and spherical symmetry: areas, step-averaged areas, the area-weighted cell
update and the geometric source terms of the GRP (docs/theory.md, "Cylindrical and
spherical symmetry").

The geometry code ``geometry`` (``emuscl.scheme.grid.GEOMETRY_*``) is the area exponent
n of A(x) = x^n: 0 planar, 1 cylindrical (per radian and metre of length), 2 spherical
(per steradian); x is the radius off planar. Every function here returns the planar
value unchanged for ``GEOMETRY_PLANAR``, and the planar kernels do not call the
geometric update at all, so planar runs stay bitwise those of the planar scheme.

The one hook for the stress state of a cell is :func:`hoop_pressure` (P_thetatheta over
the step); for fluids it is the radial pressure.
"""

from __future__ import annotations

import math

from numba import njit

from ..deviator import deviator_update, hoop_pressure as stress_hoop_pressure, hoop_strain
from ..jit import INLINE, JIT
from ..materials import PHASE, SHEAR_G, SOLID, YIELD_Y
from .grid import C_DM, C_TAU, C_TAU_TZ, C_V, GEOMETRY_CYLINDRICAL, GEOMETRY_PLANAR, N_XM, N_XP


@njit(**INLINE)
def area(geometry, x):
    """A(x) = x^n (1 planar)."""
    if geometry == GEOMETRY_PLANAR:
        return 1.0
    if geometry == GEOMETRY_CYLINDRICAL:
        return x
    return x * x


@njit(**INLINE)
def mean_area(geometry, x, x_new):
    """The step-averaged area of a node moving from x to x_new at constant speed,
    Abar = (x_new^(n+1) - x^(n+1)) / ((n+1)(x_new - x)), written without the division
    (A(x) when x_new = x): Abar (x_new - x) is exactly the volume it sweeps."""
    if geometry == GEOMETRY_PLANAR:
        return 1.0
    if geometry == GEOMETRY_CYLINDRICAL:
        return 0.5 * (x + x_new)
    return (x * x + x * x_new + x_new * x_new) / 3.0


@njit(**INLINE)
def local_mass(geometry, dm, x_left, x_right):
    """The cell's mass in the local planar mass coordinate, dm / max(A_left, A_right),
    the mass the step bound (5.10) and the slope bound (5.9) see (dm planar)."""
    if geometry == GEOMETRY_PLANAR:
        return dm
    return dm / max(area(geometry, x_left), area(geometry, x_right))


@njit(**INLINE)
def geometric_volume(geometry, V, dt, dm, x_left, x_right, u_left, u_right):
    """(V', Abar_L, Abar_R): the cell's volume after the step, V' = V + (dt/dm) (Abar_R
    <u>_R - Abar_L <u>_L), and the step-averaged node areas (:func:`mean_area`)."""
    a_left = mean_area(geometry, x_left, x_left + u_left * dt)
    a_right = mean_area(geometry, x_right, x_right + u_right * dt)
    return V + (dt / dm) * (a_right * u_right - a_left * u_left), a_left, a_right


@njit(**INLINE)
def cell_hoop_strain(dt, x_left, x_right, u_left, u_right):
    """d ln x of a cell over the step, its ends moving by dt <u> (5.7)
    (:func:`emuscl.deviator.hoop_strain`)."""
    return hoop_strain(x_left, x_right, x_left + u_left * dt, x_right + u_right * dt)


@njit(**JIT)
def step_deviator(params, row, cell_f, j, geometry, dt, x_left, x_right, u_left, u_right):
    """(tau, tau_tz) of solid cell j at the end of the step: Hooke's law with its volume
    strain (from :func:`geometric_volume`) and hoop strain, then the Mises return
    (:func:`emuscl.deviator.deviator_update`; docs/theory.md, "Solids in cylindrical and
    spherical symmetry")."""
    V = cell_f[C_V, j]
    V_new = geometric_volume(geometry, V, dt, cell_f[C_DM, j], x_left, x_right, u_left,
                             u_right)[0]
    return deviator_update(params[row, SHEAR_G], params[row, YIELD_Y], cell_f[C_TAU, j],
                           cell_f[C_TAU_TZ, j], math.log(V_new / V),
                           cell_hoop_strain(dt, x_left, x_right, u_left, u_right), geometry)


@njit(**INLINE)
def hoop_pressure(params, row, cell_f, j, geometry, dt, x_left, x_right, u_left, u_right,
                  p_left, p_right):
    """The cell's hoop pressure P_thetatheta over the step, given the time-averaged
    pressures <P> of its two nodes: their mean is the radial stress (second order on
    smooth data, and exactly P when both are P, so a uniform state at rest stays at
    rest). A fluid's hoop pressure is that radial pressure; a solid's is P_rr - (2 tau +
    tau_tz) with the shear the mean of its values at the start and the end of the step
    (:func:`step_deviator`, explicit: the deviator follows from the node motion alone)."""
    p_radial = 0.5 * (p_left + p_right)
    if int(params[row, PHASE]) != SOLID:
        return p_radial
    tau_new, tau_tz_new = step_deviator(params, row, cell_f, j, geometry, dt, x_left, x_right,
                                        u_left, u_right)
    return stress_hoop_pressure(p_radial, 0.5 * (cell_f[C_TAU, j] + tau_new),
                                0.5 * (cell_f[C_TAU_TZ, j] + tau_tz_new))


@njit(**INLINE)
def geometric_update(geometry, V, u, E, dt, dm, x_left, x_right, u_left, u_right, p_left,
                     p_right, p_hoop):
    """(V, u, E) after the area-weighted update of a cell off planar (replaces (5.1)):

        V' = V + (dt/dm) (Abar_R <u>_R - Abar_L <u>_L)
        u' = u - (dt/dm) (Abar_R (<P>_R - P_h) - Abar_L (<P>_L - P_h))
        E' = E - (dt/dm) (Abar_R <P>_R <u>_R - Abar_L <P>_L <u>_L)

    with Abar the step-averaged area of each node moving by dt <u> (5.7)
    (:func:`mean_area`) and P_h the cell's hoop pressure (:func:`hoop_pressure`).
    V' dm is the geometric volume between the new nodes, and the sum of dm E' is
    conserved between walls; the momentum form is that of docs/theory.md."""
    lam = dt / dm
    V_new, a_left, a_right = geometric_volume(geometry, V, dt, dm, x_left, x_right, u_left,
                                              u_right)
    u_new = u - lam * (a_right * (p_right - p_hoop) - a_left * (p_left - p_hoop))
    E_new = E - lam * (a_right * p_right * u_right - a_left * p_left * u_left)
    return V_new, u_new, E_new


@njit(**INLINE)
def cell_ends(node_f, j):
    """(x_left, x_right) of cell j: the right slab end of node j, the left one of j+1."""
    return node_f[N_XP, j], node_f[N_XM, j + 1]


@njit(**INLINE)
def side_shear(params, row, cell_f, j):
    """(G, P_rr - P_tt) of cell j for the geometric sources of its node problems: the
    shear modulus and the radial-hoop stress difference 2 tau + tau_tz of a solid
    (docs/theory.md, "Solids in cylindrical and spherical symmetry"); (0, 0) for a fluid."""
    if int(params[row, PHASE]) != SOLID:
        return 0.0, 0.0
    return params[row, SHEAR_G], 2.0 * cell_f[C_TAU, j] + cell_f[C_TAU_TZ, j]


@njit(**INLINE)
def pressure_source(geometry, c_star, v_star, u_star, x, shear_g):
    """S = -(rho c^2 - 2G) n u/x at a star state (C* = rho c the Lagrangian sound speed,
    so rho c^2 = C*^2 V*): the geometric source of the radial-stress equation
    DP/Dt = -rho c^2 du/dx - (rho c^2 - 2G) n u/x. A fluid (G = 0): DP/Dt = -rho c^2
    (du/dx + n u/x). An elastic solid: P_rr = w + 4/3 tau with dw = -K d ln V and dtau
    = -G (d ln V - (3n/2) d ln x) gives the hoop coefficient K - 2G/3 = rho c^2 - 2G
    (rho c^2 = K + 4G/3). 0 at the centre x = 0 (where u = 0), planar, and at a gas's
    free border, where C* = 0 and V* = inf (rho c^2 = gamma p = 0 there; the product
    would be nan)."""
    if geometry == GEOMETRY_PLANAR or not x > 0.0 or not c_star > 0.0:
        return 0.0
    return -(c_star * c_star * v_star - 2.0 * shear_g) * geometry * u_star / x


@njit(**INLINE)
def hoop_acceleration(geometry, v_star, hoop_shear, x):
    """a = -V n (P_rr - P_tt)/x: the hoop-stress source of the velocity equation
    rho du/dt = -dP_rr/dx - n (P_rr - P_tt)/x (0 for a fluid, planar, at the centre)."""
    if geometry == GEOMETRY_PLANAR or not x > 0.0 or hoop_shear == 0.0:
        return 0.0
    return -v_star * geometry * hoop_shear / x


@njit(**INLINE)
def node_sources(geometry, x, c_left, v_left, u_left, g_left, h_left, c_right, v_right,
                 u_right, g_right, h_right):
    """(du/dt, dP/dt) to add to a closed node's planar GRP derivatives. Each side's
    characteristic relation carries the pressure source S (:func:`pressure_source`,
    shear modulus ``g_*``) and the hoop acceleration a (:func:`hoop_acceleration`,
    radial-hoop difference ``h_*``): P_t + Z_L u_t = planar_L + S_L + Z_L a_L,
    P_t - Z_R u_t = planar_R + S_R - Z_R a_R (Z = C* of each side). With s_L = S_L +
    Z_L a_L and s_R = S_R - Z_R a_R: u_t += (s_L - s_R)/(Z_L + Z_R),
    P_t += (Z_R s_L + Z_L s_R)/(Z_L + Z_R)."""
    s_left = (pressure_source(geometry, c_left, v_left, u_left, x, g_left)
              + c_left * hoop_acceleration(geometry, v_left, h_left, x))
    s_right = (pressure_source(geometry, c_right, v_right, u_right, x, g_right)
               - c_right * hoop_acceleration(geometry, v_right, h_right, x))
    z = c_left + c_right
    if not z > 0.0:
        return 0.0, 0.0
    return (s_left - s_right) / z, (c_right * s_left + c_left * s_right) / z


@njit(**INLINE)
def border_velocity_source(geometry, x, c_star, v_star, u_star, sign, shear_g, hoop_shear):
    """du/dt to add at a border whose pressure is held (a vacuum's border, a pressure
    boundary): the side's relation P_t - sign Z u_t = planar + S - sign Z a with P_t
    fixed gives u_t += -sign S/Z + a (``sign`` +1: the material lies right of the node;
    S of :func:`pressure_source`, a of :func:`hoop_acceleration`)."""
    if geometry == GEOMETRY_PLANAR or not x > 0.0 or not c_star > 0.0:
        return 0.0
    return (-sign * pressure_source(geometry, c_star, v_star, u_star, x, shear_g) / c_star
            + hoop_acceleration(geometry, v_star, hoop_shear, x))


@njit(**INLINE)
def border_pressure_source(geometry, x, c_star, v_star, u_star, sign, shear_g, hoop_shear):
    """dP/dt to add at a border whose velocity is prescribed: the side's relation
    P_t - sign Z u_t = planar + S - sign Z a with u_t fixed gives P_t += S - sign Z a."""
    return (pressure_source(geometry, c_star, v_star, u_star, x, shear_g)
            - sign * c_star * hoop_acceleration(geometry, v_star, hoop_shear, x))
