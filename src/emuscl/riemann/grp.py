"""Time derivatives of the generalized Riemann problem at a node (Section 4, (4.4)-(4.7)).

With linear data on each side (slopes ``(du/dr)_s``, ``(dP/dr)_s`` in the mass
coordinate) the star values evolve as ``u*(t) = u* + t (du/dt)*``,
``P*(t) = P* + t (dP/dt)*``. Each side contributes one linear relation (4.4a)

    right side:  a_11 (du/dt)* - a_12 (dP/dt)* =  b_1 (du/dr)_r - b_2 (dP/dr)_r
    left side:   a_21 (du/dt)* + a_22 (dP/dt)* = -b_1 (du/dr)_l - b_2 (dP/dr)_l

with the paper's rarefaction coefficients ``a = 1, a_2 = 1/C*, b_1 = C_s, b_2 = 1``
(4.4b-e, first rows), which follow from differentiating the Riemann invariant through
the fan (4.2)-(4.3). For shock sides the printed coefficients (4.4b-n) could not all be
reconciled with a derivation here (several terms are dimensionally inconsistent as
typeset, e.g. a_11 of (4.4f) and b_1 of (4.4m)), so emuscl uses the acoustic relation
through the shock, ``a = 1, a_2 = 1/C*, b_1 = C*, b_2 = 1`` with ``C*`` the star
sound speed: the characteristic relation (du/dt)* -+ (1/C*)(dP/dt)* of the linearised
system. Both forms agree to O(jump) and the smooth-flow order test of the scheme
confirms second order. The determinant a_11 a_22 + a_12 a_21 > 0 always (4.5).

A side next to a vacuum has (dP/dt)* = 0 (4.6) and its own (du/dt)* from (4.7).
"""

from __future__ import annotations

from numba import njit

from ..jit import INLINE, JIT
from .wavecurves import ELASTIC_PLASTIC_RAREFACTION, ELASTIC_RAREFACTION, NO_WAVE, RAREFACTION


@njit(**INLINE)
def side_coefficients(kind, c_side, c_star):
    """(a_1, a_2, b_1, b_2) of one side of (4.4a) for a wave of pattern ``kind``."""
    if c_star <= 0.0:
        c_star = c_side
    if kind == RAREFACTION or kind == ELASTIC_RAREFACTION or kind == ELASTIC_PLASTIC_RAREFACTION:
        return 1.0, 1.0 / c_star, c_side, 1.0
    if kind == NO_WAVE:
        return 1.0, 1.0 / c_side, c_side, 1.0
    return 1.0, 1.0 / c_star, c_star, 1.0


@njit(**INLINE)
def node_time_derivatives(kind_l, c_l, c_star_l, du_dr_l, dp_dr_l,
                          kind_r, c_r, c_star_r, du_dr_r, dp_dr_r):
    """((du/dt)*, (dP/dt)*) at a node without vacuum: the 2x2 system (4.4a)."""
    a11, a12, b1r, b2r = side_coefficients(kind_r, c_r, c_star_r)
    a21, a22, b1l, b2l = side_coefficients(kind_l, c_l, c_star_l)
    rhs_right = b1r * du_dr_r - b2r * dp_dr_r
    rhs_left = -b1l * du_dr_l - b2l * dp_dr_l
    det = a11 * a22 + a12 * a21
    du_dt = (a22 * rhs_right + a12 * rhs_left) / det
    dp_dt = (a11 * rhs_left - a21 * rhs_right) / det
    return du_dt, dp_dt


@njit(**INLINE)
def border_velocity_derivative(kind, c_side, c_star, du_dr, dp_dr, sign):
    """(du/dt)* of a border next to a vacuum (4.6), (4.7); ``sign`` +1 if the material
    lies right of the node, -1 if left."""
    a1, a2, b1, b2 = side_coefficients(kind, c_side, c_star)
    return (sign * b1 * du_dr - b2 * dp_dr) / a1


@njit(**JIT)
def border_pressure_derivative(kind, c_side, c_star, du_dr, dp_dr, sign, du_dt):
    """(dP/dt)* of a border whose velocity derivative is prescribed (wall, piston)."""
    a1, a2, b1, b2 = side_coefficients(kind, c_side, c_star)
    # right side: a1 u_t - a2 P_t = b1 u_r - b2 P_r ; left side: a1 u_t + a2 P_t = -b1 u_r - b2 P_r
    return sign * (a1 * du_dt - sign * b1 * du_dr + b2 * dp_dr) / a2


@njit(**JIT)
def border_velocity_given_pressure(kind, c_side, c_star, du_dr, dp_dr, sign, dp_dt):
    """(du/dt)* of a border whose pressure derivative is prescribed (pressure boundary)."""
    a1, a2, b1, b2 = side_coefficients(kind, c_side, c_star)
    return (sign * b1 * du_dr - b2 * dp_dr + sign * a2 * dp_dt) / a1
