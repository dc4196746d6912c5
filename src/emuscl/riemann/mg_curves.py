"""Wave curves of a Mie-Grueneisen (MGR) solid side, in the structure of Section 3.

The side is the paper's hydro-elasto-plastic solid with the hydrostatic pressure
``p = f(V) + g(V) e`` of :mod:`emuscl.mie_gruneisen` in place of the Murnaghan curve: the
longitudinal stress is ``P = p + 4/3 tau`` with ``tau = tau_s - G ln(V/V_s)`` clipped to
``|tau| <= Y/2`` (2.3), so the yield points 1 (tension, ``tau = -Y/2``) and 2
(compression, ``tau = Y/2``, the Hugoniot elastic limit) lie at the volumes
``V_1 = V_s e^{-delta_1}``, ``V_2 = V_s e^{-delta_2}`` of (2.5b,c) whatever the path.

Shocks (3.10b, P > P_s). The Rankine-Hugoniot energy condition with the total stress,
``e - e_c = (P + P_c)(V_c - V)/2`` from a centre state c, is linear in e at fixed V, so
the Hugoniot is closed form in V (:func:`hugoniot_pressure`):

    P_H(V) = (f + g (e_c + P_c x/2) + q) / (1 - g x/2),   x = V_c - V,  q = 4/3 tau(V)

and it is inverted in V by a safeguarded Newton iteration (:func:`hugoniot_volume`). As
for the paper's solid: an elastic shock from s up to P_2; above it an elastic precursor
to 2 and a plastic shock from 2 (centre 2, q = 2Y/3), unless the plastic shock would
outrun the precursor (``W_p > W_e(P_2)``, P > P_3), then one elasto-plastic shock from s
(centre s, q = 2Y/3: tau is at its yield value behind it). The u-jump of a shock is
``sqrt((P - P_c)(V_c - V))``, its slope ``(1/W + W/S_H^2)/2`` with ``S_H^2 = -dP_H/dV``.

Rarefactions (P < P_s) follow the isentrope ``de/dV = -P(V, e)``, integrated in closed
form and by a fixed Gauss-Legendre quadrature in :mod:`emuscl.riemann.mg_isentrope`.

The side summary (:func:`mg_side`) fills the slots of
:mod:`emuscl.riemann.wavecurves`: ``S_A`` holds nothing, ``S_D1``/``S_D2`` the deltas of
the yield points, ``S_P1``, ``S_E1``, ``S_F1`` point 1 (P, e and the u-jump of the
elastic fan to it), ``S_P2``/``S_W2`` point 2 and the precursor speed, and the
``S_RHO0``... slots the material constants.
"""

from __future__ import annotations

import math

from numba import njit

from ..jit import INLINE, JIT
from ..materials import SHEAR_G, YIELD_Y
from ..mie_gruneisen import cold_and_gruneisen_of, mg_constants, state_energy
from .mg_isentrope import cold, isentrope, isentropic_c2
from .sides import (
    ELASTIC_PLASTIC_RAREFACTION,
    ELASTIC_PLASTIC_SHOCKS,
    ELASTIC_RAREFACTION,
    ELASTIC_SHOCK,
    ELASTOPLASTIC_SHOCK,
    MG_SIDE,
    NO_CURVE_SLOTS,
    NO_WAVE,
    RAREFACTION,
    S_C,
    S_D1,
    S_D2,
    S_E,
    S_E1,
    S_F1,
    S_G,
    S_P,
    S_P1,
    S_P2,
    S_P3,
    S_RHO0,
    S_S1,
    S_TAU,
    S_V,
    S_W2,
    S_Y,
    SHOCK,
    ZERO_PRECURSOR,
)


MAX_NEWTON = 60
# A step of V (relative) after which the iterate errs by O(step^2) ~ 1e-8: the next
# evaluation is the last, with the u-jump, corrected to the root to first order (C dV;
# the error left is O(1e-16)).
CLOSE_STEP = 1e-4
# A shock whose volume jump (relative) is below this takes its speed from the slopes at
# its ends: the chord's V_c - V would carry the rounding of V (1e-16 V) in full.
WEAK_SHOCK = 1e-7
# The bracket (relative) on which a release that finds no volume with the target pressure
# before C^2 falls to 0 settles on the spinodal.
SPINODAL_WIDTH = 1e-12


