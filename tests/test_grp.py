"""The GRP time derivatives (4.4)-(4.7) of :mod:`emuscl.riemann.grp` against finite
differences of exact solutions.

The reference is a smooth simple wave: a point inside the rarefaction fan of an exact
Riemann solution (:func:`emuscl.riemann.sample.sample`). The solution there is smooth,
so a node with the same state on both sides and the fan's gradients as its slopes must
predict the fan's own time derivatives at a fixed mass coordinate, ``u_t = -P_mu`` and
``P_t = -C^2 u_mu``. Both sides of that identity are measured by central differences of
the sampled solution in ``mu`` and in ``t``, for a gas, water and an elastic solid.
"""

from __future__ import annotations

import math

import pytest

from emuscl import materials as mats
from emuscl.eos import solid_tau
from emuscl.materials import RHO_A
from emuscl.riemann.exact import MATERIAL_LEFT, MATERIAL_RIGHT, OK, solve_node
from emuscl.riemann.grp import (
    border_pressure_derivative,
    border_velocity_derivative,
    border_velocity_given_pressure,
    node_time_derivatives,
)
from emuscl.riemann.sample import sample
from emuscl.riemann.wavecurves import ELASTIC_RAREFACTION, NO_WAVE, RAREFACTION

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
    res = solve_node(params, 0, *left, 0, *right, 0.0, math.nan)
    assert res.status == OK and res.kind_left == kind
    head, tail = res.w_left, res.c_star_left
    mu = -0.5 * (head + tail) * T0
    dm = 1e-4 * abs(mu)
    dt = 1e-4 * T0

    def at(m, t):
        return sample(params, 0, *left, 0, *right, 0.0, m / t)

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
    res = solve_node(params, 0, V, u, P, 0, V, u, P, 0.0, math.nan)
    assert res.status == OK and res.kind_left == res.kind_right == NO_WAVE
    du_dt, dp_dt = node_time_derivatives(
        res.kind_left, res.w_left, res.c_star_left, u_mu, p_mu,
        res.kind_right, res.w_right, res.c_star_right, u_mu, p_mu)
    assert du_dt == pytest.approx(u_t, rel=RTOL)
    assert dp_dt == pytest.approx(p_t, rel=RTOL)


@pytest.mark.parametrize("name", sorted(FANS))
@pytest.mark.parametrize("sign", [MATERIAL_RIGHT, MATERIAL_LEFT])
def test_prescribed_rates_give_the_other_exact_rate(name, sign):
    """A wall or piston moving at the fan's exact u_t must feel its exact P_t, and a
    pressure boundary following the exact P_t must move at the exact u_t (either side)."""
    params, (V, u, P), (u_mu, p_mu), (u_t, p_t) = fan_point(name)
    res = solve_node(params, 0, V, u, P, 0, V, u, P, 0.0, math.nan)
    kind, w, c_star = res.kind_left, res.w_left, res.c_star_left
    assert border_pressure_derivative(kind, w, c_star, u_mu, p_mu, sign, u_t) == pytest.approx(
        p_t, rel=RTOL)
    assert border_velocity_given_pressure(kind, w, c_star, u_mu, p_mu, sign, p_t) == pytest.approx(
        u_t, rel=RTOL)


@pytest.mark.parametrize("name", sorted(FANS))
def test_node_derivatives_converge_to_the_smooth_ones_as_the_jump_vanishes(name):
    """With a jump of relative size eps at the node the GRP's shock and rarefaction
    coefficients differ from the smooth ones by O(eps) ((4.4) with C* for shocks)."""
    params, (V, u, P), (u_mu, p_mu), (u_t, p_t) = fan_point(name)
    errors = []
    for eps in (1e-3, 1e-4):
        res = solve_node(params, 0, V, u, P * (1.0 + eps), 0, V, u, P, 0.0, math.nan)
        assert res.status == OK and res.vacuum == 0
        du_dt, dp_dt = node_time_derivatives(
            res.kind_left, res.w_left, res.c_star_left, u_mu, p_mu,
            res.kind_right, res.w_right, res.c_star_right, u_mu, p_mu)
        errors.append(abs(dp_dt - p_t) / abs(p_t) + abs(du_dt - u_t) / abs(u_t))
    assert errors[0] < 1e-2
    assert errors[1] < 0.2 * errors[0] + 1e-6  # first order in eps


@pytest.mark.parametrize("name", sorted(FANS))
def test_mirror_image(name):
    """x -> -x flips u and the pressure slope (mu runs the other way): u_t flips, P_t stays."""
    params, (V, u, P), (u_mu, p_mu), _ = fan_point(name)
    res = solve_node(params, 0, V, u, P * 1.01, 0, V, u, P, 0.0, math.nan)
    du_dt, dp_dt = node_time_derivatives(
        res.kind_left, res.w_left, res.c_star_left, u_mu, p_mu,
        res.kind_right, res.w_right, res.c_star_right, 0.5 * u_mu, 2.0 * p_mu)
    # mirrored: the right side becomes the left one; du/dmu keeps its sign, dP/dmu flips
    mirrored = node_time_derivatives(
        res.kind_right, res.w_right, res.c_star_right, 0.5 * u_mu, -2.0 * p_mu,
        res.kind_left, res.w_left, res.c_star_left, u_mu, -p_mu)
    assert mirrored[0] == pytest.approx(-du_dt, rel=1e-14)
    assert mirrored[1] == pytest.approx(dp_dt, rel=1e-14)


@pytest.mark.parametrize("sign", [MATERIAL_RIGHT, MATERIAL_LEFT])
def test_free_border_is_a_pressure_border_held_at_zero_rate(sign):
    """(4.7): a border next to a vacuum keeps (dP/dt)* = 0 (4.6), so its velocity rate
    is the pressure boundary's with a zero prescribed rate."""
    for kind, c_side, c_star in ((RAREFACTION, 340.0, 120.0), (NO_WAVE, 1.5e6, 1.5e6),
                                 (ELASTIC_RAREFACTION, 4.6e7, 4.4e7)):
        free = border_velocity_derivative(kind, c_side, c_star, 3.0, -2.0e4, sign)
        held = border_velocity_given_pressure(kind, c_side, c_star, 3.0, -2.0e4, sign, 0.0)
        assert free == held
