"""Time derivatives of the generalized Riemann problem at a node (Section 4, (4.4)-(4.7)).

With linear data on each side (slopes ``(du/dr)_s``, ``(dP/dr)_s`` in the mass
coordinate) the star values evolve as ``u*(t) = u* + t (du/dt)*``,
``P*(t) = P* + t (dP/dt)*``. Each side contributes one linear relation (4.4a), its
*row* ``(a_1, a_2, b_1, b_2)``:

    right side:  a_1 (du/dt)* - a_2 (dP/dt)* =  b_1 (du/dr)_r - b_2 (dP/dr)_r
    left side:   a_1 (du/dt)* + a_2 (dP/dt)* = -b_1 (du/dr)_l - b_2 (dP/dr)_l

:func:`side_row` builds the row from the side summary of the Riemann solution; all W
and C are Lagrangian speeds (kg m^-2 s^-1) and P/V has the units of C^2. Each row is
the time derivative of the side's wave relation u* - u_s = +-f(P*; V_s, P_s) along a
path r = r_0 + sigma t, with (2.1) giving, behind the wave, du* = u_t - sigma P_t/C*^2,
dP* = P_t - sigma u_t and, ahead of it (smooth data on the side's isentrope, V_r =
-P_r/C_s^2), du_s = -P_r + sigma u_r, dP_s = -C_s^2 u_r + sigma P_r. In general form

    a_1 = 1 + sigma f'(P*),  a_2 = sigma/C*^2 + f'(P*),
    b_1 = sigma - C_s^2 g_s, b_2 = 1 - sigma g_s,

with g_s the derivative of f with respect to the ahead state along its isentrope. The
paper's rows are (water and gas rows printed times W; dividing a row by a constant
leaves (4.4a)'s solution unchanged, so they are stored divided by W):

- solid rarefaction (4.4b-e, first rows): sigma = 0, so (1, 1/C*, C_s, 1);
- single shock of solid (4.4b-e, second and fourth rows) and water (4.4f-i, second
  rows), sigma = W the shock speed: (W^2/(2C*^2) + 3/2, 3W/(2C*^2) + 1/(2W),
  3W/2 + C_s^2/(2W), W^2/(2C_s^2) + 3/2);
- solid elastic precursor + plastic shock (4.4b-e, third rows): the a-half of the
  plastic shock (W_p) with the b-half of the precursor (W_e), the intermediate
  state eliminated as in the paper. **Choice:** a side on its compression yield line
  (P_2 = P_s, the pattern reported as a precursor of zero strength at the elastic
  speed) has no precursor: its row is the single plastic shock's (W_p, with the
  compression branch's C_s). The paper's cases assume P_s < P_2; taking its third
  rows there would weigh the slopes with the elastic impedance across a plastic wave;
- gas shock (4.4k-n, second rows): the ideal-gas Hugoniot with x = (V* - V_s)/V_s;
  like every row it takes the data ahead as isentropic (an entropy slope of a gas
  cell's V is not seen by (4.4)). **Departure:** implemented (:func:`gas_shock_row`)
  and checked against the jump conditions, but the scheme uses the characteristic
  relation at C* for gas shocks, (1, 1/C*, C*, 1): the paper's row multiplies the
  pressure slope by b_2 ~ W^2/(2 C_s^2), which at the nodes inside a captured strong
  shock turns the smeared profile's slopes into spurious rates (Toro's tests 3 and 4:
  order-2 L1(rho) 2.7 to 4 times the acoustic row's, worse than first order);
- water and gas rarefactions (4.4f-o, first rows): sigma = W_r, the chord speed
  (P* - P_s)/(u-jump) of the fan, which is (4.4j) for water and (4.4o) for a gas; the
  printed gas b-row equals W_r (W_r + C_s), W_r (W_r/C_s + 1), the water one.
  **Correction:** the printed a_12 = W_r^2/C_s^2 + W_r/C* of (4.4g) and (4.4l) is
  taken as W_r^2/C*^2 + W_r/C* (the general form; the printed one does not make the
  left-hand side the characteristic combination (du/dt)* -+ (dP/dt)*/C* that the
  exact fan requires, and differs from it by a factor C*^2/C_s^2 in its first term).
  The row is stored scaled by C*/(C* + W_r): (1, 1/C*, rho C_s, rho) with
  rho = C*(C_s + W_r)/(C_s(C* + W_r)), which stays finite at a gas-vacuum border
  (C* = 0, rho = 0: (du/dt)* = 0 (4.7), as in the paper's limit a_11 -> infinity).

The acoustic row (1, 1/C_s, C_s, 1), the characteristic relation, is used where the
paper gives no row, a side without a wave, and (with C*) for gas shocks (above). A C* that is not positive (a gas border
at P* = 0) is replaced by C_s in a_2, which multiplies a (dP/dt)* of zero there (4.6).
docs/theory.md (section 5.1) lists these choices with their measured effect.

The determinant a_11 a_22 + a_12 a_21 > 0 always (4.5). A side next to a vacuum has
(dP/dt)* = 0 (4.6) and its own (du/dt)* from (4.7).
"""