@njit(**INLINE)
def _curved_step(P_v, c2, curvature, P):
    """The step d > 0 from a point (P_v, slope -c2) to P on P(V) modelled as
    P_v - c2 d + curvature d^2/2 (convex: curvature >= 0), Newton's step without one."""
    drop = P_v - P
    disc = c2 * c2 - 2.0 * curvature * drop
    if curvature > 0.0 and disc > 0.0:
        return 2.0 * drop / (c2 + math.sqrt(disc))
    return drop / c2


#: The plastic isentrope from point 1 at the reference volume (mu = 0), not yet known:
#: (e, P, C_h^2, int C dV from 1) there (:func:`_release`).
NO_REF = (math.nan, math.nan, math.nan, math.nan)


@njit(**JIT)
def mg_reference(side):
    """The side's plastic isentrope from point 1 at the reference volume (mu = 0), as
    ``ref`` of :func:`_release`: its full evaluation there, or :data:`NO_REF` when point 1
    is not compressed."""
    v1, e1, c2_1 = point1(side)
    v_ref = 1.0 / side[S_RHO0]
    if not v1 < v_ref:
        return NO_REF
    tau_p = side[S_TAU] if _is_hydrodynamic(side) else -0.5 * side[S_Y]
    return isentrope(side, v1, e1, tau_p, v_ref, False, True)


@njit(**INLINE)
def _release_isentrope(side, V_a, e_a, tau_a, V, elastic, with_integral, crossing, ref):
    """:func:`isentrope` from V_a to V, and ``ref``. With ``crossing`` (a plastic release
    from a compressed point 1) and V beyond the reference volume, the part up to it is
    ``ref`` once known, and becomes ``ref`` when first integrated in full."""
    v_ref = 1.0 / side[S_RHO0]
    if crossing and V > v_ref and (with_integral or math.isfinite(ref[3])):
        if not math.isfinite(ref[3]):
            ref = isentrope(side, V_a, e_a, tau_a, v_ref, False, True)
        e, P_v, c2, integral = isentrope(side, v_ref, ref[0], tau_a, V, False, with_integral)
        return e, P_v, c2, integral + ref[3], ref
    e, P_v, c2, integral = isentrope(side, V_a, e_a, tau_a, V, elastic, with_integral)
    return e, P_v, c2, integral, ref


