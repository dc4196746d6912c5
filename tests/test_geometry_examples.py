"""The examples of issue 19, coarse: the spherical underwater explosion against Cole's
similitude (examples/underwater_explosion_spherical.toml, examples/cole_comparison.py) and
the pressurised cylindrical steel shell (examples/cylindrical_shell.toml)."""

from __future__ import annotations

import importlib.util
import math
import warnings
from pathlib import Path

import numpy as np
import pytest

from emuscl.deck import load_deck
from emuscl.simulation import Simulation

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
TNT_SPECIFIC_ENERGY = 4.184e6  # J/kg, the TNT equivalent


def _cole():
    spec = importlib.util.spec_from_file_location("cole_comparison",
                                                  EXAMPLES / "cole_comparison.py")
    module = importlib.util.module_from_spec(spec)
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
# A quarter of the deck's cells (1 mm in the steel), to 150 us: two and a half ring periods.
SHELL_COARSE = {"layers[0].cells": 12, "layers[1].cells": 10, "run.t_end": 1.5e-4}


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
    peaks = [p for p in cole.probe_peaks(ds, problem) if p.t_peak < problem.t_end * 0.95]
    radii = np.array([p.radius for p in peaks])
    p_max = np.array([p.p_max for p in peaks])
    assert radii.size >= 4 and radii[0] == pytest.approx(1.0, abs=0.03)
    z = radii / charge.mass ** (1.0 / 3.0)
    ratio = p_max / cole.cole_peak(z)
    # within a factor 1.5 of Cole's at every probe on the coarse mesh (the deck's mesh
    # and the docs' table: docs/geometry_examples.md)
    assert np.all((ratio > 1.0 / 1.5) & (ratio < 1.5)), ratio
    assert np.all(np.diff(p_max) < 0.0)
    # the spherical decay: P ~ R^-1.13 (acoustics R^-1; a planar wave would hardly decay)
    slope = np.polyfit(np.log(radii), np.log(p_max), 1)[0]
    assert -1.4 < slope < -0.95, slope


def test_the_shock_arrives_after_the_acoustic_time_from_the_charge(undex):
    problem, _, ds = undex
    cole = _cole()
    water_sound_speed = math.sqrt(7.15 * 3045.0 * 101325.0 / 1000.0)  # Tait (2.7), 1 atm
    charge_radius = problem.layers[0].x[1]
    for peak in cole.probe_peaks(ds, problem)[:2]:
        acoustic = (peak.radius - charge_radius) / water_sound_speed
        assert 0.9 * acoustic < peak.t_peak < 1.02 * acoustic  # a shock: a little faster


def test_the_shell_moves_out_when_the_stress_wave_arrives_and_rings_back(shell):
    problem, _, ds = shell
    assert problem.geometry == "cylindrical"
    t, u = ds.t_step.values, ds.probe_outer_u.values
    x = ds.probe_outer_x.values
    transit = 0.01 / 5900.0  # the wall's thickness at steel's longitudinal sound speed
    assert np.all(np.abs(u[t < 0.8 * transit]) < 1e-6)
    assert u[t < 3.0 * transit].max() > 10.0  # the shock's arrival throws the face outwards
    # a ring, not a plate: the hoop stress stops the wall and pulls it back within a
    # breathing period (2 pi a_m / c_p = 60 us), where a plane plate would fly off
    first = np.argmax(x[t < 6.0e-5])
    assert 2.0e-5 < t[first] < 4.5e-5
    assert x[t > 6.0e-5][:1] < x[first]
    assert np.any(u[(t > 2.0e-5) & (t < 6.0e-5)] < 0.0)


def test_the_bore_pressure_starts_at_the_gas_pressure_and_falls_as_it_expands(shell):
    _, _, ds = shell
    t, p = ds.t_step.values, ds.probe_bore_p.values
    early = t < 2.0e-6
    # the impact of 100 MPa gas on steel at rest: the interface pressure is just below it
    assert 0.9e8 < np.median(p[early]) < 1.0e8
    assert p[t > 1.0e-4].min() < 0.9e8