from __future__ import annotations

import math

from numba import njit

from ..jit import INLINE, JIT
from ..materials import GAS
from .mg_curves import mg_shock_row
from .wavecurves import (
    ELASTIC_PLASTIC_RAREFACTION,
    ELASTIC_PLASTIC_SHOCKS,
    ELASTIC_RAREFACTION,
    MG_SIDE,
    NO_WAVE,
    RAREFACTION,
    S_A,
    S_BETA,
    S_C,
    S_D2,
    S_P,
    S_PHASE,
    S_V,
    ZERO_PRECURSOR,
)


@njit(**INLINE)
def acoustic_row(c_side):
    """The row of a side without a wave: the characteristic relation, (1, 1/C, C, 1)."""
    return 1.0, 1.0 / c_side, c_side, 1.0


@njit(**INLINE)
def solid_rarefaction_row(c_side, c_star):
    """(4.4b-e), P* <= P_s: (1, 1/C*, C_s, 1)."""
    return 1.0, 1.0 / c_star, c_side, 1.0


@njit(**INLINE)
def shock_row(c_side, c_star, w_star, w_ahead):
    """A shock row of (4.4b-i): its a-half differentiated along a shock of speed
    ``w_star`` behind which the star state lies, its b-half along a shock of speed
    ``w_ahead`` that the side's state enters. One shock (solid (4.4b-e) second and
    fourth rows, water (4.4f-i) second rows divided by W_w): both are W; the solid's
    precursor and plastic shock (third rows): W_p and W_e."""
    a1 = 0.5 * w_star * w_star / (c_star * c_star) + 1.5
    a2 = 1.5 * w_star / (c_star * c_star) + 0.5 / w_star
    b1 = 1.5 * w_ahead + 0.5 * c_side * c_side / w_ahead
    b2 = 0.5 * w_ahead * w_ahead / (c_side * c_side) + 1.5
    return a1, a2, b1, b2


@njit(**INLINE)
def gas_shock_row(c_side, c_star, w, x, gamma):
    """(4.4k-n), P* > P_s, divided by W_g, with x = (V* - V_s)/V_s (negative).

    Exact for a gas shock with linear isentropic data (tests/test_grp.py), but not used
    by :func:`side_row`: its b-coefficients grow as (W/C_s)^2, and at the nodes inside a
    captured strong shock, where the local problem is a strong shock between cells of
    the smeared profile, they turn the profile's slopes into large spurious star-state
    rates (docs/theory.md, Section 5.1)."""
    k_star = 1.0 + 0.25 * (gamma + 1.0) * x
    c2 = c_side * c_side
    a1 = 1.0 + k_star
    a2 = w / (c_star * c_star) + k_star / w
    b1 = w - 0.5 * x * w + c2 / w - 0.25 * (gamma - 1.0) * x * c2 / w
    b2 = 2.0 - 0.25 * (gamma - 1.0) * x - 0.5 * x * w * w / c2
    return a1, a2, b1, b2


@njit(**INLINE)
def fluid_rarefaction_row(c_side, c_star, w_chord):
    """(4.4f-i), (4.4k-n), P* <= P_s, with the chord speed ``w_chord`` ((4.4j), (4.4o))
    and a_12 as derived (module docstring), scaled by C*/(C* + W_r)."""
    ratio = c_star * (c_side + w_chord) / (c_side * (c_star + w_chord))
    a2 = 1.0 / c_star if c_star > 0.0 else 1.0 / c_side
    return 1.0, a2, ratio * c_side, ratio


@njit(**INLINE)
def chord_rarefaction_row(c_side, p_side, P_star, c_star, f):
    """The row of a water or gas rarefaction (:func:`fluid_rarefaction_row`) with the
    chord speed (P* - P_s)/f of its fan, (4.4j), (4.4o) (C_s where that is not a
    positive number)."""
    w_chord = (P_star - p_side) / f
    if not (w_chord > 0.0 and math.isfinite(w_chord)):
        w_chord = c_side
    return fluid_rarefaction_row(c_side, c_star, w_chord)


