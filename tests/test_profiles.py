"""Tests of emuscl.profiles: CJ Taylor wave, uniform and tabulated profiles, grading."""

import math

import numpy as np
import pytest
from scipy import integrate

from emuscl import profiles as pr

# Table IV of the paper: rho0 = 1600, D = 7667, gamma = 1.4, r 0-160 (rho_ref = 1), 30 cells.
RHO0, D, GAM = 1600.0, 7667.0, 1.4
M = 160.0
L = M / RHO0


def paper_edges(n=30, grading=1.0):
    return pr.mass_edges_for_layer(r=(0.0, 160.0), cells=n, grading=grading, rho_ref=1.0)


def cj(n=30, **kw):
    return pr.cj_taylor_wave(paper_edges(n), rho0=RHO0, D=D, gamma=GAM, **kw)


def test_cj_state_closed_form():
    s = pr.cj_state(rho0=RHO0, D=D, gamma=GAM)
    assert s["p"] == pytest.approx(RHO0 * D**2 / 2.4, rel=1e-15)
    assert s["u"] + s["c"] == pytest.approx(D, rel=1e-15)
    assert s["c"] == pytest.approx(math.sqrt(GAM * s["p"] / s["rho"]), rel=1e-14)
    # Rayleigh line and Hugoniot with heat release Q = D^2/(2(gamma^2-1))
    V0, V = 1 / RHO0, 1 / s["rho"]
    assert s["p"] == pytest.approx(RHO0**2 * D**2 * (V0 - V), rel=1e-14)
    Q = D**2 / (2 * (GAM**2 - 1))
    assert s["e"] == pytest.approx(0.5 * s["p"] * (V0 - V) + Q, rel=1e-14)


def test_cj_mass_exact_and_x_edges_consistent():
    edges = paper_edges(30)
    prof = pr.cj_taylor_wave(edges, rho0=RHO0, D=D, gamma=GAM, x_right=0.25)
    dmu = np.diff(edges)
    assert dmu.sum() == pytest.approx(RHO0 * L, rel=1e-12)
    assert prof["V"].shape == prof["u"].shape == prof["E"].shape == (30,)
    x = prof["x_edges"]
    assert x[-1] == 0.25
    assert x[-1] - x[0] == pytest.approx(GAM * L / (GAM - 1), rel=1e-13)
    np.testing.assert_allclose(np.diff(x), prof["V"] * dmu, rtol=1e-12)
    # the volume equals the integral of 1/rho in x-space: mass from rho(x) closed form
    totals = pr.cj_taylor_wave_totals(RHO0, D, GAM, L)
    assert totals["mass"] == pytest.approx(dmu.sum(), rel=1e-14)


def test_cj_front_state_and_u_plus_c():
    st = pr.cj_state_at(M, rho0=RHO0, D=D, gamma=GAM, mass=M)
    ref = pr.cj_state(rho0=RHO0, D=D, gamma=GAM)
    for k in ("rho", "u", "p", "c", "e"):
        assert float(st[k]) == pytest.approx(ref[k], rel=1e-15)
    assert float(st["u"] + np.sqrt(GAM * st["p"] / st["rho"])) == pytest.approx(D, rel=1e-14)
    assert float(st["x"]) == 0.0


def test_cj_last_cell_approaches_cj():
    ref = pr.cj_state(rho0=RHO0, D=D, gamma=GAM)
    errs = []
    for n in (30, 60, 120, 240):
        prof = cj(n)
        errs.append(
            max(
                abs(1 / prof["V"][-1] - ref["rho"]) / ref["rho"],
                abs(prof["u"][-1] - ref["u"]) / ref["u"],
                abs(prof["E"][-1] - ref["e"] - 0.5 * ref["u"] ** 2) / ref["e"],
            )
        )
    assert all(b < a for a, b in zip(errs, errs[1:]))
    assert errs[-1] < 1e-2
    # first order in h (average vs the end value)
    assert errs[-2] / errs[-1] == pytest.approx(2.0, rel=0.05)