@njit(**JIT)
def _release(side, V_a, e_a, tau_a, P_a, c2_a, V_max, P, elastic, V_w, P_w, c2_w, ref):
    """The isentrope from (V_a, e_a, P_a) down to pressure P < P_a, no further than
    V_max: (V, e, C^2, int_{V_a}^{V} C dV, reached, ref) with ``reached`` False when P
    lies beyond V_max (then the values are those at V_max) or below the isentrope's
    floor, the spinodal where C^2 falls to 0 (then the values are those there; nan if the
    iteration fails).

    Newton's method on P(V) - P, bracketed, from the tangent at a, with the curvature
    of P(V) measured between the last two points (C^2 there): P is convex and
    decreasing, and the curved step converges faster than Newton's. Once a step is below
    CLOSE_STEP the next evaluation takes the integral too, and the result is moved to the
    root to first order (int C dV grows by C dV).

    Known points of the same isentrope bound the root and the nearest in pressure starts
    the iteration: for the plastic release (not ``elastic``) from a compressed point 1,
    ``ref``, the state at the reference volume (:data:`NO_REF` until a full evaluation
    beyond it, which returns it), and a warm start (V_w, P_w, C_w^2) (nan: none)."""
    lo = V_a
    hi = V_max
    v_ref = 1.0 / side[S_RHO0]
    crossing = not elastic and V_a < v_ref
    V_start = V_a
    P_start = P_a
    c2_start = c2_a
    for k in range(2):
        if k == 0:
            V_k, P_k, c2_k = v_ref, (ref[1] if crossing else math.nan), ref[2]
        else:
            V_k, P_k, c2_k = V_w, P_w, c2_w
        if not math.isfinite(P_k):  # not known
            continue
        if P < P_k:
            if V_k < lo:
                continue
            lo = V_k
        else:
            if V_k > hi:
                continue
            hi = V_k
        if abs(P_k - P) < abs(P_start - P):
            V_start = V_k
            P_start = P_k
            c2_start = c2_k
    if V_max < math.inf:
        e_m, P_m, c2_m, i_m = isentrope(side, V_a, e_a, tau_a, V_max, elastic, False)
        if P_m >= P:
            e_m, P_m, c2_m, i_m = isentrope(side, V_a, e_a, tau_a, V_max, elastic, True)
            return V_max, e_m, c2_m, i_m, False, ref
    step = (P_start - P) / c2_start
    V = V_start + step
    if not (lo <= V < hi):  # a warm start from above steps back, maybe too far
        V = 0.5 * (lo + hi) if hi < math.inf else lo + abs(step)
    V_prev = V_start
    c2_prev = c2_start
    # the tangent errs by O(step^2): near enough for the last evaluation at once
    full = abs(step) <= CLOSE_STEP * V_start
    for _ in range(MAX_NEWTON):
        e, P_v, c2, integral, ref = _release_isentrope(side, V_a, e_a, tau_a, V, elastic,
                                                       full, crossing, ref)
        if not (math.isfinite(P_v) and c2 > 0.0):  # past the spinodal
            hi = V
            if hi - lo <= SPINODAL_WIDTH * lo:  # P lies below the isentrope's floor
                e, P_v, c2, integral, ref = _release_isentrope(side, V_a, e_a, tau_a, lo,
                                                               elastic, True, crossing, ref)
                return lo, e, max(c2, 0.0), integral, False, ref
            V = 0.5 * (lo + hi)
            full = False
            continue
        step = (P_v - P) / c2
        if full and abs(step) <= CLOSE_STEP * V:
            V_star = V + step
            e_star = e - P_v * step  # de = -P dV
            return (V_star, e_star, isentropic_c2(side, V_star, e_star, P, elastic),
                    integral + math.sqrt(c2) * step, True, ref)
        if P_v > P:
            lo = V
        else:
            hi = V
        curvature = (c2_prev - c2) / (V - V_prev) if V != V_prev else 0.0
        step = _curved_step(P_v, c2, curvature, P)
        V_new = V + step
        if not (lo < V_new < hi):
            V_new = 0.5 * (lo + hi) if hi < math.inf else 2.0 * V - lo
        full = abs(V_new - V) <= CLOSE_STEP * V
        V_prev = V
        c2_prev = c2
        V = V_new
    nan = math.nan
    return nan, nan, nan, nan, False, ref


@njit(**JIT)
def mg_side(params, row, V, P, tau):
    """The side summary (:func:`emuscl.riemann.wavecurves.side_state`) of an MGR row."""
    rho0, c0, s1, s2, s3, gamma0, a, mu_max = mg_constants(params, row)
    G = params[row, SHEAR_G]
    Y = params[row, YIELD_Y]
    e = state_energy(params, row, V, P, tau)
    f, df, g, dg = cold_and_gruneisen_of(rho0, c0, s1, s2, s3, gamma0, a, mu_max, V)
    c2_h = -(df + dg * e) + g * P
    if G > 0.0:
        d1 = -(2.0 * tau + Y) / (2.0 * G)
        d2 = (Y - 2.0 * tau) / (2.0 * G)
        c_s = math.sqrt(max(c2_h + (4.0 / 3.0) * G / V, 0.0))
    else:
        d1 = 0.0
        d2 = 0.0
        c_s = math.sqrt(max(c2_h, 0.0))
    nan = math.nan
    side = (float(MG_SIDE), V, P, c_s, 0.0, 0.0, G, d1, d2, P, P, c_s, nan, 0.0,
            e, tau, e, 0.0, rho0, c0, s1, s2, s3, gamma0, a, mu_max, Y) + NO_CURVE_SLOTS
    # (without 1 and 2)
    p1 = P
    e1 = e
    f1 = 0.0
    if G > 0.0 and d1 < 0.0:
        e1, p1, c2_1, f1 = isentrope(side, V, e, tau, V * math.exp(-d1), True, True)
    p2 = P
    w2 = c_s
    if G > 0.0 and d2 > ZERO_PRECURSOR:
        v2 = V * math.exp(-d2)
        p2, dp2, e2 = hugoniot_pressure(side, V, P, e, tau, v2, True)
        w2 = math.sqrt((p2 - P) / (V - v2))
    return (float(MG_SIDE), V, P, c_s, 0.0, 0.0, G, d1, d2, p1, p2, w2, nan, 0.0,
            e, tau, e1, f1, rho0, c0, s1, s2, s3, gamma0, a, mu_max, Y) + NO_CURVE_SLOTS


