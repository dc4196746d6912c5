"""The exact solutions of the geometry verification: Noh's implosion and the Sedov-Taylor
blast wave (emuscl.verify.exact_noh, emuscl.verify.exact_sedov), against published values
and against conservation laws they must satisfy."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from emuscl.verify.exact_noh import NohSolution
from emuscl.verify.exact_pulse import AcousticPulse
from emuscl.verify.exact_sedov import SedovSolution

GAMMA_53 = 5.0 / 3.0


@pytest.mark.parametrize("geometry, plateau, pressure", [
    ("planar", 4.0, 4.0 / 3.0), ("cylindrical", 16.0, 16.0 / 3.0),
    ("spherical", 64.0, 64.0 / 3.0)])
def test_noh_published_plateau(geometry, plateau, pressure):
    noh = NohSolution(geometry, GAMMA_53)
    assert noh.shock_speed == pytest.approx(1.0 / 3.0)
    assert noh.shocked_density == pytest.approx(plateau)
    assert noh.shocked_pressure == pytest.approx(pressure)
    prof = noh.profiles([0.1, 0.19, 0.21, 0.5], 0.6)
    assert prof["rho"][:2] == pytest.approx([plateau, plateau])
    assert prof["u"] == pytest.approx([0.0, 0.0, -1.0, -1.0])
    n = noh.n
    assert prof["rho"][3] == pytest.approx((1.0 + 0.6 / 0.5) ** n)
    assert prof["e"][0] == pytest.approx(0.5)  # all the kinetic energy is heat


@pytest.mark.parametrize("geometry", ["planar", "cylindrical", "spherical"])
@pytest.mark.parametrize("gamma", [1.4, GAMMA_53, 3.0])
def test_noh_rankine_hugoniot_and_mass(geometry, gamma):
    """The shocked state satisfies the jump conditions across the moving shock, and the
    mass inside r = 1 at t equals the mass that started inside 1 + |u0| t."""
    noh = NohSolution(geometry, gamma, rho0=2.0, u0=-3.0)
    t = 0.2  # the shock at (gamma - 1) 0.3 < 1
    r_s = noh.shock_radius(t)
    rho1 = float(noh.preshock_density(r_s, t))
    rho2, p2, d, u1 = noh.shocked_density, noh.shocked_pressure, noh.shock_speed, noh.u0
    assert rho1 * (u1 - d) == pytest.approx(rho2 * (0.0 - d))  # mass
    assert rho1 * (u1 - d) ** 2 == pytest.approx(rho2 * d ** 2 + p2)  # momentum
    n = noh.n

    def rho_r(r):
        return float(noh.profiles([r], t)["rho"][0]) * r ** n

    inside = quad(rho_r, 0.0, r_s)[0] + quad(rho_r, r_s, 1.0)[0]
    assert inside == pytest.approx(2.0 * (1.0 + 3.0 * t) ** (n + 1) / (n + 1), rel=1e-8)


@pytest.mark.parametrize("gamma, alpha, xi0", [(1.4, 0.851, 1.0328), (GAMMA_53, 0.4936, 1.1517)])
def test_sedov_spherical_published_constants(gamma, alpha, xi0):
    """Taylor (1950) / Kamm & Timmes (2007): spherical gamma = 1.4, alpha = 0.851,
    xi0 = 1.0328; gamma = 5/3, xi0 = 1.1517 (the issue's 'xi0 ~ 1.15' is this case's)."""
    s = SedovSolution("spherical", gamma)
    assert s.alpha == pytest.approx(alpha, abs=5e-4)
    assert s.xi0 == pytest.approx(xi0, abs=1e-4)


def test_sedov_cylindrical_published_alpha():
    """Kamm & Timmes (2007): cylindrical gamma = 1.4, alpha = 0.9840."""
    assert SedovSolution("cylindrical", 1.4).alpha == pytest.approx(0.9840, abs=2e-4)


@pytest.mark.parametrize("geometry", ["planar", "cylindrical", "spherical"])
@pytest.mark.parametrize("gamma", [1.2, 1.4, GAMMA_53])
def test_sedov_profile_holds_the_swept_mass(geometry, gamma):
    """All the gas the shock swept sits behind it: integral g lambda^(k-1) = 1/k."""
    s = SedovSolution(geometry, gamma)
    k = s.k
    mass = quad(lambda lam: float(s.similarity(lam)[1]) * lam ** (k - 1), 0.0, 1.0,
                limit=200)[0]
    assert mass == pytest.approx(1.0 / k, rel=1e-7)


def test_sedov_profile_at_the_shock_and_the_centre():
    s = SedovSolution("spherical", 1.4)
    energy, rho0, t = 2.0, 3.0, 0.5
    radius = s.shock_radius(t, energy, rho0)
    assert radius == pytest.approx(s.xi0 * (energy * t * t / rho0) ** 0.2)
    behind = s.profiles([radius * (1 - 1e-12)], t, energy, rho0)
    jump = s.post_shock(t, energy, rho0)
    for q in ("rho", "u", "p"):
        assert behind[q][0] == pytest.approx(jump[q], rel=1e-9)
    assert jump["rho"] == pytest.approx(6.0 * rho0)
    assert jump["p"] == pytest.approx(2.0 / 2.4 * rho0 * s.shock_speed(t, energy, rho0) ** 2)
    outside = s.profiles([1.01 * radius], t, energy, rho0)
    assert (outside["rho"][0], outside["u"][0], outside["p"][0]) == (rho0, 0.0, 0.0)
    # Taylor (1950): the centre's pressure is 0.37 of the shock's, its density vanishes
    # like lambda^(3/(gamma-1)), its velocity like lambda/gamma.
    assert s.centre_pressure_ratio == pytest.approx(0.3655, abs=5e-4)
    f, g, h = s.similarity(np.array([1e-3, 2e-3]))
    assert math.log(g[1] / g[0]) / math.log(2.0) == pytest.approx(3.0 / 0.4, rel=1e-2)
    assert f[0] / 1e-3 == pytest.approx(1.0 / 1.4, rel=1e-3)


@pytest.mark.parametrize("geometry", ["planar", "cylindrical", "spherical"])
def test_sedov_energy_integral_matches_the_profiles(geometry):
    """The energy of the dimensional profiles over the blast equals E."""
    s = SedovSolution(geometry, 1.4)
    energy, rho0, t = 1.7, 0.8, 0.3
    radius = s.shock_radius(t, energy, rho0)
    k = s.k
    measure = {1: 2.0, 2: 2.0 * math.pi, 3: 4.0 * math.pi}[k]

    def density(r):
        prof = s.profiles([r], t, energy, rho0)
        return (0.5 * prof["rho"][0] * prof["u"][0] ** 2 + prof["p"][0] / 0.4) * r ** (k - 1)

    total = measure * quad(density, 0.0, radius, limit=200)[0]
    assert total == pytest.approx(energy, rel=1e-6)


@pytest.mark.parametrize("geometry", ["planar", "spherical"])
def test_acoustic_pulse_solves_linear_acoustics(geometry):
    """The pulse starts at rest with p' = A b(r - r0) and satisfies rho0 u_t = -p'_r,
    p'_t = -rho0 c² r^-n (r^n u)_r (central differences), through the centre."""
    pulse = AcousticPulse(geometry, rho0=1.3, c=1.7, amplitude=1.0)
    n = 2 if geometry == "spherical" else 0
    r = np.linspace(0.05, 1.0, 40)
    start = pulse.state(r, 0.0)
    bump = np.where(np.abs(r - 0.4) < 0.2, (1.0 - ((r - 0.4) / 0.2) ** 2) ** 6, 0.0)
    assert np.allclose(start["p"], bump, atol=1e-13)
    assert np.allclose(start["u"], 0.0, atol=1e-13)
    h = 1e-5
    for t in (0.1, 0.4 / 1.7, 0.7 / 1.7):  # converging, at the centre, diverging
        s = pulse.state(r, t)
        dt = {k: (pulse.state(r, t + h)[k] - pulse.state(r, t - h)[k]) / (2 * h) for k in s}
        dr = {k: (pulse.state(r + h, t)[k] - pulse.state(r - h, t)[k]) / (2 * h) for k in s}
        assert np.allclose(1.3 * dt["u"], -dr["p"], atol=1e-5)
        assert np.allclose(dt["p"], -1.3 * 1.7 ** 2 * (dr["u"] + n * s["u"] / r), atol=1e-4)
        assert np.max(np.abs(s["p"])) > 0.1


def test_spherical_pulse_is_regular_at_the_centre():
    pulse = AcousticPulse("spherical", amplitude=1.0)
    t = 0.4  # the pulse's centre reaches r = 0
    small = pulse.state(np.array([1e-4, 2e-4]), t)
    assert abs(small["u"][0]) < 1e-2 and small["u"][1] == pytest.approx(2 * small["u"][0],
                                                                         rel=1e-2)
    assert small["p"][0] == pytest.approx(small["p"][1], rel=1e-3)
    averages = pulse.cell_averages(np.linspace(0.0, 1.0, 201), t)
    assert np.all(np.isfinite(averages["p"])) and np.all(np.isfinite(averages["u"]))