def test_cj_free_face_vacuum():
    mu = np.array([0.0, 1e-12, 1e-8, 1e-4]) * M
    st = pr.cj_state_at(mu, rho0=RHO0, D=D, gamma=GAM, mass=M)
    assert st["rho"][0] == 0.0 and st["p"][0] == 0.0 and st["c"][0] == 0.0
    assert st["u"][0] == pytest.approx(-D / (GAM - 1), rel=1e-15)
    assert np.all(np.diff(st["rho"]) > 0)
    assert float(st["x"][0]) == pytest.approx(-GAM * L / (GAM - 1), rel=1e-14)
    # first-cell average density -> 0 as the first cell shrinks (graded mesh)
    rho_first = []
    for g in (1.0, 1e-2, 1e-4):
        e = pr.mass_edges_for_layer(r=(0, 160), cells=30, grading=1 / g if g != 1 else 1.0)
        rho_first.append(1 / pr.cj_taylor_wave(e, rho0=RHO0, D=D, gamma=GAM)["V"][0])
    assert rho_first[0] > rho_first[1] > rho_first[2]
    assert rho_first[2] < 0.05 * pr.cj_state(rho0=RHO0, D=D, gamma=GAM)["rho"]


def test_cj_totals_closed_form():
    t = pr.cj_taylor_wave_totals(RHO0, D, GAM, L)
    assert t["energy"] == pytest.approx(t["internal"] + t["kinetic"], rel=1e-15)
    # independent check by adaptive quadrature of the point values in x
    f = lambda m, k: float(pr.cj_state_at(m, rho0=RHO0, D=D, gamma=GAM, mass=M)[k])
    kin = integrate.quad(lambda m: 0.5 * f(m, "u") ** 2, 0, M, epsabs=0, epsrel=1e-13, limit=200)[0]
    ein = integrate.quad(lambda m: f(m, "e"), 0, M, epsabs=0, epsrel=1e-13, limit=200)[0]
    assert kin == pytest.approx(t["kinetic"], rel=1e-10)
    assert ein == pytest.approx(t["internal"], rel=1e-10)


@pytest.mark.parametrize("n, grading", [(30, 1.0), (7, 1.0), (200, 0.01), (1000, 50.0)])
def test_cj_cell_totals_match_closed_form(n, grading):
    edges = paper_edges(n, grading)
    prof = pr.cj_taylor_wave(edges, rho0=RHO0, D=D, gamma=GAM)
    dmu = np.diff(edges)
    t = pr.cj_taylor_wave_totals(RHO0, D, GAM, L)
    assert abs(np.sum(prof["u"] * dmu)) <= 1e-10 * M * D
    assert np.sum(prof["E"] * dmu) == pytest.approx(t["energy"], rel=1e-10)
    assert np.sum(prof["V"] * dmu) == pytest.approx(GAM * L / (GAM - 1), rel=1e-12)


def test_cj_cell_averages_exact_vs_quadrature():
    edges = paper_edges(30)
    prof = pr.cj_taylor_wave(edges, rho0=RHO0, D=D, gamma=GAM)
    for i in (0, 1, 14, 29):
        a, b = edges[i], edges[i + 1]
        st = lambda m: pr.cj_state_at(m, rho0=RHO0, D=D, gamma=GAM, mass=M)
        u = integrate.quad(lambda m: float(st(m)["u"]), a, b, epsrel=2e-14, epsabs=0)[0] / (b - a)
        E = integrate.quad(
            lambda m: float(st(m)["e"] + 0.5 * st(m)["u"] ** 2), a, b, epsrel=2e-14, epsabs=0
        )[0] / (b - a)
        assert prof["u"][i] == pytest.approx(u, rel=1e-12, abs=1e-9 * D)
        assert prof["E"][i] == pytest.approx(E, rel=1e-12)