@njit(**INLINE)
def gas_side_row(c_side, p_side, kind, P_star, c_star, f):
    """:func:`side_row` of an ideal-gas side (sound speed ``c_side``, pressure
    ``p_side``): the acoustic row without a wave, the chord row of a rarefaction, the
    characteristic relation at C* for a shock."""
    if kind == NO_WAVE:
        return acoustic_row(c_side)
    if kind == RAREFACTION:
        return chord_rarefaction_row(c_side, p_side, P_star, c_star, f)
    return acoustic_row(c_star)


@njit(**INLINE)
def side_row(side, kind, P_star, v_star, c_star, w_lead, w_trail, f):
    """The row (a_1, a_2, b_1, b_2) of (4.4a) for one side.

    ``side`` is the side summary (:func:`emuscl.riemann.wavecurves.side_state`), ``kind``
    the wave pattern and (V*, C*, speed_a, speed_b) what
    :func:`~emuscl.riemann.wavecurves.side_waves` returns at ``P_star``, and ``f`` the
    wave curve f(P*) (its u-jump). Inlined: a call would copy the side's tuple, which
    costs more than the row (an MGR shock's row, :func:`mg_shock_row`, stays a call)."""
    c_side = side[S_C]
    if kind == NO_WAVE:
        return acoustic_row(c_side)
    if kind == ELASTIC_RAREFACTION or kind == ELASTIC_PLASTIC_RAREFACTION:
        # C_s: the fan's head speed (w_lead)
        return solid_rarefaction_row(w_lead, c_star if c_star > 0.0 else w_lead)
    if kind == RAREFACTION:
        return chord_rarefaction_row(c_side, side[S_P], P_star, c_star, f)
    if side[S_PHASE] == MG_SIDE:
        return mg_shock_row(side, kind, P_star, v_star, c_star, w_lead, w_trail)
    if kind == ELASTIC_PLASTIC_SHOCKS:
        if side[S_D2] <= ZERO_PRECURSOR:
            # P_2 = P_s: no precursor, one plastic shock from s (the compression branch's
            # sound speed at s ahead of it)
            c_plastic = math.sqrt(side[S_A] * math.exp((side[S_BETA] + 1.0) * side[S_D2])
                                  / side[S_V])
            return shock_row(c_plastic, c_star, w_trail, w_trail)
        return shock_row(c_side, c_star, w_trail, w_lead)
    if side[S_PHASE] == GAS:
        # the characteristic relation at C*, not the paper's gas shock row
        # (:func:`gas_shock_row`): see the module docstring
        return acoustic_row(c_star)
    return shock_row(c_side, c_star, w_lead, w_lead)


@njit(**INLINE)
def node_time_derivatives(row_l, du_dr_l, dp_dr_l, row_r, du_dr_r, dp_dr_r):
    """((du/dt)*, (dP/dt)*) at a node without vacuum: the 2x2 system (4.4a) of the
    rows of the left and right sides (:func:`side_row`)."""
    a11, a12, b1r, b2r = row_r
    a21, a22, b1l, b2l = row_l
    rhs_right = b1r * du_dr_r - b2r * dp_dr_r
    rhs_left = -b1l * du_dr_l - b2l * dp_dr_l
    det = a11 * a22 + a12 * a21
    du_dt = (a22 * rhs_right + a12 * rhs_left) / det
    dp_dt = (a11 * rhs_left - a21 * rhs_right) / det
    return du_dt, dp_dt


@njit(**INLINE)
def border_velocity_derivative(row, du_dr, dp_dr, sign):
    """(du/dt)* of a border next to a vacuum (4.6), (4.7); ``sign`` +1 if the material
    lies right of the node, -1 if left."""
    a1, a2, b1, b2 = row
    return (sign * b1 * du_dr - b2 * dp_dr) / a1


@njit(**JIT)
def border_pressure_derivative(row, du_dr, dp_dr, sign, du_dt):
    """(dP/dt)* of a border whose velocity derivative is prescribed (wall, piston)."""
    a1, a2, b1, b2 = row
    # right side: a1 u_t - a2 P_t = b1 u_r - b2 P_r ; left side: a1 u_t + a2 P_t = -b1 u_r - b2 P_r
    return sign * (a1 * du_dt - sign * b1 * du_dr + b2 * dp_dr) / a2


@njit(**JIT)
def border_velocity_given_pressure(row, du_dr, dp_dr, sign, dp_dt):
    """(du/dt)* of a border whose pressure derivative is prescribed (pressure boundary)."""
    a1, a2, b1, b2 = row
    return (sign * b1 * du_dr - b2 * dp_dr + sign * a2 * dp_dt) / a1
