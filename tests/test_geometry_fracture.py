"""Spall (Tuler-Butcher fracture) and the unbonded contact off the planar case.

A 5 mm steel shell moving outward at 350 m/s strikes a 10 mm steel shell at rest (the
flyer-plate example, examples/flyer_plate_spall.toml, wrapped around a centre): the
target spalls a flyer thickness below its free face, by Tuler-Butcher damage. Two
independent expectations: far from the centre (R = 50 m, thickness/R = 3e-4) the shells
are plates and the onset is the planar one; at R = 0.5 m the diverging wave's tension
builds later than in the plate, the more so the stronger the divergence (spherical n = 2
later than cylindrical n = 1)."""

from __future__ import annotations

import pytest

import emuscl
from emuscl.simulation import Simulation

EVENT_OPEN = 1
CAUSE_TULER_BUTCHER = 1
FLYER_CELLS = 40
TARGET_CELLS = 80
FREE_FACE_NODE = FLYER_CELLS + TARGET_CELLS
SPALL_NODE = FREE_FACE_NODE - FLYER_CELLS  # a flyer thickness (5 mm, equal cells) below it


def _shells(geometry, r0):
    return emuscl.Deck.from_dict({
        "title": "shell spall", "run": {"t_end": 4.2e-6, "cfl": 0.9, "geometry": geometry},
        "boundary": {"left": {"type": "vacuum"}, "right": {"type": "vacuum"}},
        "layers": [
            {"material": "steel", "x": [r0, r0 + 0.005], "cells": FLYER_CELLS,
             "state": {"rho": 7800.01, "u": 350.0, "p": 101325.0}},
            {"material": "steel", "x": [r0 + 0.005, r0 + 0.015], "cells": TARGET_CELLS,
             "bond": "unbonded", "state": {"rho": 7800.01, "u": 0.0, "p": 101325.0}}]})


def _spall_onset(geometry, r0):
    """(time, node, cause) of the first opening inside the target."""
    sim = Simulation(_shells(geometry, r0))
    sim.run(None, progress=False)
    inside = [(t, node, cause) for t, node, kind, cause in sim.events
              if kind == EVENT_OPEN and FLYER_CELLS < node < FLYER_CELLS + TARGET_CELLS]
    assert inside, f"{geometry}: the target did not spall"
    return inside[0]


@pytest.fixture(scope="module")
def planar_onset():
    return _spall_onset("planar", 0.0)


@pytest.mark.parametrize("geometry", ["cylindrical", "spherical"])
def test_far_from_the_centre_shells_spall_as_plates(geometry, planar_onset):
    t_plane, node_plane, cause_plane = planar_onset
    t, node, cause = _spall_onset(geometry, 50.0)
    assert cause == cause_plane == CAUSE_TULER_BUTCHER
    assert node == node_plane and abs(node - SPALL_NODE) <= 2
    assert abs(t / t_plane - 1.0) < 1e-4


def test_divergence_delays_the_spall(planar_onset):
    t_plane = planar_onset[0]
    t_cyl, node_cyl, cause_cyl = _spall_onset("cylindrical", 0.5)
    t_sph, node_sph, cause_sph = _spall_onset("spherical", 0.5)
    assert cause_cyl == cause_sph == CAUSE_TULER_BUTCHER
    assert abs(node_cyl - SPALL_NODE) <= 2 and abs(node_sph - SPALL_NODE) <= 2
    assert t_plane < t_cyl < t_sph < 1.03 * t_plane
