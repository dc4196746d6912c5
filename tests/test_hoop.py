"""The deviator of a solid off the planar case (emuscl.deviator; docs/theory.md, "Solids in
cylindrical and spherical symmetry"): the planar reduction bit for bit, Hooke's law
against the tensor form, the Huber-Mises surface, uniform dilations."""

from __future__ import annotations

import math

import numpy as np
import pytest

from emuscl import deviator as dev
from emuscl import eos
from emuscl import materials as mats

STEEL = mats.Solid(rho_a=7850.0, m=1.6e11, beta=4.0, G=8.0e10, Y=6.0e8, p_v=-1.0e9)
STEINBERG = mats.MieGruneisen(rho0=8930.0, c0=3940.0, s1=1.49, s2=0.3, s3=-0.2, gamma0=1.99,
                              a=0.5, G=4.77e10, Y=1.2e8, p_v=-1e9)
PARAMS = mats.pack([STEEL, STEINBERG])
SOLID_ROW, MG_ROW = range(2)


def _deviator_tensor(tau, tau_tz):
    """(s_rr, s_tt, s_zz) of (tau, tau_tz): s_rr = -4/3 tau, s_tt = 2/3 tau + tau_tz."""
    return -4.0 / 3.0 * tau, 2.0 / 3.0 * tau + tau_tz, 2.0 / 3.0 * tau - tau_tz


def _mises(tau, tau_tz):
    s = _deviator_tensor(tau, tau_tz)
    return math.sqrt(1.5 * sum(c * c for c in s))  # sqrt(3 J2), J2 = s:s/2


def _random_states(rng, count, Y):
    tau = rng.uniform(-0.5 * Y, 0.5 * Y, count)
    dlnV = rng.uniform(-0.03, 0.03, count)
    return tau, dlnV


def test_planar_is_the_papers_update_bit_for_bit():
    """n = 0: solid_stress_update equals eos.solid_update and eos.mie_gruneisen_update
    exactly, inside the surface and at yield."""
    rng = np.random.default_rng(19)
    tau0, dlnV = _random_states(rng, 400, STEEL.Y)
    V0 = 1.0 / STEEL.rho_a * (1.0 + rng.uniform(-0.02, 0.02, 400))
    yielded = 0
    for t, d, v in zip(tau0, dlnV, V0):
        v_new = v * math.exp(d)
        P_ref, tau_ref = eos.solid_update(PARAMS, SOLID_ROW, v, t, v_new)
        P, tau, tau_tz = dev.solid_stress_update(PARAMS, SOLID_ROW, v, t, 0.0, v_new, 3.0,
                                                 1e4, 0.0, dev.PLANAR_N)
        assert (P, tau, tau_tz) == (P_ref, tau_ref, 0.0)
        yielded += abs(tau_ref) == 0.5 * STEEL.Y
        v_mg = v * STEEL.rho_a / STEINBERG.rho0
        t_mg = t * STEINBERG.Y / STEEL.Y
        ref = eos.mie_gruneisen_update(PARAMS, MG_ROW, v_mg, t_mg, v_mg * math.exp(d), 40.0,
                                       2.0e4)
        got = dev.solid_stress_update(PARAMS, MG_ROW, v_mg, t_mg, 0.0, v_mg * math.exp(d),
                                      40.0, 2.0e4, 0.0, dev.PLANAR_N)
        assert got == (ref[0], ref[1], 0.0)
    assert 20 < yielded < 380  # both branches were exercised


def test_without_hoop_strain_every_geometry_is_planar():
    """dlnx = 0 (a radial strain only): every geometry gives the planar tau, tau_tz kept."""
    for n in (1, 2):
        for t, d in ((0.1e8, 0.004), (-2.0e8, -0.01), (2.9e8, 0.02)):
            assert dev.deviator_update(STEEL.G, STEEL.Y, t, 0.0, d, 0.0, n) == \
                dev.deviator_update(STEEL.G, STEEL.Y, t, 0.0, d, 0.0, 0)


