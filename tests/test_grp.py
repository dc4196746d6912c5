"""The GRP time derivatives (4.4)-(4.7) of :mod:`emuscl.riemann.grp` against finite
differences of exact solutions.

The reference is a smooth simple wave: a point inside the rarefaction fan of an exact
Riemann solution (:func:`emuscl.riemann.sample.sample`). The solution there is smooth,
so a node with the same state on both sides and the fan's gradients as its slopes must
predict the fan's own time derivatives at a fixed mass coordinate, ``u_t = -P_mu`` and
``P_t = -C^2 u_mu``. Both sides of that identity are measured by central differences of
the sampled solution in ``mu`` and in ``t``, for a gas, water and an elastic solid.

Shock sides are checked against the jump conditions themselves: with the rates the
rows give, the wave relation u* - u_s = +-f(P*) of each side must stay satisfied along
its shock path at t = 0+ (:func:`reference_rates` differentiates it numerically, with
the exact wave curves and the data advanced by (2.1)). Rarefaction rows of water and
gas are checked against the exact centred-fan factor sqrt(C*/C_s).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from emuscl import materials as mats
from emuscl.eos import murnaghan_w, solid_tau
from emuscl.materials import RHO_A
from emuscl.riemann.exact import MATERIAL_LEFT, MATERIAL_RIGHT, OK, solve_node
from emuscl.riemann.grp import (
    border_pressure_derivative,
    border_velocity_derivative,
    border_velocity_given_pressure,
    acoustic_row,
    fluid_rarefaction_row,
    gas_shock_row,
    node_time_derivatives,
    shock_row,
    side_row,
    solid_rarefaction_row,
)
from emuscl.riemann.sample import sample
from emuscl.riemann.wavecurves import (
    ELASTIC_PLASTIC_SHOCKS,
    ELASTIC_RAREFACTION,
    ELASTOPLASTIC_SHOCK,
    NO_WAVE,
    RAREFACTION,
    S_A,
    S_D2,
    SHOCK,
    ZERO_PRECURSOR,
    side_state,
    side_waves,
    wave_curve,
)
from emuscl.eos import NO_STATE_CURVE
from emuscl.scheme.step import condensed_face_volumes

# (material, left (rho, p), right p, the left wave's pattern): a rarefaction moves left.
FANS = {
    "gas": ("air", (1.0, 1.0e5), 1.0e4, RAREFACTION),
    "water": ("water", (1000.0, 1.0e8), 1.0e5, RAREFACTION),
    "solid": ("steel", (None, 2.0e8), 1.5e8, ELASTIC_RAREFACTION),  # rho: tau = 0
}
T0 = 1.0  # s: the sampled solution is at mu/T0 = xi
RTOL = 1e-6  # central differences with a relative step of 1e-4: error ~1e-8 relative


def unstressed_volume(params, p):
    """V of a solid at pressure p with no shear stress (tau = 0, inside its elastic range)."""
    lo, hi = 0.5 / params[0, RHO_A], 2.0 / params[0, RHO_A]  # tau(V) increases with V
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if solid_tau(params, 0, mid, p) < 0.0 else (lo, mid)
    return 0.5 * (lo + hi)


def fan_point(name):
    """(params, state (V, u, P) at the point, (u_mu, P_mu), (u_t, P_t)) of the fan."""
    material, (rho_l, p_l), p_r, kind = FANS[name]
    params = mats.pack([mats.LIBRARY[material]])
    if rho_l is None:
        rho_l = 1.0 / unstressed_volume(params, p_l)
    left = (1.0 / rho_l, 0.0, p_l)
    # the right state: same density, lower pressure: the left wave is a rarefaction
    right = (1.0 / rho_l, 0.0, p_r)
    res = solve_node(params, 0, *left, 0.0, 0, *right, 0.0, 0.0, math.nan)
    assert res.status == OK and res.kind_left == kind
    head, tail = res.w_left, res.c_star_left
    mu = -0.5 * (head + tail) * T0
    dm = 1e-4 * abs(mu)
    dt = 1e-4 * T0

    def at(m, t):
        return sample(params, 0, *left, 0.0, 0, *right, 0.0, 0.0, m / t)

    state = at(mu, T0)
    plus, minus = at(mu + dm, T0), at(mu - dm, T0)
    gradient = ((plus[1] - minus[1]) / (2 * dm), (plus[2] - minus[2]) / (2 * dm))
    later, earlier = at(mu, T0 + dt), at(mu, T0 - dt)
    rate = ((later[1] - earlier[1]) / (2 * dt), (later[2] - earlier[2]) / (2 * dt))
    return params, state, gradient, rate


@pytest.mark.parametrize("name", sorted(FANS))
def test_fan_satisfies_the_characteristic_relations(name):
    """The sampled fan itself is a smooth solution: u_t = -P_mu (a check of the reference)."""
    params, state, (u_mu, p_mu), (u_t, p_t) = fan_point(name)
    assert u_t == pytest.approx(-p_mu, rel=RTOL)
    assert p_t != 0.0 and u_mu != 0.0


@pytest.mark.parametrize("name", sorted(FANS))
def test_node_derivatives_match_the_exact_fan(name):
    """(4.4a) at a node inside the fan, solved the way the step solves it."""
    params, (V, u, P), (u_mu, p_mu), (u_t, p_t) = fan_point(name)
    res = solve_node(params, 0, V, u, P, 0.0, 0, V, u, P, 0.0, 0.0, math.nan)
    assert res.status == OK and res.kind_left == res.kind_right == NO_WAVE
    du_dt, dp_dt = node_time_derivatives(res.row_left, u_mu, p_mu, res.row_right, u_mu, p_mu)
    assert du_dt == pytest.approx(u_t, rel=RTOL)
    assert dp_dt == pytest.approx(p_t, rel=RTOL)


@pytest.mark.parametrize("name", sorted(FANS))
@pytest.mark.parametrize("sign", [MATERIAL_RIGHT, MATERIAL_LEFT])
def test_prescribed_rates_give_the_other_exact_rate(name, sign):
    """A wall or piston moving at the fan's exact u_t must feel its exact P_t, and a
    pressure boundary following the exact P_t must move at the exact u_t (either side)."""
    params, (V, u, P), (u_mu, p_mu), (u_t, p_t) = fan_point(name)
    res = solve_node(params, 0, V, u, P, 0.0, 0, V, u, P, 0.0, 0.0, math.nan)
    row = res.row_left
    assert border_pressure_derivative(row, u_mu, p_mu, sign, u_t) == pytest.approx(p_t, rel=RTOL)
    assert border_velocity_given_pressure(row, u_mu, p_mu, sign, p_t) == pytest.approx(
        u_t, rel=RTOL)


@pytest.mark.parametrize("name", sorted(FANS))
def test_node_derivatives_converge_to_the_smooth_ones_as_the_jump_vanishes(name):
    """With a jump of relative size eps at the node the GRP's shock and rarefaction
    coefficients differ from the smooth ones by O(eps) ((4.4) with C* for shocks)."""
    params, (V, u, P), (u_mu, p_mu), (u_t, p_t) = fan_point(name)
    errors = []
    for eps in (1e-3, 1e-4):
        res = solve_node(params, 0, V, u, P * (1.0 + eps), 0.0, 0, V, u, P, 0.0, 0.0,
                         math.nan)
        assert res.status == OK and res.vacuum == 0
        du_dt, dp_dt = node_time_derivatives(res.row_left, u_mu, p_mu, res.row_right, u_mu,
                                             p_mu)
        errors.append(abs(dp_dt - p_t) / abs(p_t) + abs(du_dt - u_t) / abs(u_t))
    assert errors[0] < 1e-2
    assert errors[1] < 0.2 * errors[0] + 1e-6  # first order in eps


@pytest.mark.parametrize("name", sorted(FANS))
def test_mirror_image(name):
    """x -> -x flips u and the pressure slope (mu runs the other way): u_t flips, P_t stays."""
    params, (V, u, P), (u_mu, p_mu), _ = fan_point(name)
    res = solve_node(params, 0, V, u, P * 1.01, 0.0, 0, V, u, P, 0.0, 0.0, math.nan)
    du_dt, dp_dt = node_time_derivatives(res.row_left, u_mu, p_mu, res.row_right, 0.5 * u_mu,
                                         2.0 * p_mu)
    # mirrored: the right side becomes the left one; du/dmu keeps its sign, dP/dmu flips
    mirrored = node_time_derivatives(res.row_right, 0.5 * u_mu, -2.0 * p_mu, res.row_left, u_mu,
                                     -p_mu)
    assert mirrored[0] == pytest.approx(-du_dt, rel=1e-14)
    assert mirrored[1] == pytest.approx(dp_dt, rel=1e-14)


@pytest.mark.parametrize("sign", [MATERIAL_RIGHT, MATERIAL_LEFT])
def test_free_border_is_a_pressure_border_held_at_zero_rate(sign):
    """(4.7): a border next to a vacuum keeps (dP/dt)* = 0 (4.6), so its velocity rate
    is the pressure boundary's with a zero prescribed rate."""
    for row in (fluid_rarefaction_row(340.0, 120.0, 250.0), acoustic_row(1.5e6),
                solid_rarefaction_row(4.6e7, 4.4e7), shock_row(4.6e7, 5.0e7, 4.8e7, 4.8e7)):
        free = border_velocity_derivative(row, 3.0, -2.0e4, sign)
        held = border_velocity_given_pressure(row, 3.0, -2.0e4, sign, 0.0)
        assert free == held