def test_cj_averages_converge_second_order():
    def err(n):
        edges = paper_edges(n)
        prof = pr.cj_taylor_wave(edges, rho0=RHO0, D=D, gamma=GAM)
        mid = 0.5 * (edges[:-1] + edges[1:])
        st = pr.cj_state_at(mid, rho0=RHO0, D=D, gamma=GAM, mass=M)
        keep = mid > 0.2 * M  # smooth part (the free face is a power-law singularity)
        ev = np.max(np.abs(prof["V"] * st["rho"] - 1)[keep])
        eu = np.max(np.abs(prof["u"] - st["u"])[keep]) / D
        eE = np.max(np.abs(prof["E"] - st["e"] - 0.5 * st["u"] ** 2)[keep]) / D**2
        return np.array([ev, eu, eE])

    e1, e2, e3 = err(50), err(100), err(200)
    for a, b in ((e1, e2), (e2, e3)):
        assert np.all(np.log2(a / b) > 1.9)


def test_cj_tiny_cells_no_cancellation():
    edges = np.array([0.5, 0.5 + 1e-9, 1.0]) * M
    edges = np.concatenate(([0.0], edges))
    prof = pr.cj_taylor_wave(edges, rho0=RHO0, D=D, gamma=GAM)
    st = pr.cj_state_at(0.5 * M + 0.5e-9 * M, rho0=RHO0, D=D, gamma=GAM, mass=M)
    assert prof["V"][1] * float(st["rho"]) == pytest.approx(1.0, rel=1e-13)
    assert prof["u"][1] == pytest.approx(float(st["u"]), rel=1e-12)


def test_cj_rejects_bad_input():
    with pytest.raises(ValueError):
        pr.cj_taylor_wave([0.0, 1.0, 1.0], rho0=RHO0, D=D, gamma=GAM)
    with pytest.raises(ValueError):
        pr.cj_taylor_wave([0.0, 1.0], rho0=RHO0, D=D, gamma=1.0)
    with pytest.raises(ValueError):
        pr.cj_state_at(2 * M, rho0=RHO0, D=D, gamma=GAM, mass=M)


def test_uniform():
    e = pr.mass_edges_for_layer(x=(1.0, 3.0), cells=4, rho=7800.0, mu_start=160.0)
    prof = pr.uniform(e, 1 / 7800.0, -3.0, None, x_left=1.0)
    assert prof["E"] is None
    np.testing.assert_allclose(prof["x_edges"], np.linspace(1, 3, 5), rtol=1e-14)
    assert np.all(prof["u"] == -3.0)


# ---------------------------------------------------------------------------
# tables
# ---------------------------------------------------------------------------


def test_table_linear_rho_x_mass_exact():
    # rho = 1000 + 500 x on [0, 2], given on a non-uniform set of nodes
    xn = np.array([-0.5, 0.0, 0.3, 1.1, 1.7, 2.0, 2.5])
    cols = dict(x=xn, rho=1000 + 500 * xn, u=10 * xn, p=1e5 * (1 + xn))
    mass = pr.table_layer_mass(cols, "x", 0.0, 2.0)
    m_exact = lambda x: 1000 * x + 250 * x**2
    assert mass == pytest.approx(m_exact(2.0), rel=1e-14)
    e = pr.mass_edges_for_layer(x=(0.0, 2.0), cells=13, grading=3.0, mass=mass, mu_start=5.0)
    prof = pr.table_profile(e, cols, "x", x_left=0.0, phase_gamma=1.4)
    x = prof["x_edges"]
    assert x[0] == 0.0 and x[-1] == pytest.approx(2.0, rel=1e-14)
    np.testing.assert_allclose(m_exact(x), e - 5.0, rtol=1e-13, atol=1e-12)
    np.testing.assert_allclose(prof["V"] * np.diff(e), np.diff(x), rtol=1e-14)
    # mass averages against quadrature
    for i in (0, 6, 12):
        a, b = x[i], x[i + 1]
        dm = e[i + 1] - e[i]
        rho = lambda s: 1000 + 500 * s
        u = integrate.quad(lambda s: rho(s) * 10 * s, a, b)[0] / dm
        p = integrate.quad(lambda s: rho(s) * 1e5 * (1 + s), a, b)[0] / dm
        E = integrate.quad(lambda s: 1e5 * (1 + s) / 0.4 + rho(s) * 50 * s * s, a, b)[0] / dm
        assert prof["u"][i] == pytest.approx(u, rel=1e-13)
        assert prof["p_avg"][i] == pytest.approx(p, rel=1e-13)
        assert prof["E"][i] == pytest.approx(E, rel=1e-13)