@pytest.mark.parametrize("n", [1, 2])
def test_hooke_matches_the_tensor_law(n):
    """Small elastic increments: (dtau, dtau_tz) against ds = 2G (deps - deps_v/3 I) with
    deps_rr = dlnV - n dlnx, deps_tt = dlnx (= deps_pp in a sphere), deps_zz = 0 (cylinder)."""
    G = STEEL.G
    rng = np.random.default_rng(n)
    for _ in range(50):
        dlnV, dlnx = rng.uniform(-1e-4, 1e-4, 2)
        tau, tau_tz = dev.deviator_update(G, math.inf, 0.0, 0.0, dlnV, dlnx, n)
        e_rr, e_tt = dlnV - n * dlnx, dlnx
        e_zz = 0.0 if n == 1 else dlnx
        s_rr = 2.0 * G * (e_rr - dlnV / 3.0)
        s_tt = 2.0 * G * (e_tt - dlnV / 3.0)
        s_zz = 2.0 * G * (e_zz - dlnV / 3.0)
        assert abs(s_rr + s_tt + s_zz) < 1e-9 * G * 1e-4
        got = _deviator_tensor(tau, tau_tz)
        for a, b in zip(got, (s_rr, s_tt, s_zz)):
            assert a == pytest.approx(b, rel=1e-12, abs=1e-9)
        if n == 2:
            assert tau_tz == 0.0


def test_mises_surface_is_respected_and_the_return_is_radial():
    """Cylinder: every update ends with sqrt(3 J2) <= Y (from the tensor), a trial state
    outside lands on the surface along its own direction, one inside is untouched."""
    G, Y = STEEL.G, STEEL.Y
    rng = np.random.default_rng(7)
    on_surface = 0
    for _ in range(2000):
        tau0 = rng.uniform(-0.5, 0.5) * Y
        tz_max = math.sqrt(max(Y * Y - 4.0 * tau0 * tau0, 0.0) / 3.0)
        tz0 = rng.uniform(-1.0, 1.0) * tz_max
        dlnV, dlnx = rng.uniform(-0.01, 0.01, 2)
        trial_tau = tau0 - G * (dlnV - 1.5 * dlnx)
        trial_tz = tz0 + G * dlnx
        tau, tz = dev.deviator_update(G, Y, tau0, tz0, dlnV, dlnx, 1)
        f = _mises(tau, tz)
        assert f <= Y * (1.0 + 1e-12)
        if _mises(trial_tau, trial_tz) <= Y:
            assert (tau, tz) == (trial_tau, trial_tz)
        else:
            on_surface += 1
            assert f == pytest.approx(Y, rel=1e-12)
            assert tau * trial_tz == pytest.approx(tz * trial_tau, rel=1e-9, abs=1e-6 * Y)
            assert tau * trial_tau >= 0.0 and tz * trial_tz >= 0.0
    assert on_surface > 200


def test_uniaxial_mises_is_the_papers_yield():
    """tau_tz = 0: sqrt(3 J2) = 2 |tau|, so the return is |tau| <= Y/2, the clip (2.3c);
    the spherical update never leaves |tau| <= Y/2."""
    Y = STEEL.Y
    for tau in (0.1 * Y, -0.3 * Y, 0.5 * Y):
        assert _mises(tau, 0.0) == pytest.approx(2.0 * abs(tau), rel=1e-15)
    assert dev.mises_return(0.8 * Y, 0.0, Y) == (0.5 * Y, 0.0)
    assert dev.mises_return(-0.8 * Y, 0.0, Y) == (-0.5 * Y, 0.0)
    for d in (0.02, -0.02):
        for dlnx in (0.01, -0.01):
            tau, tz = dev.deviator_update(STEEL.G, Y, 0.0, 0.0, d, dlnx, 2)
            assert abs(tau) <= 0.5 * Y and tz == 0.0


def _shell_volume(x_left, x_right, n):
    return (x_right ** (n + 1) - x_left ** (n + 1)) / (n + 1)


@pytest.mark.parametrize("x_left", [0.0, 0.3, 2.0])
def test_uniform_dilation(x_left):
    """u proportional to x (x -> lambda x): in a sphere no deviator change at all; in a
    cylinder (plane strain, not isotropic) ds_rr = ds_tt, P_rr - P_tt unchanged."""
    x_right = x_left + 0.1
    for lam in (1.0003, 0.9996):  # elastic: no return
        dlnx = dev.hoop_strain(x_left, x_right, lam * x_left, lam * x_right)
        assert dlnx == pytest.approx(math.log(lam), rel=1e-12)
        for n in (1, 2):
            dlnV = math.log(_shell_volume(lam * x_left, lam * x_right, n)
                            / _shell_volume(x_left, x_right, n))
            tau0, tz0 = 1.0e8, (0.0 if n == 2 else -0.4e8)
            tau, tz = dev.deviator_update(STEEL.G, STEEL.Y, tau0, tz0, dlnV, dlnx, n)
            if n == 2:
                assert abs(tau - tau0) < 1e-9 * STEEL.G * abs(math.log(lam))
            else:
                s0, s1 = _deviator_tensor(tau0, tz0), _deviator_tensor(tau, tz)
                assert (s1[0] - s1[1]) - (s0[0] - s0[1]) == pytest.approx(0.0, abs=1e-10 * tau0)
                assert s1[0] - s0[0] == pytest.approx(2.0 / 3.0 * STEEL.G * math.log(lam),
                                                      rel=1e-9)
                P0, P1 = 4.0 / 3.0 * tau0, 4.0 / 3.0 * tau  # P_rr - w
                assert (P1 - dev.hoop_pressure(P1, tau, tz)) == pytest.approx(
                    P0 - dev.hoop_pressure(P0, tau0, tz0), rel=1e-9)