# ---- shock sides: the rows (4.4b-n) against the jump conditions along the shock path ----

ISENTROPE_STEPS = 1e-6  # tau * (rate) relative to the state: central differences ~1e-12


def isentrope_volume(params, row, V, P, p_new):
    """V at p_new on the side's own curve through (V, P): the data of (4.1) is smooth and
    (like the scheme's faces) on the cell's isentrope (gas) or p-V curve (water, solid)."""
    if int(params[row, mats.PHASE]) == mats.GAS:
        return V * (P / p_new) ** (1.0 / params[row, mats.GAMMA])
    return condensed_face_volumes(params, row, V, P, p_new, p_new, NO_STATE_CURVE)[0]


def shock_residual(params, row, state, slopes, star, rates, sign, tau):
    """The jump condition of one side's shock at time tau, from the data alone.

    The shock leaves the node at the Lagrangian speed W (its path r = r_0 + sign W tau).
    Ahead of it the smooth data has moved by (2.1): u_t = -P_r, P_t = -C_s^2 u_r. Behind
    it the star region is smooth with (du/dt)*, (dP/dt)* at the node and, by (2.1),
    u_r = -P_t/C*^2, P_r = -u_t there. Returns sign (u_b - u_a) - f(P_b; ahead state),
    zero for the exact solution; f is the exact wave curve (3.10), (3.12), (3.13)."""
    V, u, P = state
    du_dr, dp_dr = slopes
    u_star, p_star, c_star, w = star
    du_dt, dp_dt = rates
    c_side = side_state(params, row, V, P, 0.0)[3]
    path = sign * w
    u_a = u + tau * (-dp_dr + path * du_dr)
    p_a = P + tau * (-c_side ** 2 * du_dr + path * dp_dr)
    v_a = isentrope_volume(params, row, V, P, p_a)
    u_b = u_star + tau * (du_dt - path * dp_dt / c_star ** 2)
    p_b = p_star + tau * (dp_dt - path * du_dt)
    f, df = wave_curve(side_state(params, row, v_a, p_a, 0.0), p_b)
    return sign * (u_b - u_a) - f