@njit(**INLINE)
def _shear_stress(side, V, V_c, tau_c, elastic):
    """(4/3 tau, its V-derivative) behind a shock from c: Hooke's tau = tau_c - G ln(V/V_c)
    when ``elastic``, else tau_c held (the yield value Y/2)."""
    if elastic:
        return ((4.0 / 3.0) * (tau_c - side[S_G] * math.log(V / V_c)),
                -(4.0 / 3.0) * side[S_G] / V)
    return (4.0 / 3.0) * tau_c, 0.0


@njit(**INLINE)
def hugoniot_pressure(side, V_c, P_c, e_c, tau_c, V, elastic):
    """(P_H, dP_H/dV, e) on the Hugoniot centred at (V_c, P_c, e_c) at volume V: the
    jump condition with the total stress, closed form (module docstring). ``elastic``:
    tau = tau_c - G ln(V/V_c); else tau = tau_c held (the yield value Y/2)."""
    f, df, g, dg = cold(side, V)
    x = V_c - V
    q, dq = _shear_stress(side, V, V_c, tau_c, elastic)
    base = e_c + 0.5 * P_c * x
    numerator = f + g * base + q
    denominator = 1.0 - 0.5 * g * x
    d_numerator = df + dg * base - 0.5 * g * P_c + dq
    d_denominator = -0.5 * dg * x + 0.5 * g
    P = numerator / denominator
    dP = (d_numerator - P * d_denominator) / denominator
    if not denominator > 0.0:
        P = math.nan
    return P, dP, base + 0.5 * P * x


@njit(**JIT)
def hugoniot_volume(side, V_c, P_c, e_c, tau_c, c_c, V_hi, P, elastic):
    """The volume V < V_hi <= V_c on the Hugoniot centred at c where P_H(V) = P > P_c:
    (V, S_H^2 = -dP_H/dV, e). Newton's method from the linear Us-up estimate with the
    centre's sound speed, bracketed (nan pressures -- past the Hugoniot's limit -- and
    overshoots shrink the bracket)."""
    dp = P - P_c
    c_euler = c_c * V_c
    s = max(side[S_S1], 1.0)
    # dp = rho_c (c + s up) up, V_c - V = V_c up/(c + s up)
    up = 2.0 * dp * V_c / (c_euler + math.sqrt(c_euler * c_euler + 4.0 * s * dp * V_c))
    V = V_c - V_c * up / (c_euler + s * up)
    lo = 0.0
    hi = V_hi
    if not (lo < V < hi):
        V = 0.5 * (lo + hi)
    for _ in range(MAX_NEWTON):
        P_v, dP, e = hugoniot_pressure(side, V_c, P_c, e_c, tau_c, V, elastic)
        if not (math.isfinite(P_v) and dP < 0.0):
            lo = V
            V = 0.5 * (lo + hi)
            continue
        if P_v > P:
            lo = V
        else:
            hi = V
        step = (P - P_v) / dP
        V_new = V + step
        if abs(step) <= 1e-15 * V:
            V = V_new if lo <= V_new <= hi else V
            P_v, dP, e = hugoniot_pressure(side, V_c, P_c, e_c, tau_c, V, elastic)
            return V, -dP, e
        if not (lo < V_new < hi):
            V_new = 0.5 * (lo + hi)
        if hi - lo <= 1e-15 * V:
            V = V_new
            P_v, dP, e = hugoniot_pressure(side, V_c, P_c, e_c, tau_c, V, elastic)
            return V, -dP, e
        V = V_new
    nan = math.nan
    return nan, nan, nan