def test_hoop_pressure_from_the_deviator():
    """P_tt = w - s_tt: spherical P_rr - 2 tau, cylindrical P_rr - 2 tau - tau_tz; a fluid's
    hoop stress is its pressure."""
    w = 3.0e8
    for tau, tz in ((1.0e8, 0.0), (-2.0e8, 0.5e8)):
        P_rr = w + 4.0 / 3.0 * tau
        s_rr, s_tt, s_zz = _deviator_tensor(tau, tz)
        assert P_rr == pytest.approx(w - s_rr, rel=1e-15)
        assert dev.hoop_pressure(P_rr, tau, tz) == pytest.approx(w - s_tt, rel=1e-15)
    assert dev.hoop_pressure(2.0e5, 0.0, 0.0) == 2.0e5


def _solid_cell(tau, tau_tz, x_left, x_right, n):
    """cell_f, node_f of one steel cell at rest between x_left and x_right (geometry n)."""
    from emuscl.scheme import grid as gr

    cell_f = np.zeros((gr.N_CELL_F, 1))
    node_f = np.zeros((gr.N_NODE_F, 2))
    V = 1.0 / STEEL.rho_a
    cell_f[gr.C_V, 0] = V
    cell_f[gr.C_TAU, 0] = tau
    cell_f[gr.C_TAU_TZ, 0] = tau_tz
    cell_f[gr.C_DM, 0] = _shell_volume(x_left, x_right, n) / V
    node_f[gr.N_XM] = node_f[gr.N_XP] = (x_left, x_right)
    return cell_f, node_f


@pytest.mark.parametrize("x_left", [0.0, 0.5])
def test_scheme_uniform_dilation_keeps_the_spherical_deviator(x_left):
    """The scheme's step: node velocities proportional to x move the cell by a uniform
    dilation; its volume (area-weighted (5.1a)) and hoop strain then leave a spherical
    tau unchanged, and the hoop pressure is P_rr - 2 tau."""
    from emuscl.scheme.geometry import hoop_pressure as cell_hoop, step_deviator

    x_right, rate, dt = x_left + 0.05, 30.0, 2.0e-6  # u = rate x
    cell_f, node_f = _solid_cell(1.0e8, 0.0, x_left, x_right, 2)
    tau, tau_tz = step_deviator(PARAMS, SOLID_ROW, cell_f, 0, 2, dt, x_left, x_right,
                                rate * x_left, rate * x_right)
    assert tau == pytest.approx(1.0e8, abs=1e-9 * STEEL.G * rate * dt)
    assert tau_tz == 0.0
    p = 3.0e8
    got = cell_hoop(PARAMS, SOLID_ROW, cell_f, 0, 2, dt, x_left, x_right, rate * x_left,
                    rate * x_right, p, p)
    assert got == pytest.approx(p - 2.0e8, rel=1e-9)


def test_scheme_hoop_pressure_of_a_cylinder_at_rest():
    """No motion: the cylinder's hoop pressure is <P> - (2 tau + tau_tz), the deviator
    unchanged; a water cell's is the mean of its nodes' <P>."""
    from emuscl.scheme.geometry import hoop_pressure as cell_hoop

    cell_f, node_f = _solid_cell(1.0e8, -0.6e8, 0.2, 0.25, 1)
    got = cell_hoop(PARAMS, SOLID_ROW, cell_f, 0, 1, 1e-6, 0.2, 0.25, 0.0, 0.0, 2e8, 4e8)
    assert got == 3e8 - 2.0e8 + 0.6e8
    water = mats.pack([mats.Water()])
    assert cell_hoop(water, 0, cell_f, 0, 1, 1e-6, 0.2, 0.25, 0.0, 0.0, 2e8, 4e8) == 3e8
