"""Wave curves u* - u_s = +-f(V_s, P_s, P*) for solid, water and gas (3.10)-(3.13), (3.21).

A side of a Riemann problem is first summarised once by :func:`side_state` into a flat
tuple (``Side``) holding everything the curve needs: the state, its Lagrangian sound
speed, and for a solid the yield points 1 and 2 (2.5b,c) and the elastic precursor speed
at 2; point 3 (3.7) is computed only for reports (:func:`with_point3`). Then
:func:`wave_curve` returns ``(f, df/dP)`` for any ``P`` above the side's EOS floor, and
:func:`side_waves` the star volume, star sound speed and the wave pattern.

Solid cases of (3.10b), with the rarefaction integral split at the tension yield
point 1 (the elastic part by 4-point Gauss-Legendre on an analytic integrand over an
interval |delta| <= Y/G (about 0.01): error below 1e-15 relative, the
plastic part in closed form):

    P <= P_1         elastic + plastic rarefaction      f = -int C dV
    P_1 < P <= P_s   elastic rarefaction                f = -int C dV
    P_s < P <= P_2   elastic shock                      f = sqrt((P-P_s)(V_s-V))
    P_2 < P <= P_3   elastic precursor + plastic shock  f = sqrt((P_2-P_s)(V_s-V_2)) + sqrt((P-P_2)(V_2-V))
    P > P_3          single elasto-plastic shock        f = sqrt((P-P_s)(V_s-V))

Water is the same curve without shear (its rarefaction integral is (3.12b) exactly).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..eos import (
    curve_delta_within,
    curve_lagrangian_c2,
    curve_of_state,
    state_lagrangian_c2,
)
from ..jit import INLINE, JIT
from ..materials import GAMMA, GAS, PHASE, SOLID
from ..mie_gruneisen import is_mie_gruneisen

_GL_X, _GL_W = np.polynomial.legendre.leggauss(4)
from .mg_curves import mg_curve, mg_point3, mg_side, mg_waves
from .sides import (
    ELASTIC_PLASTIC_RAREFACTION,
    ELASTIC_PLASTIC_SHOCKS,
    ELASTIC_RAREFACTION,
    ELASTIC_SHOCK,
    ELASTOPLASTIC_SHOCK,
    MG_SIDE,
    NO_CURVE_SLOTS,
    NO_MG_SLOTS,
    NO_WAVE,
    RAREFACTION,
    S_A,
    S_BETA,
    S_C,
    S_D1,
    S_D2,
    S_DP1,
    S_DP2,
    S_F2,
    S_G,
    S_GAMMA,
    S_NV2,
    S_P,
    S_P1,
    S_P2,
    S_P3,
    S_PHASE,
    S_V,
    S_W2,
    SHOCK,
    ZERO_PRECURSOR,
)

#: The slots and codes of :mod:`emuscl.riemann.sides` that callers read from here.
__all__ = ["S_P1", "side_state", "wave_curve", "side_waves", "with_point3", "needs_point3",
           "leading_speed", "curve_curvature"]


@njit(**INLINE)
def side_state(params, row, V, P, tau):
    """Summarise one side: (phase, V_s, P_s, C_s, a_s, beta, G, delta_1, delta_2, P_1, P_2,
    W_e(P_2), P_3, gamma, and the MGR slots of :mod:`emuscl.riemann.sides`). P_3 is nan
    until :func:`with_point3` computes it. ``tau`` is the side's shear: the state of an
    MGR side is (V, P, tau); the paper's solid derives its shear from (V, P) (2.3a) and
    water and gas have none, so for them it is not read."""
    if int(params[row, PHASE]) == GAS:
        gamma = params[row, GAMMA]
        c_s = math.sqrt(gamma * P / V) if P > 0.0 else 0.0
        return (float(GAS), V, P, c_s, 0.0, 0.0, 0.0, 0.0, 0.0, P, P, c_s, P,
                gamma) + NO_MG_SLOTS + NO_CURVE_SLOTS
    if is_mie_gruneisen(params, row):
        return mg_side(params, row, V, P, tau)
    return _condensed_side(params, row, V, P)


@njit(**JIT)
def _condensed_side(params, row, V, P):
    """:func:`side_state` of a solid or water row."""
    phase = int(params[row, PHASE])
    a_s, beta, G, d1, d2, dp1, dp2 = curve_of_state(params, row, V, P)
    p1 = P + dp1
    p2 = P + dp2
    elastic_c2 = state_lagrangian_c2(a_s, G, V)
    minus_v2 = -V  # d2 = 0 (water): V_2 = V_s, no precursor (f2 is not read)
    f2 = 0.0
    precursor_dv = 0.0
    if d2 != 0.0:
        precursor_dv = -V * math.expm1(-d2)  # V_s - V_2
        minus_v2 = -V * math.exp(-d2)
        f2 = math.sqrt((p2 - P) * precursor_dv)
    if d2 > ZERO_PRECURSOR:
        w2 = math.sqrt((p2 - P) / precursor_dv)
    else:
        w2 = math.sqrt(elastic_c2)
    p3 = math.nan if phase == SOLID else p2
    c_s = math.sqrt(elastic_c2)  # on a yield line too (state_lagrangian_c2)
    return ((float(phase), V, P, c_s, a_s, beta, G, d1, d2, p1, p2, w2, p3, 0.0) + NO_MG_SLOTS
            + (dp1, dp2, minus_v2, f2))


@njit(**JIT)
def with_point3(side):
    """Return the side with P_3 (3.7) computed: the second intersection of the Rayleigh
    line through s and 2 with the compression plastic branch.

    In t = ln(V_2/V) the chord slope from 2, S(t) = a_2 expm1(beta t) / (beta V_2
    (1 - e^-t)), rises monotonically from C_p(V_2)^2 to infinity (the branch is convex),
    so S(t) = W_e(P_2)^2 has one root; it is found by Newton on ln S with a bracket.
    This holds for every beta >= 1: the paper's P_3 = inf for beta = 1 is a property of
    the linearised curve (2.6) only.
    """
    if side[S_PHASE] == MG_SIDE:
        return mg_point3(side)
    if not math.isnan(side[S_P3]):
        return side
    v_s = side[S_V]
    beta = side[S_BETA]
    d2 = side[S_D2]
    a2 = side[S_A] * math.exp(beta * d2)
    v2 = v_s * math.exp(-d2)
    target = math.log(side[S_W2] ** 2 * v2 / a2)
    if target <= 0.0:
        p3 = side[S_P2]
    else:
        lo = 0.0
        hi = math.inf
        t = target / beta + 1.0
        for _ in range(200):
            g = (math.log(math.expm1(beta * t) / (beta * -math.expm1(-t)))) - target
            if g > 0.0:
                hi = t
            else:
                lo = t
            bt = beta * t
            dg = beta * math.exp(bt) / math.expm1(bt) - math.exp(-t) / (-math.expm1(-t))
            t_new = t - g / dg
            if not (lo < t_new < hi):
                t_new = 0.5 * (lo + hi) if hi < math.inf else 2.0 * t
            if abs(t_new - t) <= 1e-15 * t:
                t = t_new
                break
            t = t_new
        p3 = side[S_P2] + a2 * math.expm1(beta * t) / beta
    return side[:12] + (p3,) + side[13:]  # static slices need literals: 12 is S_P3


@njit(**JIT)
def needs_point3(side, P):
    """True when a report at P needs P_3 of a solid side not computed yet."""
    return ((side[S_PHASE] == SOLID or side[S_PHASE] == MG_SIDE) and P > side[S_P2]
            and math.isnan(side[S_P3]))


@njit(**JIT)
def _elastic_integral(side, delta_lo):
    """int_{delta_lo}^{0} C V d(delta) on the elastic branch (Gauss-Legendre)."""
    if delta_lo >= 0.0:
        return 0.0
    v_s = side[S_V]
    a_s = side[S_A]
    beta = side[S_BETA]
    shear = (4.0 / 3.0) * side[S_G]
    half = -0.5 * delta_lo
    total = 0.0
    for k in range(_GL_X.shape[0]):
        delta = half * (_GL_X[k] - 1.0)
        total += _GL_W[k] * math.sqrt(v_s * math.exp(-delta) * (a_s * math.exp(beta * delta) + shear))
    return total * half


@njit(**JIT)
def _plastic_integral(side, delta_star, delta_1):
    """int_{delta_star}^{delta_1} C V d(delta) on the tension plastic branch, closed form:
    C V = sqrt(V_s a_s) e^{(beta-1) delta/2}."""
    k = 0.5 * (side[S_BETA] - 1.0)
    x = delta_star - delta_1
    if k == 0.0:
        growth = x
    else:
        growth = math.expm1(k * x) / k
    if delta_1 == 0.0:  # water, or a state on the tension yield line: e^0 = 1
        return -math.sqrt(side[S_V] * side[S_A]) * growth
    return -math.sqrt(side[S_V] * side[S_A]) * math.exp(k * delta_1) * growth


@njit(**INLINE)
def gas_curve(v_s, p_s, c_s, gamma, P):
    """(f, df/dP) of the ideal-gas curve (3.13b) from the state (V_s, P_s), whose
    Lagrangian sound speed is C_s."""
    if P <= p_s:
        if P <= 0.0:
            return -2.0 * v_s * c_s / (gamma - 1.0), math.inf
        ratio = P / p_s
        growth = math.expm1((gamma - 1.0) / (2.0 * gamma) * math.log(ratio))
        # C* = C_s (P/P_s)^((gamma+1)/(2 gamma)) = C_s ratio / (1 + growth)
        return 2.0 * v_s * c_s / (gamma - 1.0) * growth, (1.0 + growth) / (c_s * ratio)
    w = c_s * math.sqrt(((gamma + 1.0) * P + (gamma - 1.0) * p_s) / (2.0 * gamma * p_s))
    dp = P - p_s
    f = dp / w
    df = 1.0 / w - dp * (gamma + 1.0) * c_s * c_s / (4.0 * gamma * p_s * w * w * w)
    return f, df


@njit(**INLINE)
def wave_curve(side, P):
    """(f, df/dP) of (3.10b), (3.12b), (3.13b) with (3.21) at pressure P."""
    if side[S_PHASE] == GAS:
        return gas_curve(side[S_V], side[S_P], side[S_C], side[S_GAMMA], P)
    if side[S_PHASE] == MG_SIDE:
        return mg_curve(side, P)
    return _condensed_curve(side, P)


@njit(**INLINE)
def gas_curvature(p_s, c_s, gamma, P, f, df):
    """|d^2f/dP^2| of the ideal-gas curve at P, from f and df/dP there.

    Rarefaction: f' = 1/C*(P) with C* ~ P^((gamma+1)/(2 gamma)), so
    f'' = -(gamma+1)/(2 gamma) f'/P. Shock: with f = (P - P_s)/W and
    W' = C_s^2 (gamma+1)/(4 gamma P_s W), f'' = -2 W'/W^2 + 3 (P - P_s) W'^2/W^3. The two
    agree at P_s (the isentrope and the Hugoniot have second-order contact)."""
    if P <= p_s:
        return (gamma + 1.0) / (2.0 * gamma) * df / P if P > 0.0 else math.inf
    w = (P - p_s) / f
    dw = c_s * c_s * (gamma + 1.0) / (4.0 * gamma * p_s * w)
    return abs(-2.0 * dw / (w * w) + 3.0 * (P - p_s) * dw * dw / (w * w * w))


@njit(**INLINE)
def curve_curvature(side, P, f, df):
    """|d^2f/dP^2| at P given (f, df/dP) there: analytic for a gas, nan (unknown) for
    solid and water, whose solver measures it between iterates instead."""
    if side[S_PHASE] == GAS:
        return gas_curvature(side[S_P], side[S_C], side[S_GAMMA], P, f, df)
    return math.nan


@njit(**JIT)
def _condensed_curve(side, P):
    """:func:`wave_curve` of a solid or water side.

    Above P_2 the two-shock and single-shock cases are told apart by the plastic
    shock speed itself: P <= P_3 exactly when W_p <= W_e(P_2) (3.7), so P_3 need not be
    known (:func:`with_point3` computes it for reports).
    """
    v_s = side[S_V]
    p_s = side[S_P]
    a_s = side[S_A]
    beta = side[S_BETA]
    G = side[S_G]
    d1 = side[S_D1]
    d2 = side[S_D2]
    dp = P - p_s
    delta = curve_delta_within(a_s, beta, G, d1, d2, side[S_DP1], side[S_DP2], dp)
    if math.isnan(delta):
        return math.nan, math.nan
    c2 = curve_lagrangian_c2(a_s, beta, G, d1, d2, v_s, delta)
    if dp <= 0.0:
        delta_e = max(delta, d1)
        integral = _elastic_integral(side, delta_e)
        if delta < d1:
            integral += _plastic_integral(side, delta, d1)
        return -integral, 1.0 / math.sqrt(c2)
    p2 = side[S_P2]
    # d2 = 0 (water; a solid on its compression yield line): V_2 = V_s, P_2 = P_s, and
    # the two-shock case below gives the single shock's numbers bit for bit
    if P > p2 and d2 != 0.0:
        dv2 = side[S_NV2] * math.expm1(-(delta - d2))
        dp2 = P - p2
        wp = math.sqrt(dp2 / dv2) if dv2 > 0.0 else math.sqrt(c2)
        if wp <= side[S_W2]:  # P <= P_3: the plastic shock trails the precursor (3.7)
            return side[S_F2] + dp2 / wp, 0.5 * (1.0 / wp + wp / c2)
    dv = -v_s * math.expm1(-delta)
    w = math.sqrt(dp / dv) if dv > 0.0 else math.sqrt(c2)
    return dp / w, 0.5 * (1.0 / w + w / c2)


@njit(**INLINE)
def gas_waves(v_s, p_s, c_s, gamma, P):
    """:func:`side_waves` of an ideal-gas side (3.13)."""
    if P == p_s:
        return v_s, c_s, NO_WAVE, c_s, c_s, 0.0, 0.0
    if P < p_s:
        if P <= 0.0:
            return math.inf, 0.0, RAREFACTION, c_s, 0.0, 0.0, 0.0
        # isentrope: V* = V_s (P/P_s)^(-1/gamma), C* = C_s (P/P_s)^((gamma+1)/(2 gamma)),
        # both from scale = (P/P_s)^((gamma-1)/(2 gamma)): one log, one exp
        ratio = P / p_s
        scale = math.exp((gamma - 1.0) / (2.0 * gamma) * math.log(ratio))
        v_star = v_s * scale * scale / ratio
        c_star = c_s * ratio / scale
        return v_star, c_star, RAREFACTION, c_s, c_star, 0.0, 0.0
    w = c_s * math.sqrt(((gamma + 1.0) * P + (gamma - 1.0) * p_s) / (2.0 * gamma * p_s))
    v_star = v_s - (P - p_s) / (w * w)
    c_star = math.sqrt(gamma * P / v_star)
    return v_star, c_star, SHOCK, w, 0.0, 0.0, 0.0


@njit(**INLINE)
def side_waves(side, P):
    """The star state and waves on one side at star pressure P.

    Returns (V_star, C_star, kind, speed_a, speed_b, speed_c, speed_d): Lagrangian
    speeds as magnitudes. Rarefactions: (head, tail[, head, tail] for the elastic and
    the plastic fan); shocks: (W[, W_plastic]). ``kind`` is one of the codes above.
    C_star is the Lagrangian sound speed of the star state on the branch it lies on
    (for a fan: its tail).
    """
    if side[S_PHASE] == GAS:
        return gas_waves(side[S_V], side[S_P], side[S_C], side[S_GAMMA], P)
    if side[S_PHASE] == MG_SIDE:
        return mg_waves(side, P)
    return _condensed_waves(side, P)


@njit(**JIT)
def _condensed_waves(side, P):
    """:func:`side_waves` of a solid or water side."""
    v_s = side[S_V]
    p_s = side[S_P]
    c_s = side[S_C]
    a_s = side[S_A]
    beta = side[S_BETA]
    G = side[S_G]
    d1 = side[S_D1]
    d2 = side[S_D2]
    is_solid = side[S_PHASE] == SOLID
    dp = P - p_s
    delta = curve_delta_within(a_s, beta, G, d1, d2, side[S_DP1], side[S_DP2], dp)
    v_star = v_s * math.exp(-delta)
    c_star = math.sqrt(curve_lagrangian_c2(a_s, beta, G, d1, d2, v_s, delta))
    if dp == 0.0:
        return v_star, c_star, NO_WAVE, c_s, c_s, 0.0, 0.0
    if dp < 0.0:
        if not is_solid:
            return v_star, c_star, RAREFACTION, c_s, c_star, 0.0, 0.0
        if delta >= d1:
            return v_star, c_star, ELASTIC_RAREFACTION, c_s, c_star, 0.0, 0.0
        c1_elastic = math.sqrt(curve_lagrangian_c2(a_s, beta, G, d1, d2, v_s, d1))
        c1_plastic = math.sqrt(a_s * math.exp((beta + 1.0) * d1) / v_s)
        if d1 >= 0.0:  # state on the tension yield line: the plastic fan only
            return v_star, c_star, ELASTIC_PLASTIC_RAREFACTION, c1_plastic, c1_plastic, c1_plastic, c_star
        return v_star, c_star, ELASTIC_PLASTIC_RAREFACTION, c_s, c1_elastic, c1_plastic, c_star
    p2 = side[S_P2]
    if not is_solid:
        w = math.sqrt(dp / (-v_s * math.expm1(-delta)))
        return v_star, c_star, SHOCK, w, 0.0, 0.0, 0.0
    if P <= p2:
        w = math.sqrt(dp / (-v_s * math.expm1(-delta)))
        return v_star, c_star, ELASTIC_SHOCK, w, 0.0, 0.0, 0.0
    dv2 = side[S_NV2] * math.expm1(-(delta - d2))
    wp = math.sqrt((P - p2) / dv2) if dv2 > 0.0 else c_star
    if wp > side[S_W2]:  # P > P_3
        w = math.sqrt(dp / (-v_s * math.expm1(-delta)))
        return v_star, c_star, ELASTOPLASTIC_SHOCK, w, 0.0, 0.0, 0.0
    return v_star, c_star, ELASTIC_PLASTIC_SHOCKS, side[S_W2], wp, 0.0, 0.0


@njit(**JIT)
def leading_speed(side, P):
    """Speed of the fastest wave on the side (shock, or rarefaction head) for (5.10)."""
    v_star, c_star, kind, a, b, c, d = side_waves(side, P)
    if kind == NO_WAVE:
        return side[S_C]
    return a