@njit(**INLINE)
def _is_hydrodynamic(side):
    return side[S_G] == 0.0


@njit(**JIT)
def point2(side):
    """(V_2, e_2) of the Hugoniot elastic limit."""
    v2 = side[S_V] * math.exp(-side[S_D2])
    e2 = side[S_E] + 0.5 * (side[S_P2] + side[S_P]) * (side[S_V] - v2)
    return v2, e2


@njit(**JIT)
def point1(side):
    """(V_1, e_1, C_h(V_1)^2) of the tension yield point on the elastic isentrope."""
    v1 = side[S_V] * math.exp(-side[S_D1])
    c2 = isentropic_c2(side, v1, side[S_E1], side[S_P1], False)
    return v1, side[S_E1], c2


@njit(**INLINE)
def _chord(V_c, c2_c, dp, V, s2):
    """(W, V) of a shock from V_c with pressure jump dp > 0 to V: W^2 = dp/(V_c - V); for a
    jump so weak that V_c - V is near rounding, W^2 = (C_c^2 + S_H^2)/2 (the chord's slope
    to second order from the slopes at its ends) and V from it."""
    x = V_c - V
    if x > WEAK_SHOCK * V_c:
        return math.sqrt(dp / x), V
    w2 = 0.5 * (c2_c + s2)
    return math.sqrt(w2), V_c - dp / w2


@njit(**INLINE)
def _is_plastic_release(side, P):
    """Whether P is reached by the plastic release from point 1 (:func:`mg_star`)."""
    return P < side[S_P] and not (side[S_G] != 0.0 and side[S_D1] < 0.0 and P >= side[S_P1])


@njit(**INLINE)
def mg_star_from(side, P, V_w, P_w, c2_w, ref):
    """(:func:`mg_star`, ref) with what an earlier evaluation of the side knew: a warm
    start (V_w, P_w, C_w^2) for a plastic release, a point on the plastic isentrope from
    point 1 (:func:`mg_warm_start`; nan: none), and the state ``ref`` where it crosses
    the reference volume (:data:`NO_REF`: not known), returned updated."""
    if _is_plastic_release(side, P):
        return _plastic_star(side, P, V_w, P_w, c2_w, ref)
    return mg_star(side, P), ref


@njit(**JIT)
def _plastic_star(side, P, V_w, P_w, c2_w, ref):
    """(:func:`mg_star`, ref) of a plastic release (:func:`mg_star_from`)."""
    nan = math.nan
    c_s = side[S_C]
    tau_s = side[S_TAU]
    hydro = _is_hydrodynamic(side)
    d1 = side[S_D1]
    # from point 1 (the state itself when hydrodynamic or on its tension yield line),
    # tau held at -Y/2
    v1, e1, c2_1 = point1(side)
    tau_p = tau_s if hydro else -0.5 * side[S_Y]
    V, e, c2, integral, reached, ref = _release(side, v1, e1, tau_p, side[S_P1], c2_1,
                                                math.inf, P, False, V_w, P_w, c2_w, ref)
    if not math.isfinite(V):
        return (nan, nan, nan, nan, NO_WAVE, nan, nan, nan, nan, nan), ref
    c_star = math.sqrt(c2)
    f = -(side[S_F1] + integral)
    # below the isentrope's floor (not reached: the spinodal) f stays at its value
    # there, so that the vacuum test F(p_v) of (3.18) is F at the floor; df = 0 sends
    # the root finder's Newton step out of its bracket
    df = 1.0 / c_star if reached else 0.0
    if hydro:
        return (f, df, V, c_star, RAREFACTION, c_s, c_star, 0.0, 0.0, e), ref
    c1_plastic = math.sqrt(c2_1)
    if d1 >= 0.0:
        return (f, df, V, c_star, ELASTIC_PLASTIC_RAREFACTION, c1_plastic, c1_plastic,
                c1_plastic, c_star, e), ref
    c1_elastic = math.sqrt(c2_1 + (4.0 / 3.0) * side[S_G] / v1)
    return (f, df, V, c_star, ELASTIC_PLASTIC_RAREFACTION, c_s, c1_elastic,
            c1_plastic, c_star, e), ref


