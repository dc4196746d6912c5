"""Equations of state as Numba kernels (Section 2.2 of the paper).

Internally ``V = 1/rho`` (m^3/kg) and ``P = p`` (Pa): the paper's scaled variables with
``rho_ref = 1``; the user's ``rho_ref`` only scales the mass coordinate for I/O.

Every kernel takes the parameter table ``params`` and a row index (see
:mod:`emuscl.materials` for the columns) and dispatches on the phase code stored in
that row.

Solid and water share one curve. Measured from a state ``s = (V_s, P_s)`` by the
logarithmic compression ``delta = ln(V_s/V)``, the simple tension/compression curve
(2.5a) of the hydro-elasto-plastic solid is

    P(delta) - P_s = a_s/beta * expm1(beta delta) + 4/3 G clip(delta, delta_1, delta_2)

with ``a_s = m (V_a/V_s)^beta`` (the Murnaghan tangent modulus at ``s``),
``delta_1 = ln(V_s/V_1) = -(2 tau_s + Y)/(2G)`` and ``delta_2 = ln(V_s/V_2) =
(Y - 2 tau_s)/(2G)`` the tension and compression yield points (2.5b,c). The Tait
equation (2.7) is the same curve with ``m = alpha k p_a``, ``beta = alpha`` and no shear.
Writing the curve this way keeps ``P - P_s`` and ``V_s - V`` free of cancellation for
weak waves.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .materials import (
    BETA,
    BULK_M,
    GAMMA,
    GAS,
    P_A,
    P_V,
    PHASE,
    RHO_A,
    SHEAR_G,
    SOLID,
    TAIT_ALPHA,
    TAIT_K,
    WATER,
    YIELD_Y,
)
from .jit import INLINE, JIT, JIT_ALLOCATING
from .mie_gruneisen import (
    elastic_lagrangian_c2, hydrostatic_pressure, is_mie_gruneisen, mg_constants, state_energy,
)

@njit(**JIT)
def phase_of(params, row):
    """Phase code of a parameter row; row -1 is vacuum."""
    if row < 0:
        return 0
    return int(params[row, PHASE])


@njit(**JIT)
def curve_constants(params, row):
    """(m, beta, G, Y, V_a, p_a) of the Murnaghan-type curve of a solid or water row.

    Water: m = alpha k p_a, beta = alpha, G = Y = 0 (2.7).
    """
    v_a = 1.0 / params[row, RHO_A]
    p_a = params[row, P_A]
    if int(params[row, PHASE]) == SOLID:
        return (params[row, BULK_M], params[row, BETA], params[row, SHEAR_G],
                params[row, YIELD_Y], v_a, p_a)
    alpha = params[row, TAIT_ALPHA]
    return (alpha * params[row, TAIT_K] * p_a, alpha, 0.0, 0.0, v_a, p_a)


@njit(**JIT)
def murnaghan_w(params, row, V):
    """Hydrostatic pressure w(V) (2.3b); for water rows the Tait pressure (2.7)."""
    m, beta, G, Y, v_a, p_a = curve_constants(params, row)
    return m / beta * ((v_a / V) ** beta - 1.0) + p_a


@njit(**JIT)
def solid_tau(params, row, V, P):
    """Shear stress of a solid state from (V, P): tau = 3/4 (P - w(V)) (2.3a)."""
    return 0.75 * (P - murnaghan_w(params, row, V))


@njit(**JIT)
def clipped_tau(params, row, V, P):
    """tau of (V, P) clipped to the Huber-Mises range [-Y/2, Y/2] (2.3c)."""
    if int(params[row, PHASE]) != SOLID:
        return 0.0
    half_y = 0.5 * params[row, YIELD_Y]
    tau = solid_tau(params, row, V, P)
    return min(max(tau, -half_y), half_y)


@njit(**JIT)
def yield_deltas(params, row, tau_s):
    """(delta_1, delta_2) = (ln V_s/V_1, ln V_s/V_2) from (2.5b,c); (0, 0) for water."""
    if int(params[row, PHASE]) != SOLID:
        return 0.0, 0.0
    G = params[row, SHEAR_G]
    Y = params[row, YIELD_Y]
    return -(2.0 * tau_s + Y) / (2.0 * G), (Y - 2.0 * tau_s) / (2.0 * G)


@njit(**JIT)
def _expm1_over(x, k):
    """expm1(k x)/k, continuous as k -> 0."""
    if abs(k * x) < 1e-300 or k == 0.0:
        return x
    return math.expm1(k * x) / k


@njit(**JIT)
def curve_dp(a_s, beta, G, d1, d2, delta):
    """P(delta) - P_s on the curve through s (see the module docstring)."""
    return a_s * _expm1_over(delta, beta) + (4.0 / 3.0) * G * min(max(delta, d1), d2)


@njit(**JIT)
def curve_dp_ddelta(a_s, beta, G, d1, d2, delta):
    """dP/d(delta); the elastic branch includes 4G/3 (both limits are elastic)."""
    slope = a_s * math.exp(beta * delta)
    if d1 <= delta <= d2:
        slope += (4.0 / 3.0) * G
    return slope


@njit(**JIT)
def curve_of_state(params, row, V, P):
    """(a_s, beta, G, delta_1, delta_2, P_1 - P_s, P_2 - P_s): the curve through the solid
    or water state s = (V, P) (module docstring), with the pressure rises to its yield
    points (:func:`curve_dp`), for :func:`curve_delta_within`. The power (V_a/V)^beta is
    taken once for a_s and the shear (2.3a) (:func:`clipped_tau` takes it again)."""
    m, beta, G, Y, v_a, p_a = curve_constants(params, row)
    ratio = (v_a / V) ** beta
    a_s = m * ratio
    tau = 0.0
    if int(params[row, PHASE]) == SOLID:
        half_y = 0.5 * params[row, YIELD_Y]
        tau = min(max(0.75 * (P - (m / beta * (ratio - 1.0) + p_a)), -half_y), half_y)
    d1, d2 = yield_deltas(params, row, tau)
    return (a_s, beta, G, d1, d2, curve_dp(a_s, beta, G, d1, d2, d1),
            curve_dp(a_s, beta, G, d1, d2, d2))


#: A :func:`curve_of_state` not yet taken.
NO_STATE_CURVE = (math.nan,) * 7


@njit(**INLINE)
def curve_volume(V, curve, dp):
    """The volume at which P - P_s = dp on ``curve``, the :func:`curve_of_state` of the
    solid or water state (V, P_s) (nan below the curve's floor)."""
    a_s, beta, G, d1, d2, dp1, dp2 = curve
    return V * math.exp(-curve_delta_within(a_s, beta, G, d1, d2, dp1, dp2, dp))


@njit(**JIT)
def curve_delta(a_s, beta, G, d1, d2, dp):
    """Invert curve_dp: the delta at which P - P_s = dp (nan below the curve's floor).

    The plastic branches are inverted in closed form; the elastic branch (convex,
    increasing in delta) by Newton from its tangent at s, which converges monotonically
    from above (Section 3.1: 'converges if its initial value is set as V_2').
    """
    return curve_delta_within(a_s, beta, G, d1, d2, curve_dp(a_s, beta, G, d1, d2, d1),
                              curve_dp(a_s, beta, G, d1, d2, d2), dp)


@njit(**JIT)
def curve_delta_within(a_s, beta, G, d1, d2, dp1, dp2, dp):
    """:func:`curve_delta` with the curve's pressure rises to its yield points,
    dp1 = curve_dp(.., d1) and dp2 = curve_dp(.., d2), known (a side's summary, a cell's
    :func:`curve_of_state`)."""
    if dp > dp2 or dp < dp1:
        shift = (4.0 / 3.0) * G * (d2 if dp > dp2 else d1)
        arg = beta * (dp - shift) / a_s
        if arg <= -1.0:
            return math.nan
        return math.log1p(arg) / beta
    if G == 0.0:
        return 0.0
    delta = dp / (a_s + (4.0 / 3.0) * G)
    for _ in range(60):
        g = a_s * _expm1_over(delta, beta) + (4.0 / 3.0) * G * delta - dp
        slope = a_s * math.exp(beta * delta) + (4.0 / 3.0) * G
        step = g / slope
        delta -= step
        if abs(step) <= 1e-13 * abs(delta) or step == 0.0:
            break
    return min(max(delta, d1), d2)


@njit(**JIT)
def curve_lagrangian_c2(a_s, beta, G, d1, d2, v_s, delta):
    """C^2 = -dP/dV on the curve at delta (C = rho c, the Lagrangian sound speed)."""
    return curve_dp_ddelta(a_s, beta, G, d1, d2, delta) * math.exp(delta) / v_s


@njit(**JIT_ALLOCATING)
def curve_lagrangian_c2_elastic(a_s, beta, G, v_s, delta):
    """:func:`curve_lagrangian_c2` on the elastic branch (no yield point) at every entry of
    the array ``delta``."""
    out = np.empty(delta.size)
    for i in range(delta.size):
        out[i] = curve_lagrangian_c2(a_s, beta, G, -1.0, 1.0, v_s, delta[i])
    return out


@njit(**JIT)
def tangent_modulus(params, row, V):
    """a = m (V_a/V)^beta: the hydrostatic tangent modulus -V dw/dV at V."""
    m, beta, G, Y, v_a, p_a = curve_constants(params, row)
    return m * (v_a / V) ** beta


@njit(**JIT)
def water_pressure(params, row, V):
    """Tait pressure (2.7), (5.5)."""
    return murnaghan_w(params, row, V)


@njit(**JIT)
def water_volume(params, row, P):
    """V on the Tait curve (2.7) at pressure P (nan below p_a (1 - k))."""
    m, beta, G, Y, v_a, p_a = curve_constants(params, row)
    arg = beta * (P - p_a) / m
    if arg <= -1.0:
        return math.nan
    return v_a * math.exp(-math.log1p(arg) / beta)


@njit(**JIT)
def gas_pressure(params, row, V, u, E):
    """Ideal-gas pressure from conserved averages (5.6)."""
    return (params[row, GAMMA] - 1.0) / V * (E - 0.5 * u * u)


@njit(**JIT)
def gas_energy(params, row, V, u, P):
    """Total specific energy E = P V/(gamma - 1) + u^2/2 (2.8)."""
    return P * V / (params[row, GAMMA] - 1.0) + 0.5 * u * u


@njit(**JIT)
def gas_isentropic_pressure(params, row, V_old, P_old, V_new):
    """P on the isentrope through (V_old, P_old) at V_new: P V^gamma constant (3.19b)."""
    return P_old * (V_old / V_new) ** params[row, GAMMA]


@njit(**JIT)
def state_lagrangian_c2(a, G, V):
    """C^2 = (a + 4/3 G)/V: the Lagrangian sound speed squared of a solid or water state
    with hydrostatic tangent modulus ``a`` = -V dw/dV (G = 0 for water).

    The elastic modulus applies everywhere within the yield surface (2.4) and also on
    the yield lines. A state on the tension yield line (tau_s = -Y/2, delta_1 = 0 in
    (2.5b)) has two one-sided slopes on its curve (2.5a): further tension follows the
    plastic branch (C_p^2 = a/V), any unloading (compression) the elastic one. The state
    is not moving along either branch yet, so the speed that bounds what can leave it
    within a step -- (5.10) at a quiet node, the acoustic start of the star-pressure
    iteration, a side without a wave in (4.4) (where a falling star pressure would
    continue plastically: docs/theory.md) -- is the larger one, the elastic speed,
    exactly as on the compression yield line, where compression is plastic and
    unloading elastic. A rarefaction that does leave a state on the tension yield line is
    purely plastic and is described by its own fan speeds
    (:func:`emuscl.riemann.wavecurves.side_waves`).
    """
    return (a + (4.0 / 3.0) * G) / V


@njit(**JIT)
def lagrangian_sound_speed(params, row, V, P, tau):
    """C = sqrt(-dP/dV) of a state on its own simple-tension/compression curve: the gas's
    sqrt(gamma P / V), or :func:`state_lagrangian_c2` of a solid or water state (the
    elastic speed, on a yield line too). The Riemann solver's side summary uses the same
    kernel. Used for time steps and acoustic estimates.

    ``tau`` is the shear of a Mie-Grueneisen state (its energy follows from (V, P, tau):
    :func:`emuscl.mie_gruneisen.elastic_lagrangian_c2`); the other phases ignore it.
    """
    phase = int(params[row, PHASE])
    if phase == GAS:
        return math.sqrt(max(params[row, GAMMA] * P / V, 0.0))
    if is_mie_gruneisen(params, row):
        e = state_energy(params, row, V, P, tau)
        return math.sqrt(max(elastic_lagrangian_c2(params, row, V, e, P), 0.0))
    m, beta, G, Y, v_a, p_a = curve_constants(params, row)
    return math.sqrt(state_lagrangian_c2(m * (v_a / V) ** beta, G, V))


@njit(**JIT)
def minimum_pressure(params, row):
    """The lowest pressure the EOS reaches (V -> inf): p_a - m/beta - 2Y/3, p_a(1-k), 0;
    for a Mie-Grueneisen solid the lowest cold pressure -rho0 c0^2 - 2Y/3 (at e >= 0)."""
    phase = int(params[row, PHASE])
    if phase == GAS:
        return 0.0
    if is_mie_gruneisen(params, row):
        rho0, c0, s1, s2, s3, gamma0, a, mu_max = mg_constants(params, row)
        return -rho0 * c0 * c0 - 2.0 * params[row, YIELD_Y] / 3.0
    m, beta, G, Y, v_a, p_a = curve_constants(params, row)
    return p_a - m / beta - 2.0 * Y / 3.0


@njit(**JIT)
def solid_update(params, row, V_old, tau_old, V_new):
    """Cell pressure and shear after a step (5.4): tau from Hooke (5.4a), clipped at yield.

    Returns (P_new, tau_new). The comparison with V_1, V_2 of (5.4b-d) is the same as
    clipping tau to [-Y/2, Y/2] when |tau_old| <= Y/2.
    """
    G = params[row, SHEAR_G]
    half_y = 0.5 * params[row, YIELD_Y]
    tau = tau_old - G * math.log(V_new / V_old)
    tau = min(max(tau, -half_y), half_y)
    return murnaghan_w(params, row, V_new) + (4.0 / 3.0) * tau, tau


@njit(**JIT)
def mie_gruneisen_update(params, row, V_old, tau_old, V_new, u_new, E_new):
    """Stress and shear of a Mie-Grueneisen cell after a step: tau from Hooke (5.4a),
    clipped at yield, as :func:`solid_update`; the hydrostatic pressure from
    (V, e = E - u^2/2) with the conserved total energy E, so P = p(V, e) + 4/3 tau (2.3a).
    nan beyond the Hugoniot limit (the step then fails as a numerical failure)."""
    G = params[row, SHEAR_G]
    half_y = 0.5 * params[row, YIELD_Y]
    tau = tau_old - G * math.log(V_new / V_old)
    tau = min(max(tau, -half_y), half_y)
    e = E_new - 0.5 * u_new * u_new
    return hydrostatic_pressure(params, row, V_new, e) + (4.0 / 3.0) * tau, tau


@njit(**INLINE)
def cell_pressure(params, row, V_old, tau_old, V_new, u_new, E_new):
    """(P, tau) of a cell after the conservative update, by phase: (5.4), (5.5), (5.6);
    a Mie-Grueneisen solid by :func:`mie_gruneisen_update`. Inlined into the update's
    loop (a call per cell costs more than (5.4)-(5.6)); the Mie-Grueneisen update stays a
    call."""
    phase = int(params[row, PHASE])
    if phase == SOLID:
        if is_mie_gruneisen(params, row):
            return mie_gruneisen_update(params, row, V_old, tau_old, V_new, u_new, E_new)
        return solid_update(params, row, V_old, tau_old, V_new)
    if phase == WATER:
        return water_pressure(params, row, V_new), 0.0
    return gas_pressure(params, row, V_new, u_new, E_new), 0.0


@njit(**JIT)
def specific_internal_energy(params, row, V, P, tau, u, E):
    """e (J/kg) for output: gas and Mie-Grueneisen solid from E (e = E - u^2/2, the
    energy these carry); solid/water the elastic potential of the curve.

    For solid and water only the first two equations of (2.1) are used (Section 2.1);
    e is then the work -int_{V_a}^{V} w dV from the ambient state along the hydrostatic
    curve w(V) (Murnaghan/Tait potential, p_a included: de = -w dV), which is what the
    Lagrangian scheme conserves for these phases up to plastic dissipation. It is zero
    at V_a and negative under small expansions, where -p_a (V - V_a) outweighs the
    elastic term (docs/output.md, "What e holds"); e + p_a (V - V_a) >= 0 is the strain
    energy relative to the ambient state.
    """
    phase = int(params[row, PHASE])
    if phase == GAS or is_mie_gruneisen(params, row):
        return E - 0.5 * u * u
    m, beta, G, Y, v_a, p_a = curve_constants(params, row)
    # -int_{V_a}^{V} (w - 0) dV for w = m/beta((V_a/V)^beta - 1) + p_a
    if beta == 1.0:
        integral = m * v_a * math.log(V / v_a) - m * (V - v_a) + p_a * (V - v_a)
    else:
        integral = (m / beta * v_a ** beta * (V ** (1.0 - beta) - v_a ** (1.0 - beta))
                    / (1.0 - beta) - (m / beta - p_a) * (V - v_a))
    return -integral


@njit(**JIT)
def threshold(params, row):
    """p_v of a material row (2.9); vacuum rows have none (0)."""
    if row < 0:
        return 0.0
    return params[row, P_V]