def test_table_r_coordinate_exact():
    rn = np.array([100.0, 120.0, 150.0, 200.0])
    rho = np.array([2.0, 3.0, 2.5, 2.5])
    u = np.array([0.0, 50.0, -20.0, -20.0])
    p = np.array([1e5, 3e5, 2e5, 2e5])
    cols = dict(r=rn, rho=rho, u=u, p=p)
    rho_ref = 2.0
    e = pr.mass_edges_for_layer(r=(110.0, 200.0), cells=9, grading=0.5, rho_ref=rho_ref)
    prof = pr.table_profile(e, cols, "r", rho_ref=rho_ref, x_left=-1.0, phase_gamma=1.4)
    f = lambda arr, m: np.interp(m / rho_ref, rn, arr)
    for i in range(9):
        a, b = e[i], e[i + 1]
        kw = dict(epsrel=2e-14, epsabs=0, points=[q * rho_ref for q in rn if a < q * rho_ref < b] or None)
        V = integrate.quad(lambda m: 1 / f(rho, m), a, b, **kw)[0] / (b - a)
        E = integrate.quad(lambda m: f(p, m) / (0.4 * f(rho, m)) + 0.5 * f(u, m) ** 2, a, b, **kw)[0] / (b - a)
        uu = integrate.quad(lambda m: f(u, m), a, b, **{**kw, "epsabs": 1e-10})[0] / (b - a)
        assert prof["V"][i] == pytest.approx(V, rel=1e-13)
        assert prof["E"][i] == pytest.approx(E, rel=1e-13)
        assert prof["u"][i] == pytest.approx(uu, rel=1e-12, abs=1e-11)
    # constant tail: exact uniform state
    assert prof["V"][-1] == pytest.approx(1 / 2.5, rel=1e-15)
    assert e[-2] > 150.0 * rho_ref
    assert prof["E"][-1] == pytest.approx(2e5 / (0.4 * 2.5) + 200.0, rel=1e-15)
    np.testing.assert_allclose(np.diff(prof["x_edges"]), prof["V"] * np.diff(e), rtol=1e-14)
    assert prof["x_edges"][0] == -1.0


def test_table_uncovered_raises():
    cols = dict(x=[0.0, 1.0], rho=[1.0, 1.0], u=[0, 0], p=[1, 1])
    with pytest.raises(ValueError):
        pr.table_profile([0.0, 0.5, 2.0], cols, "x", x_left=0.0)
    with pytest.raises(ValueError):
        pr.table_profile([0.0, 0.5, 2.0], dict(r=[0.0, 1.0], rho=[1, 1], u=[0, 0], p=[1, 1]), "r")


@pytest.mark.parametrize("cells, grading", [(10, 5.0), (40, 0.1), (3, 1.0), (100, 1.0 + 1e-12)])
def test_mass_edges_grading(cells, grading):
    e = pr.mass_edges_for_layer(r=(160.0, 1720.0), cells=cells, grading=grading, rho_ref=1.0)
    w = np.diff(e)
    assert e.size == cells + 1
    assert e[0] == 160.0 and e[-1] == 1720.0
    assert w[-1] / w[0] == pytest.approx(grading, rel=1e-12)
    q = w[1:] / w[:-1]
    np.testing.assert_allclose(q, q[0], rtol=1e-10)