def reference_rates(params, rows, states, slopes, res):
    """((du/dt)*, (dP/dt)*) that make the derivative in tau of both sides' jump
    conditions vanish: the residuals are affine in the rates, so three evaluations
    (central differences in tau) give the 2x2 system."""
    u_scale = max(abs(slopes[0][1]), abs(slopes[1][1]))
    p_scale = u_scale * max(res.c_star_left, res.c_star_right)
    tau = ISENTROPE_STEPS * res.p_star / p_scale
    stars = ((res.u_star_left, res.p_star, res.c_star_left, res.w_left),
             (res.u_star_right, res.p_star, res.c_star_right, res.w_right))

    def derivative(rates):
        out = []
        for k, sign in ((0, MATERIAL_LEFT), (1, MATERIAL_RIGHT)):
            args = (params, rows[k], states[k], slopes[k], stars[k], rates, sign)
            out.append((shock_residual(*args, tau) - shock_residual(*args, -tau)) / (2 * tau))
        return np.array(out)

    base = derivative((0.0, 0.0))
    matrix = np.column_stack([(derivative((u_scale, 0.0)) - base) / u_scale,
                              (derivative((0.0, p_scale)) - base) / p_scale])
    return np.linalg.solve(matrix, -base)


# (left material, (rho, u, p), (du/dr, dP/dr)), then the right one; strong collisions.
SHOCK_PAIRS = {
    "gas-gas": (("air", (1.0, 600.0, 1.0e5), (50.0, 3.0e4)),
                ("air", (0.5, -400.0, 2.0e4), (-20.0, 1.0e5)), SHOCK, SHOCK),
    "water-water": (("water", (1000.0, 800.0, 1.0e5), (0.5, 2.0e6)),
                    ("water", (1000.0, -800.0, 1.0e5), (-0.2, 5.0e6)), SHOCK, SHOCK),
    "gas-water": (("air", (50.0, 2000.0, 1.0e7), (30.0, 2.0e5)),
                  ("water", (1000.0, -100.0, 1.0e5), (0.3, -3.0e6)), SHOCK, SHOCK),
    "steel-steel": (("steel", (None, 1500.0, 1.0e5), (1.0, 2.0e7)),
                    ("steel", (None, -1500.0, 1.0e5), (-0.5, 4.0e7)),
                    ELASTOPLASTIC_SHOCK, ELASTOPLASTIC_SHOCK),
}