@njit(**JIT)
def mg_star(side, P):
    """Everything about the side's waves at star pressure P:
    (f, df/dP, V*, C*, kind, speed_a, speed_b, speed_c, speed_d, e*) with f = +-(u* - u_s)
    and the speeds of :func:`emuscl.riemann.wavecurves.side_waves`. nan when P lies
    outside the side's equation of state."""
    nan = math.nan
    v_s = side[S_V]
    p_s = side[S_P]
    c_s = side[S_C]
    e_s = side[S_E]
    tau_s = side[S_TAU]
    hydro = _is_hydrodynamic(side)
    if P == p_s:
        return 0.0, 1.0 / c_s, v_s, c_s, NO_WAVE, c_s, c_s, 0.0, 0.0, e_s
    if P < p_s:
        d1 = side[S_D1]
        if not hydro and d1 < 0.0 and P >= side[S_P1]:
            v1 = v_s * math.exp(-d1)
            V, e, c2, integral, reached, ref = _release(side, v_s, e_s, tau_s, p_s,
                                                        c_s * c_s, v1, P, True, nan, nan,
                                                        nan, NO_REF)
            if not reached:  # rounding at P_1
                V, e, c2 = point1(side)[0], side[S_E1], c_s * c_s
            c_star = math.sqrt(c2)
            return -integral, 1.0 / c_star, V, c_star, ELASTIC_RAREFACTION, c_s, c_star, 0.0, 0.0, e
        return _plastic_star(side, P, nan, nan, nan, NO_REF)[0]
    p2 = side[S_P2]
    if not hydro and P <= p2:
        v2 = v_s * math.exp(-side[S_D2])
        V, s2, e = hugoniot_volume(side, v_s, p_s, e_s, tau_s, c_s, v_s, P, True)
        if not math.isfinite(V):
            V, s2, e = v2, nan, nan
        w, V = _chord(v_s, c_s * c_s, P - p_s, V, s2)
        c_star = math.sqrt(isentropic_c2(side, V, e, P, True))
        return ((P - p_s) / w, 0.5 * (1.0 / w + w / s2), V, c_star, ELASTIC_SHOCK, w, 0.0,
                0.0, 0.0, e)
    half_y = 0.0 if hydro else 0.5 * side[S_Y]
    if not hydro:
        v2, e2 = point2(side)
        c2_plastic = isentropic_c2(side, v2, e2, p2, False)
        V, s2, e = hugoniot_volume(side, v2, p2, e2, half_y, math.sqrt(c2_plastic), v2, P,
                                   False)
        if not math.isfinite(V):
            return nan, nan, nan, nan, NO_WAVE, nan, nan, nan, nan, nan
        wp, V = _chord(v2, c2_plastic, P - p2, V, s2)
        if wp <= side[S_W2]:  # P <= P_3: the plastic shock trails the precursor
            f2 = math.sqrt((p2 - p_s) * (v_s - v2))
            c_star = math.sqrt(isentropic_c2(side, V, e, P, False))
            return (f2 + (P - p2) / wp, 0.5 * (1.0 / wp + wp / s2), V, c_star,
                    ELASTIC_PLASTIC_SHOCKS, side[S_W2], wp, 0.0, 0.0, e)
    tau_behind = tau_s if hydro else half_y
    V, s2, e = hugoniot_volume(side, v_s, p_s, e_s, tau_behind, c_s, v_s, P, False)
    if not math.isfinite(V):
        return nan, nan, nan, nan, NO_WAVE, nan, nan, nan, nan, nan
    w, V = _chord(v_s, c_s * c_s, P - p_s, V, s2)
    c_star = math.sqrt(isentropic_c2(side, V, e, P, False))
    kind = SHOCK if hydro else ELASTOPLASTIC_SHOCK
    return (P - p_s) / w, 0.5 * (1.0 / w + w / s2), V, c_star, kind, w, 0.0, 0.0, 0.0, e


