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

from numba import njit

from ..jit import INLINE
from .grid import GEOMETRY_CYLINDRICAL, GEOMETRY_PLANAR, N_XM, N_XP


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
def hoop_pressure(params, row, cell_f, j, p_left, p_right):
    """Cell j's hoop pressure P_thetatheta over the step, from its state (``cell_f``, the
    step's start; material row ``row``) and the time-averaged pressures <P> of its two
    nodes. For a fluid it is its radial pressure: the mean of the two node values
    (second order on smooth data, and exactly P when both are P, so a uniform state at
    rest stays at rest; docs/theory.md measures the alternatives)."""
    return 0.5 * (p_left + p_right)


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
    a_left = mean_area(geometry, x_left, x_left + u_left * dt)
    a_right = mean_area(geometry, x_right, x_right + u_right * dt)
    V_new = V + lam * (a_right * u_right - a_left * u_left)
    u_new = u - lam * (a_right * (p_right - p_hoop) - a_left * (p_left - p_hoop))
    E_new = E - lam * (a_right * p_right * u_right - a_left * p_left * u_left)
    return V_new, u_new, E_new


@njit(**INLINE)
def cell_ends(node_f, j):
    """(x_left, x_right) of cell j: the right slab end of node j, the left one of j+1."""
    return node_f[N_XP, j], node_f[N_XM, j + 1]


@njit(**INLINE)
def pressure_source(geometry, c_star, v_star, u_star, x):
    """S = -rho c^2 n u/x at a star state (C* = rho c the Lagrangian sound speed, so
    rho c^2 = C*^2 V*): the geometric source of the pressure equation
    DP/Dt = -rho c^2 (du/dx + n u/x); 0 at the centre x = 0 (where u = 0), planar, and
    at a gas's free border (C* = 0, V* = inf: rho c^2 = gamma p = 0 there)."""
    if geometry == GEOMETRY_PLANAR or not x > 0.0 or not c_star > 0.0:
        return 0.0
    return -c_star * c_star * v_star * geometry * u_star / x


@njit(**INLINE)
def node_sources(geometry, x, c_left, v_left, u_left, c_right, v_right, u_right):
    """(du/dt, dP/dt) to add to a closed node's planar GRP derivatives: the acoustic
    relations P_t + Z_L u_t = planar_L + S_L, P_t - Z_R u_t = planar_R + S_R (Z = C* of
    each side) give u_t += (S_L - S_R)/(Z_L + Z_R), P_t += (Z_R S_L + Z_L S_R)/(Z_L + Z_R)."""
    s_left = pressure_source(geometry, c_left, v_left, u_left, x)
    s_right = pressure_source(geometry, c_right, v_right, u_right, x)
    z = c_left + c_right
    if not z > 0.0:
        return 0.0, 0.0
    return (s_left - s_right) / z, (c_right * s_left + c_left * s_right) / z


@njit(**INLINE)
def border_velocity_source(geometry, x, c_star, v_star, u_star, sign):
    """du/dt to add at a border whose pressure is held (a vacuum's border, a pressure
    boundary): the side's relation P_t - sign Z u_t = planar + S with P_t fixed gives
    u_t += -sign S/Z = sign C* V* n u*/x (``sign`` +1: the material lies right of the
    node). 0 at a gas's free border, where C* = 0 and V* = inf: its Eulerian sound speed
    C* V* is 0 there (the product would be nan)."""
    if geometry == GEOMETRY_PLANAR or not x > 0.0 or not c_star > 0.0:
        return 0.0
    return sign * c_star * v_star * geometry * u_star / x