def shock_node(name):
    """(params, rows, states, slopes, NodeSolution) of a SHOCK_PAIRS case."""
    left, right, kind_l, kind_r = SHOCK_PAIRS[name]
    materials = [left[0]] if left[0] == right[0] else [left[0], right[0]]
    params = mats.pack([mats.LIBRARY[m] for m in materials])
    rows = (0, len(materials) - 1)
    states = []
    for row, (material, (rho, u, p), slope) in zip(rows, (left, right)):
        V = unstressed_volume(params, p) if rho is None else 1.0 / rho
        states.append((V, u, p))
    res = solve_node(params, rows[0], *states[0], 0.0, rows[1], *states[1], 0.0, -1e300,
                     math.nan)
    assert res.status == OK and res.vacuum == 0
    assert (res.kind_left, res.kind_right) == (kind_l, kind_r)
    return params, rows, states, (left[2], right[2]), res


def acoustic_shock_rates(res, slopes):
    """The rates with the acoustic shock rows (1, 1/C*, C*, 1) used before (4.4) was
    implemented: the comparison the tolerance of the test must separate."""
    rows = [(1.0, 1.0 / c, c, 1.0) for c in (res.c_star_left, res.c_star_right)]
    return node_time_derivatives(rows[0], *slopes[0], rows[1], *slopes[1])


def paper_shock_rows(params, rows, states, res):
    """The paper's rows of both sides: the node's own, but (4.4k-n) (``gas_shock_row``)
    for a gas side, whose node row is the acoustic relation at C* (docs/theory.md 5.1)."""
    out = []
    for row, (V, u, P), node_row, c_star, w, v_star in (
            (rows[0], states[0], res.row_left, res.c_star_left, res.w_left, res.v_star_left),
            (rows[1], states[1], res.row_right, res.c_star_right, res.w_right,
             res.v_star_right)):
        side = side_state(params, row, V, P, 0.0)
        if int(params[row, mats.PHASE]) == mats.GAS:
            assert node_row == pytest.approx(acoustic_row(c_star), rel=1e-15)
            node_row = gas_shock_row(side[3], c_star, w, (v_star - V) / V,
                                     params[row, mats.GAMMA])
        out.append(node_row)
    return out