@njit(**INLINE)
def mg_warm_start(side, P, V, C, kind, df):
    """(V_w, P_w, C_w^2) for :func:`mg_star_from` from an earlier result of
    :func:`mg_star` at P (its V*, C*, kind and df/dP): its star state if that lies on
    the plastic isentrope from point 1 and was reached (df > 0), else nan."""
    plastic = (kind == ELASTIC_PLASTIC_RAREFACTION or kind == RAREFACTION) and P < side[S_P1]
    if plastic and df > 0.0 and math.isfinite(V):
        return V, P, C * C
    nan = math.nan
    return nan, nan, nan


@njit(**JIT)
def mg_curve(side, P):
    """(f, df/dP) of an MGR side at P (:func:`emuscl.riemann.wavecurves.wave_curve`)."""
    r = mg_star(side, P)
    return r[0], r[1]


@njit(**JIT)
def mg_waves(side, P):
    """:func:`emuscl.riemann.wavecurves.side_waves` of an MGR side."""
    r = mg_star(side, P)
    return r[2], r[3], r[4], r[5], r[6], r[7], r[8]


@njit(**JIT)
def mg_point3(side):
    """The side with P_3 computed: where the Rayleigh line through s and 2 meets the
    plastic Hugoniot centred at 2 a second time (W_p = W_e(P_2)), by bisection on the
    sign of W_p - W_e over pressures above P_2."""
    if not math.isnan(side[S_P3]) or _is_hydrodynamic(side) or side[S_D2] <= ZERO_PRECURSOR:
        return side
    v2, e2 = point2(side)
    p2 = side[S_P2]
    w2 = side[S_W2]
    lo = p2
    hi = p2 + max(abs(p2), 1e6)
    for _ in range(200):  # widen until the plastic shock outruns the precursor
        V, s2, e = hugoniot_volume(side, v2, p2, e2, 0.5 * side[S_Y], w2, v2, hi, False)
        if not math.isfinite(V):
            break
        if (hi - p2) / (v2 - V) > w2 * w2:
            break
        lo = hi
        hi = p2 + 2.0 * (hi - p2)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if not (lo < mid < hi):
            break
        V, s2, e = hugoniot_volume(side, v2, p2, e2, 0.5 * side[S_Y], w2, v2, mid, False)
        if math.isfinite(V) and (mid - p2) / (v2 - V) <= w2 * w2:
            lo = mid
        else:
            hi = mid
    return side[:12] + (0.5 * (lo + hi),) + side[13:]


@njit(**JIT)
def mg_fan_state(side, s, plastic):
    """(V, P) inside a rarefaction fan of an MGR side where the Lagrangian sound speed is
    s: on the elastic isentrope from s or (``plastic``) on the plastic one from point 1.
    C falls as V grows on either branch: bisection in V (for sampling, not the solver)."""
    if plastic or _is_hydrodynamic(side):
        V_a, e_a, c2_a = point1(side)
        tau_a = side[S_TAU] if _is_hydrodynamic(side) else -0.5 * side[S_Y]
        elastic = False
    else:
        V_a, e_a, tau_a = side[S_V], side[S_E], side[S_TAU]
        elastic = True
    lo = V_a
    hi = V_a * (1.0 + 1e-3)
    for _ in range(200):
        e, P, c2, i0 = isentrope(side, V_a, e_a, tau_a, hi, elastic, False)
        if not (c2 > s * s):
            break
        lo = hi
        hi = V_a + 2.0 * (hi - V_a)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if not (lo < mid < hi):
            break
        e, P, c2, i0 = isentrope(side, V_a, e_a, tau_a, mid, elastic, False)
        if c2 > s * s:
            lo = mid
        else:
            hi = mid
    e, P, c2, i0 = isentrope(side, V_a, e_a, tau_a, lo, elastic, False)
    return lo, P


@njit(**JIT)
def mg_point1_state(side):
    """(V_1, P_1): the constant state between the elastic and the plastic fan."""
    return side[S_V] * math.exp(-side[S_D1]), side[S_P1]


