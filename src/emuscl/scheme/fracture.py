"""Fracture and cavitation thresholds per node (2.11) and Tuler-Butcher damage (5.3b)."""

from __future__ import annotations

import math

from numba import njit

from ..eos import curve_of_state, curve_volume, lagrangian_sound_speed
from ..jit import INLINE, JIT
from ..materials import GAS, P_V, PHASE, SOLID, TB_K, TB_LAMBDA, TB_PF, WATER
from ..mie_gruneisen import is_mie_gruneisen
from .grid import C_DM, C_P, C_TAU, C_V, CI_ROW, NI_CRACKED, NI_TB, TB_CRACKED, TB_UNBONDED
from .mgcurve import threshold_volume_mg

#: Width of the contact band of a crack that has opened before, as a fraction of the
#: thinner of its two slabs: a gap narrower than this is a contact, not a vacuum (the
#: Riemann problem with the hold of :func:`contact_tension` decides whether the faces
#: press or separate).
CONTACT_FRACTION = 1e-2

#: Separation speed (m/s) that the closed faces of a crack that has opened before must
#: exceed to open again: such a node holds the tension that stops its two slabs
#: separating at this speed (:func:`contact_tension`).
CONTACT_HOLD_SPEED = 10.0


@njit(**INLINE)
def node_threshold(params, row_l, row_r, cracked):
    """p_v at a node between cells of rows ``row_l`` and ``row_r`` (2.11).

    Inside a solid phi p_vep with phi = 0 once the node has cracked; between two
    different solids the weaker (larger) threshold; solid-water and water-water: the
    water's (the larger); anything touching a gas: 0.
    """
    phase_l = int(params[row_l, PHASE])
    phase_r = int(params[row_r, PHASE])
    if phase_l == GAS or phase_r == GAS:
        return 0.0
    if phase_l == SOLID and phase_r == SOLID:
        if cracked:
            return 0.0
        return max(params[row_l, P_V], params[row_r, P_V])
    if phase_l == WATER and phase_r == WATER:
        return max(params[row_l, P_V], params[row_r, P_V])
    return params[row_r, P_V] if phase_r == WATER else params[row_l, P_V]


@njit(**INLINE)
def contact_band(params, cell_f, cell_i, node_i, i, eps):
    """The gap below which node i is treated as closed (Section 5: vacuums narrower than
    epsilon are ignored): ``eps``, except at an interior node of solids that has opened
    before (phi = 0 in (2.11)), where it is CONTACT_FRACTION of the thinner slab.

    A crack's faces that touch again under a stress wave separate and meet again at
    every tension and compression phase of the wave: gaps a small fraction of a cell
    wide, below what the scheme resolves in a step. Within the band the node's Riemann
    problem, with the threshold p_v = -:func:`contact_tension`, carries the contact
    (P* >= p_v, or separation) without a vacuum event and without cutting the step to a
    closing time (5.12).

    A node cracked by (5.3b) or an unbonded layer interface (``TB_CRACKED``,
    ``TB_UNBONDED``) that has not opened yet has no band: it opens as soon as its
    Riemann problem separates the faces at p_v = 0. Once an unbonded interface has
    opened it has the band too, but its closed faces hold no tension (p_v = 0, not
    :func:`contact_tension`): two plates in contact do not pull on each other."""
    if i <= 0 or i >= cell_f.shape[1] or node_i[NI_CRACKED, i] == 0:
        return eps
    if node_i[NI_TB, i] == TB_CRACKED or node_i[NI_TB, i] == TB_UNBONDED:  # not opened yet
        return eps
    row_l = cell_i[CI_ROW, i - 1]
    row_r = cell_i[CI_ROW, i]
    if int(params[row_l, PHASE]) != SOLID or int(params[row_r, PHASE]) != SOLID:
        return eps
    width = min(cell_f[C_V, i - 1] * cell_f[C_DM, i - 1], cell_f[C_V, i] * cell_f[C_DM, i])
    return max(eps, CONTACT_FRACTION * width)


@njit(**INLINE)
def contact_tension(params, cell_f, cell_i, i):
    """The tension (Pa, > 0) that the closed faces of a crack that has opened before hold
    at node i: CONTACT_HOLD_SPEED times the pair impedance C_l C_r/(C_l + C_r) of its two
    cells (Lagrangian sound speeds), the acoustic tension of two slabs pulled apart at
    that speed. The node's threshold while it is closed is minus this (a deviation from
    phi = 0 in (2.11), docs/theory.md "Crack chatter"): the fragments that meet again
    stay in contact unless they are pulled apart faster than CONTACT_HOLD_SPEED, so the
    scheme's ringing of one-cell fragments does not open and close them again and again.
    Its first opening (the fracture) and every open vacuum are unchanged."""
    row_l = cell_i[CI_ROW, i - 1]
    row_r = cell_i[CI_ROW, i]
    c_l = lagrangian_sound_speed(params, row_l, cell_f[C_V, i - 1], cell_f[C_P, i - 1],
                                 cell_f[C_TAU, i - 1])
    c_r = lagrangian_sound_speed(params, row_r, cell_f[C_V, i], cell_f[C_P, i],
                                 cell_f[C_TAU, i])
    return CONTACT_HOLD_SPEED * c_l * c_r / (c_l + c_r)


@njit(**JIT)
def damage_rate(params, row, pressure):
    """Integrand of the Tuler-Butcher criterion (2.10): ((p_f - min(p, p_f))/|p_f|)^lambda."""
    p_f = params[row, TB_PF]
    excess = p_f - min(pressure, p_f)
    if excess <= 0.0:
        return 0.0
    return (excess / abs(p_f)) ** params[row, TB_LAMBDA]


@njit(**JIT)
def has_fatigue(params, row_l, row_r):
    """Tuler-Butcher applies at interior nodes of one solid with a finite K."""
    return (row_l == row_r and int(params[row_l, PHASE]) == SOLID
            and math.isfinite(params[row_l, TB_K]))


@njit(**JIT)
def threshold_volume(params, row, V, P, tau):
    """V_v, the cell's specific volume at its threshold p_v along its own curve, for the
    density lower-bound limiter (5.9); inf for a gas (p_v = 0 is reached at V = inf).
    ``tau``: the shear of a Mie-Grueneisen cell (the others derive it from (V, P))."""
    phase = int(params[row, PHASE])
    if phase == GAS:
        return math.inf
    if is_mie_gruneisen(params, row):
        return threshold_volume_mg(params, row, V, P, tau, params[row, P_V])
    return curve_threshold_volume(V, curve_of_state(params, row, V, P), params[row, P_V] - P)


@njit(**JIT)
def curve_threshold_volume(V, curve, dp):
    """:func:`threshold_volume` of a solid or water cell (V, P) from its curve
    (:func:`emuscl.eos.curve_of_state`), dp = p_v - P."""
    volume = curve_volume(V, curve, dp)
    return math.inf if math.isnan(volume) else volume