@pytest.mark.parametrize("name", sorted(SHOCK_PAIRS))
def test_shock_rows_match_the_jump_conditions_along_the_shock_path(name):
    """(4.4b-i, k-n) for strong shocks on both sides: (du/dt)*, (dP/dt)* equal those
    that keep both jump conditions satisfied at t = 0+ (to 1e-5 relative: the reference's
    differences), while the acoustic rows miss them by 6 % to 150 %. A gas side's node
    row is the acoustic one at C*: the scheme's departure (docs/theory.md 5.1)."""
    params, rows, states, slopes, res = shock_node(name)
    reference = reference_rates(params, rows, states, slopes, res)
    paper = paper_shock_rows(params, rows, states, res)
    rates = node_time_derivatives(paper[0], *slopes[0], paper[1], *slopes[1])
    assert rates[0] == pytest.approx(reference[0], rel=1e-5)
    assert rates[1] == pytest.approx(reference[1], rel=1e-5)
    acoustic = acoustic_shock_rates(res, slopes)
    miss = max(abs(acoustic[k] - reference[k]) / abs(reference[k]) for k in range(2))
    assert miss > 0.05


@pytest.mark.parametrize("name", sorted(SHOCK_PAIRS))
def test_shock_rows_tend_to_the_acoustic_row_for_weak_shocks(name):
    """Each shock row reduces to (1, 1/C, C, 1) as the shock vanishes (W, C* -> C_s)."""
    params, rows, states, slopes, res = shock_node(name)
    V, u, P = states[0]
    weak = solve_node(params, rows[0], V, 1e-6, P, 0.0, rows[0], V, -1e-6, P, 0.0, -1e300,
                      math.nan)
    c_side = side_state(params, rows[0], V, P, 0.0)[3]
    for row in (weak.row_left, weak.row_right):
        scaled = np.array(row) / row[0]
        assert scaled == pytest.approx([1.0, 1.0 / c_side, c_side, 1.0], rel=1e-6)


def test_two_shock_row_is_the_plastic_half_with_the_precursor_half():
    """(4.4b-e), P_2 < P* <= P_3: a_1, a_2 of the plastic shock W_p, b_1, b_2 of the
    elastic precursor W_e (the speed at the yield point 2)."""
    params = mats.pack([mats.LIBRARY["steel"]])
    V = unstressed_volume(params, 1.0e5)
    for speed in (50.0, 100.0, 200.0, 400.0):
        state = (V, speed, 1.0e5)
        mirror = (V, -speed, 1.0e5)
        side = side_state(params, 0, V, 1.0e5, 0.0)
        res = solve_node(params, 0, *state, 0.0, 0, *mirror, 0.0, -1e300, math.nan)
        if res.kind_left == ELASTIC_PLASTIC_SHOCKS:
            break
    assert res.kind_left == ELASTIC_PLASTIC_SHOCKS
    v_star, c_star, kind, w_e, w_p, c, d = side_waves(side, res.p_star)
    assert w_p < w_e == res.w_left
    expected = (shock_row(side[3], c_star, w_p, w_p)[:2] + shock_row(side[3], c_star, w_e, w_e)[2:])
    assert res.row_left == pytest.approx(expected, rel=1e-14)


# ---- fluid rarefactions: the chord rows (4.4f-o, first rows) ----