@njit(**JIT)
def hugoniot_sensitivities(side, V_c, P_c, e_c, tau_c, c_ahead, V, P, elastic, w):
    """(S_H^2, g_c) of the Hugoniot centred at c through (V, P), crossed at the mass flux
    w: the squared slope -dP/dV along it, and g_c = d f/d P_c, the change of its u-jump
    f = sqrt((P - P_c)(V_c - V)) at fixed P when the centre moves along its own isentrope
    (dV_c = -dP_c / c_ahead^2, de_c = -P_c dV_c, and tau_c + G ln V_c fixed, so that tau
    behind does not move). From the jump condition H(V, P; c) = e(V, P) - e_c - (P +
    P_c)(V_c - V)/2 = 0 with e(V, P) = (P - 4/3 tau(V) - f(V))/g(V) (docs/theory.md, the
    MGR rows). Written with w^2 = (P - P_c)/(V_c - V), so that no factor V_c - V (rounding
    for a weak shock) divides."""
    f, df, g, dg = cold(side, V)
    x = V_c - V
    q, dq = _shear_stress(side, V, V_c, tau_c, elastic)
    e = (P - q - f) / g
    h_v = -(dq + df + e * dg) / g + 0.5 * (P + P_c)
    h_p = 1.0 / g - 0.5 * x
    slope2 = h_v / h_p
    c2 = c_ahead * c_ahead
    w2 = w * w
    # dV/dP_c = -x (w^2/c2 - 1)/(2 h_v); g_c = (-x + w^2 x (-1/c2 - dV/dP_c))/(2 w x)
    g_c = -(1.0 + w2 / c2) / (2.0 * w) + w * x * (w2 / c2 - 1.0) / (4.0 * h_v)
    return slope2, g_c


@njit(**JIT)
def mg_shock_row(side, kind, P_star, v_star, c_star, w_lead, w_trail):
    """The GRP row (a_1, a_2, b_1, b_2) of (4.4a) of an MGR shock side: the general form
    (grp.py) along the shock path, sigma = W, with the Hugoniot's own f'(P*) and g_s
    (:func:`hugoniot_sensitivities`). Precursor + plastic shock: the a-half of the
    plastic shock (centre 2, sigma = W_p), the b-half of the precursor (s to 2, sigma =
    W_e), as the paper's third rows; without a precursor (a state on its compression
    yield line) the plastic shock's own b-half with the plastic sound speed ahead."""
    v_s = side[S_V]
    p_s = side[S_P]
    c_s = side[S_C]
    if kind == ELASTIC_PLASTIC_SHOCKS:
        v2, e2 = point2(side)
        p2 = side[S_P2]
        half_y = 0.5 * side[S_Y]
        s2_star, g_2 = hugoniot_sensitivities(side, v2, p2, e2, half_y, c_s, v_star, P_star,
                                               False, w_trail)
        w_a = w_trail
        if side[S_D2] <= ZERO_PRECURSOR:
            c_ahead = math.sqrt(isentropic_c2(side, v_s, side[S_E], p_s, False))
            w_b = w_trail
            g_b = hugoniot_sensitivities(side, v2, p2, e2, half_y, c_ahead, v_star, P_star,
                                         False, w_trail)[1]
        else:
            c_ahead = c_s
            w_b = w_lead
            g_b = hugoniot_sensitivities(side, v_s, p_s, side[S_E], side[S_TAU], c_s, v2, p2,
                                         True, w_lead)[1]
    else:
        elastic = kind == ELASTIC_SHOCK
        tau_behind = side[S_TAU] if (elastic or side[S_G] == 0.0) else 0.5 * side[S_Y]
        s2_star, g_b = hugoniot_sensitivities(side, v_s, p_s, side[S_E], tau_behind, c_s,
                                               v_star, P_star, elastic, w_lead)
        w_a = w_lead
        w_b = w_lead
        c_ahead = c_s
    df = 0.5 * (1.0 / w_a + w_a / s2_star)
    a1 = 1.0 + w_a * df
    a2 = w_a / (c_star * c_star) + df
    b1 = w_b - c_ahead * c_ahead * g_b
    b2 = 1.0 - w_b * g_b
    return a1, a2, b1, b2
