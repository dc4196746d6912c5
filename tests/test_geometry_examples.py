"""The examples of issue 19, coarse: the spherical underwater explosion against Cole's
similitude (examples/underwater_explosion_spherical.toml, examples/cole_comparison.py) and
the pressurised cylindrical steel shell (examples/cylindrical_shell.toml)."""

from __future__ import annotations

import functools
import importlib.util
import math
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

from emuscl.deck import load_deck
from emuscl.simulation import Simulation

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
TNT_SPECIFIC_ENERGY = 4.184e6  # J/kg, the TNT equivalent


@functools.cache
def _cole():
    """examples/cole_comparison.py as a module (registered: it defines dataclasses)."""
    spec = importlib.util.spec_from_file_location("emuscl_example_cole_comparison",
                                                  EXAMPLES / "cole_comparison.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def _run(name, overrides):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        problem = load_deck(EXAMPLES / name, overrides)
    sim = Simulation(problem)
    return problem, sim, sim.run(None, progress=False)


# A quarter of the deck's cells (4 cm in the water), to 2.2 ms: the probes to 3 m.
UNDEX_COARSE = {"layers[0].cells": 5, "layers[1].cells": 150, "run.t_end": 2.2e-3}
REACHED_RADIUS = 3.1  # m, the probes the shock has passed by 2.2 ms
# A quarter of the deck's cells (1 mm in the steel), to 100 us: over one and a half ring
# periods.
SHELL_COARSE = {"layers[0].cells": 12, "layers[1].cells": 10, "run.t_end": 1.0e-4}


@pytest.fixture(scope="module")
def undex():
    return _run("underwater_explosion_spherical.toml", UNDEX_COARSE)


@pytest.fixture(scope="module")
def shell():
    return _run("cylindrical_shell.toml", SHELL_COARSE)


def test_the_charge_is_one_kg_of_tnt_with_its_tnt_equivalent_energy():
    cole = _cole()
    problem = load_deck(EXAMPLES / "underwater_explosion_spherical.toml")
    charge = cole.charge_of(problem)
    assert problem.geometry == "spherical"
    assert charge.mass == pytest.approx(1.0, rel=1e-4)
    assert charge.energy == pytest.approx(TNT_SPECIFIC_ENERGY, rel=1e-5)
    assert charge.mass * charge.energy == pytest.approx(4.184e6, rel=1e-4)  # W e, J


def test_the_peak_pressures_follow_coles_similitude_coarsely(undex):
    problem, _, ds = undex
    cole = _cole()
    charge = cole.charge_of(problem)
    peaks = [p for p in cole.probe_peaks(ds, problem) if p.radius < REACHED_RADIUS]
    radii = np.array([p.radius for p in peaks])
    p_max = np.array([p.p_max for p in peaks])
    assert radii.size == 4 and radii[0] == pytest.approx(1.0, abs=0.03)
    z = radii / charge.mass ** (1.0 / 3.0)
    ratio = p_max / cole.cole_peak(z)
    # below Cole's, by less than a factor 2.2: a 4 cm mesh smears the peak (-39 % at 1 m;
    # the deck's 1 cm mesh -12 %, 5 mm -3.5 %: docs/geometry_examples.md)
    assert np.all((ratio > 0.45) & (ratio < 1.0)), ratio
    assert np.all(np.diff(p_max) < 0.0)
    # the spherical decay: P ~ R^-1.13 (acoustics R^-1; a planar wave would hardly decay)
    slope = np.polyfit(np.log(radii), np.log(p_max), 1)[0]
    assert -1.4 < slope < -0.95, slope


def test_the_shock_outruns_sound_near_the_charge(undex):
    problem, _, ds = undex
    cole = _cole()
    water_sound_speed = math.sqrt(7.15 * 3045.0 * 101325.0 / 1000.0)  # Tait (2.7), 1 atm
    peak = cole.probe_peaks(ds, problem)[0]
    acoustic = (peak.radius - problem.layers[0].x[1]) / water_sound_speed
    # GPa close in: the shock is supersonic there and arrives before the sound would
    assert 0.8 * acoustic < peak.t_peak < 0.97 * acoustic


GAS_SOUND_SPEED = math.sqrt(1.4 * 1.0e8 / 200.0)  # the deck's gas
STEEL_LONGITUDINAL_SPEED = math.sqrt((222.5e9 + 4.0 / 3.0 * 85.3e9) / 7800.0)
WALL, BORE = 0.01, 0.05


def test_the_outer_face_jumps_to_twice_the_particle_velocity_of_the_stress_wave(shell):
    problem, _, ds = shell
    assert problem.geometry == "cylindrical"
    t, u = ds.t_step.values, ds.probe_outer_u.values
    transit = WALL / STEEL_LONGITUDINAL_SPEED
    assert np.all(np.abs(u[t < 0.5 * transit]) < 0.01)
    # ~100 MPa into steel at rest: u_p = p / (rho c_L); the free face doubles it, and the
    # wave diverging from r = a to b keeps (a / b)^(1/2) of its amplitude
    doubled = 2.0 * 1.0e8 / (7800.0 * STEEL_LONGITUDINAL_SPEED)
    diverged = doubled * math.sqrt(BORE / (BORE + WALL))
    assert u[t < 2.0 * transit].max() == pytest.approx(diverged, rel=0.06)


def test_the_shell_rings_back_in_its_breathing_period(shell):
    _, _, ds = shell
    t, u, x = ds.t_step.values, ds.probe_outer_u.values, ds.probe_outer_x.values
    # a ring, not a plate: the hoop stress stops the wall and pulls it back within the
    # breathing period 2 pi a_m / c_p = 60 us, where a plane plate would fly off
    first = np.argmax(np.where(t < 6.0e-5, x, -np.inf))
    assert 2.5e-5 < t[first] < 3.5e-5
    assert np.any(u[(t > 3.5e-5) & (t < 5.5e-5)] < -5.0)
    back = np.argmin(np.where((t > 3.5e-5) & (t < 9.0e-5), x, np.inf))
    assert 5.5e-5 < t[back] < 6.5e-5 and x[back] - 0.06 < 0.2 * (x[first] - 0.06)


def test_the_gas_release_wave_reaches_the_axis(shell):
    _, _, ds = shell
    t, p = ds.t_step.values, ds.probe_axis_p.values
    arrival = BORE / GAS_SOUND_SPEED
    assert np.all(np.abs(p[t < 0.8 * arrival] - 1.0e8) < 1.0e4)
    assert p[t < 1.4 * arrival].min() < 0.95e8
    bore = ds.probe_bore_p.values
    assert 0.99e8 < np.median(bore[t < 2.0e-6]) < 1.0e8  # gas on steel: just below 100 MPa