@pytest.mark.parametrize("material,state", [("air", (1.0, 1.0e5)), ("water", (1000.0, 1.0e8))])
def test_fluid_rarefaction_row_uses_the_chord_speed_and_tracks_the_exact_fan(material, state):
    """Water and gas rarefactions use (4.4f-o) with W_r = (P* - P_s)/(u-jump), equal to
    (4.4j) for water and (4.4o) for a gas. For a centred fan in isentropic data the
    exact relation is (du/dt)* - (dP/dt)*/C* = sqrt(C*/C_s) (C_s (du/dr)_r - (dP/dr)_r)
    (the backward characteristic reaching the node starts at r_0 + t sqrt(C* C_s)): the
    paper's row is within 1 % of it at P*/P_s = 1/2, five times closer than the solid's
    row (sigma = 0)."""
    params = mats.pack([mats.LIBRARY[material]])
    rho, p = state
    V = 1.0 / rho
    res = solve_node(params, 0, V, 0.0, p, 0.0, 0, V, 0.0, 0.5 * p, 0.0, -1e300, math.nan)
    assert res.kind_left == RAREFACTION
    side = side_state(params, 0, V, p, 0.0)
    c_s, c_star = side[3], res.c_star_left
    f = res.u_star_left - 0.0  # left side: u* = u_l - f, so f = -u* here
    w_chord = (res.p_star - p) / -f
    if material == "air":
        gamma = params[0, mats.GAMMA]
        z = (gamma - 1.0) / (2.0 * gamma)
        w_paper = ((gamma - 1.0) * p ** z * (res.p_star - p)
                   / (2.0 * V * c_s * (res.p_star ** z - p ** z)))  # (4.4o)
    else:
        alpha = params[0, mats.BETA]
        w_paper = ((alpha - 1.0) * (res.p_star - p)
                   / (2.0 * (res.v_star_left * c_star - V * c_s)))  # (4.4j)
    assert w_chord == pytest.approx(w_paper, rel=1e-9)
    a1, a2, b1, b2 = res.row_left
    assert a2 / a1 == pytest.approx(1.0 / c_star, rel=1e-14)
    exact = math.sqrt(c_star / c_s)
    assert b1 / (a1 * c_s) == pytest.approx(b2 / a1, rel=1e-14)
    paper_error = abs(b2 / a1 - exact)
    solid_row_error = abs(solid_rarefaction_row(c_s, c_star)[3] - exact)
    assert paper_error < 0.01 * exact
    assert solid_row_error > 5.0 * paper_error


def test_gas_border_at_a_vacuum_keeps_its_velocity():
    """(4.7) with the gas rarefaction row at C* = 0 (a_11 -> infinity): the border of a
    gas expanding into a vacuum has (du/dt)* = 0, as the exact centred fan whose
    backward characteristics reach the border from the node itself."""
    params = mats.pack([mats.LIBRARY["air"]])
    res = solve_node(params, 0, 1.0, 0.0, 1.0e5, 0.0, -1, math.nan, math.nan, math.nan, 0.0, 0.0,
                     math.nan)
    assert res.vacuum == 1 and res.c_star_left == 0.0
    assert border_velocity_derivative(res.row_left, 30.0, -2.0e4, MATERIAL_LEFT) == 0.0


def test_side_row_of_a_fan_into_vacuum_is_finite():
    params = mats.pack([mats.LIBRARY["air"]])
    side = side_state(params, 0, 1.0, 1.0e5, 0.0)
    row = side_row(side, RAREFACTION, 0.0, math.inf, 0.0, side[3], 0.0, -1.0e3)
    assert all(math.isfinite(x) for x in row)


def test_side_on_its_compression_yield_line_has_the_plastic_single_shock_row():
    """P_2 = P_s (a state on the compression yield line): no precursor, so the row is the
    single-shock row of the plastic shock, with the compression branch's C_s ahead."""
    params = mats.pack([mats.LIBRARY["rock"]])
    V = 0.99 / params[0, RHO_A]
    P = murnaghan_w(params, 0, V) + 2.0 * params[0, mats.YIELD_Y] / 3.0
    side = side_state(params, 0, V, P, 0.0)
    assert side[S_D2] <= ZERO_PRECURSOR
    res = solve_node(params, 0, V, 20.0, P, 0.0, 0, V, -20.0, P, 0.0, -1e300, math.nan)
    assert res.kind_left == ELASTIC_PLASTIC_SHOCKS
    v_star, c_star, kind, w_e, w_p, c, d = side_waves(side, res.p_star)
    c_plastic = math.sqrt(side[S_A] / V)
    assert res.row_left == pytest.approx(shock_row(c_plastic, c_star, w_p, w_p), rel=1e-12)
    assert c_plastic < 0.9 * side[3]  # the elastic speed the paper's third row would use
