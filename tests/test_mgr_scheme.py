"""The scheme's Mie-Grueneisen pieces outside the Riemann solver: the cell update with
energy, the faces on the cell's own curve, the threshold volume of (5.9), the grid build,
the sound speed, the output energy, and the deck's states."""

import math
import re
import textwrap

import numpy as np
import pytest

from emuscl import eos
from emuscl import materials as mats
from emuscl import mie_gruneisen as mg
from emuscl.deck import parse_deck
from emuscl.errors import InputError
from emuscl.scheme import grid as gr
from emuscl.scheme.diagnostics import cell_output
from emuscl.scheme.fracture import threshold_volume
from emuscl.scheme.mgcurve import curve_state, limit_volume
from emuscl.scheme.step import cell_faces
from emuscl.scheme.update import update_cells
from emuscl.states import StateError, resolve_state

AL = mats.MieGruneisen(rho0=2700.0, c0=5200.0, s1=1.5, gamma0=2.0, G=24.8e9, Y=0.30e9,
                       p_v=-1e9)


def _params():
    return mats.pack([AL])


def _state(mu, tau=0.0, e=1.0e4):
    """(V, P, tau) of an Al state at compression mu with energy e."""
    params = _params()
    V = 1.0 / (AL.rho0 * (1.0 + mu))
    P = mg.stress(params, 0, V, e, tau)
    return V, P, tau


@pytest.mark.parametrize("mu, tau", [(0.0, 0.0), (0.02, 0.1e9), (0.1, -0.15e9),
                                     (-0.01, 0.15e9)])
@pytest.mark.parametrize("dp", [1e5, -1e5, 1e7, -1e7])
def test_face_is_on_the_elastic_tangent(mu, tau, dp):
    """A small stress change moves V along the elastic tangent of the state: V - V_f =
    dP/C^2 to second order in dP (C^2 the elastic Lagrangian speed squared), and tau
    follows Hooke's law (5.4a) clipped at yield."""
    params = _params()
    V, P, tau = _state(mu, tau)
    e = mg.state_energy(params, 0, V, P, tau)
    c2 = mg.elastic_lagrangian_c2(params, 0, V, e, P)
    V_f, tau_f = curve_state(params, 0, V, P, tau, P + dp)
    half_y = 0.5 * AL.Y
    expected_tau = min(max(tau - AL.G * math.log(V_f / V), -half_y), half_y)
    assert tau_f == pytest.approx(expected_tau, rel=1e-12, abs=1e-3)
    if abs(expected_tau) < half_y:
        assert (V - V_f) * c2 == pytest.approx(dp, rel=1e-3 * abs(dp) / 1e7 + 1e-6)


def test_face_stress_is_the_target_on_the_chord():
    """The face state's stress, evaluated from its own (V_f, e_f, tau_f) with the chord
    energy e_f = e_s - (P_s + P_f)/2 (V_f - V_s), is the target (also past yield)."""
    params = _params()
    V, P, tau = _state(0.01, 0.1e9)
    e = mg.state_energy(params, 0, V, P, tau)
    for target in (P + 2e9, P - 1.5e9, P + 10e9):
        V_f, tau_f = curve_state(params, 0, V, P, tau, target)
        e_f = e - 0.5 * (P + target) * (V_f - V)
        assert mg.stress(params, 0, V_f, e_f, tau_f) == pytest.approx(target, rel=1e-11)
    assert curve_state(params, 0, V, P, tau, P + 10e9)[1] == 0.5 * AL.Y


def test_face_stays_inside_the_hugoniot_limit():
    """Any compression target lies inside the limit (the cold curve diverges there); a
    tension no state of the curve reaches gives nan."""
    params = _params()
    V, P, tau = _state(0.0)
    v_min = limit_volume(params, 0)
    assert v_min == pytest.approx(1.0 / (AL.rho0 * (1.0 + 2.0)))
    V_f, tau_f = curve_state(params, 0, V, P, tau, 1e13)
    assert v_min < V_f < V
    V_f, tau_f = curve_state(params, 0, V, P, tau, -1e12)
    assert math.isnan(V_f) and math.isnan(tau_f)


def test_cell_faces_zero_slopes_when_a_face_leaves_the_eos():
    """A slope that would put a face past the Hugoniot limit falls back to zero slopes."""
    params = _params()
    V, P, tau = _state(0.0)
    cell_f = np.zeros((gr.N_CELL_F, 1))
    cell_i = np.zeros((gr.N_CELL_I, 1), dtype=np.int64)
    faces = np.zeros((gr.N_FACE_ROWS, 1))
    cell_f[gr.C_V, 0], cell_f[gr.C_P, 0], cell_f[gr.C_TAU, 0] = V, P, tau
    cell_f[gr.C_SP, 0], cell_f[gr.C_SU, 0] = 2e15, 10.0
    cell_faces(params, cell_f, cell_i, faces, 0, False)
    assert cell_f[gr.C_SP, 0] == 0.0 and cell_f[gr.C_SU, 0] == 0.0
    assert faces[gr.F_VL, 0] == V and faces[gr.F_PR, 0] == P
    cell_f[gr.C_SP, 0] = 1e8
    cell_faces(params, cell_f, cell_i, faces, 0, False)
    assert faces[gr.F_PR, 0] == P + 5e7 and faces[gr.F_VR, 0] < V < faces[gr.F_VL, 0]
    assert faces[gr.F_TR, 0] > tau > faces[gr.F_TL, 0]


def test_threshold_volume_reaches_p_v():
    params = _params()
    V, P, tau = _state(0.01, 0.05e9)
    v_v = threshold_volume(params, 0, V, P, tau)
    v_f, tau_f = curve_state(params, 0, V, P, tau, AL.p_v)
    assert v_v == v_f and v_v > V


def test_update_carries_energy_and_hooke():
    """The cell update: tau from Hooke clipped, P = p(V, E - u^2/2) + 4/3 tau."""
    params = _params()
    V, P, tau = _state(0.01, 0.0)
    e = mg.state_energy(params, 0, V, P, tau)
    u = 50.0
    V_new = V * (1.0 - 1e-4)
    E_new = e + 0.5 * u * u + 3.0
    P_new, tau_new = eos.cell_pressure(params, 0, V, tau, V_new, u, E_new)
    assert tau_new == pytest.approx(-AL.G * math.log(V_new / V), rel=1e-14)
    assert P_new == pytest.approx(mg.stress(params, 0, V_new, e + 3.0, tau_new), rel=1e-14)
    P_far, tau_far = eos.cell_pressure(params, 0, V, tau, V * 0.8, u, E_new)
    assert tau_far == 0.5 * AL.Y


def test_update_past_the_hugoniot_limit_fails_the_step():
    """A cell compressed past the Hugoniot limit is a numerical failure of the step
    (STEP_NONFINITE, the cell reported), never a nan in the state."""
    params = _params()
    V, P, tau = _state(0.0)
    grid = gr.build_grid(params, np.zeros(1, dtype=np.int64), np.zeros(1, dtype=np.int64),
                         np.array([1.0]), np.array([V]), np.array([0.0]), None, np.array([P]),
                         0.0, [gr.BC_WALL, gr.BC_WALL], [[0.0, 0.0]], [[0.0, 0.0]])
    node_f = grid.node_f
    node_f[gr.N_AVG_U_PLUS, 0] = 1.0
    node_f[gr.N_AVG_U_MINUS, 1] = 0.0
    dt = 0.9 * V  # V_new = V - 0.9 V: mu = 9 > mu_max = 2
    diag = np.zeros(gr.N_FAILURE_SLOTS, dtype=np.int64)
    before = grid.cell_f.copy()
    status = update_cells(params, grid.cell_f, grid.cell_i, node_f, dt, diag, 0, 0)
    assert status == gr.STEP_NONFINITE
    assert diag[gr.D_INDEX] == 0 and diag[gr.D_WHAT] == gr.FAILED_CELL
    assert np.array_equal(grid.cell_f, before)


def test_grid_build_and_output_energy():
    """build_grid: C_TAU from the state, C_E = e + u^2/2 with e from the EOS; the output e
    of an MGR cell is E - u^2/2 and p the stress P."""
    params = _params()
    V, P, tau = _state(0.02, 0.1e9, e=5.0e4)
    u = 120.0
    grid = gr.build_grid(params, np.zeros(1, dtype=np.int64), np.zeros(1, dtype=np.int64),
                         np.array([1.0]), np.array([V]), np.array([u]), None, np.array([P]),
                         0.0, [gr.BC_WALL, gr.BC_WALL], [[0.0, 0.0]], [[0.0, 0.0]],
                         tau=np.array([tau]))
    assert grid.cell_f[gr.C_TAU, 0] == tau
    assert grid.cell_f[gr.C_E, 0] == pytest.approx(5.0e4 + 0.5 * u * u, rel=1e-10)
    out = [np.empty(1) for _ in range(6)]
    cell_output(params, grid.cell_f, grid.cell_i, grid.node_f, *out)
    x, rho, uu, p, e, tt = out
    assert e[0] == pytest.approx(5.0e4, rel=1e-9) and p[0] == P and tt[0] == tau


def test_sound_speed_of_an_mgr_state():
    params = _params()
    V, P, tau = _state(0.05, -0.1e9, e=2e4)
    c = eos.lagrangian_sound_speed(params, 0, V, P, tau)
    assert c * c == pytest.approx(mg.elastic_lagrangian_c2(params, 0, V, 2e4, P), rel=1e-9)
    assert eos.minimum_pressure(params, 0) == -AL.rho0 * AL.c0 ** 2 - 2.0 * AL.Y / 3.0


def test_states_of_an_mgr_solid():
    s = resolve_state(AL, 2800.0, 10.0, 3e9)
    assert s.tau == 0.0 and s.e == pytest.approx(
        mg.state_energy(mats.pack([AL]), 0, 1 / 2800.0, 3e9, 0.0))
    s = resolve_state(AL, 2800.0, 10.0, 3e9, tau=0.1e9)
    assert s.tau == 0.1e9
    with pytest.raises(StateError, match="yield surface") as err:
        resolve_state(AL, 2800.0, 10.0, 3e9, tau=0.2e9)
    assert err.value.key == "tau"
    with pytest.raises(StateError, match="Hugoniot limit") as err:
        resolve_state(AL, 2700.0 * 3.5, 0.0, 3e9)
    assert err.value.key == "rho"
    with pytest.raises(StateError, match="mie_gruneisen state only"):
        resolve_state(mats.LIBRARY["steel"], 7800.0, 0.0, 1e5, tau=0.0)


DECK = """
[run]
t_end = 1e-6

[materials.al]
model = "mie_gruneisen"
rho0 = 2700.0
c0 = 5200.0
s1 = 1.5
gamma0 = 2.0
G = 24.8e9
Y = 0.30e9
p_v = -1e9

[[layers]]
material = "al"
x = [0.0, 0.002]
cells = 10
state = {{ rho = 2700.0, u = 700.0, p = 0.0{tau} }}

[[layers]]
material = "{right}"
x = [0.002, 0.005]
cells = 10
state = {{ rho = 8930.0, u = 0.0, p = 0.0 }}
"""


def test_deck_with_mgr_materials(tmp_path):
    problem = parse_deck(DECK.format(tau="", right="copper"), "d.toml", tmp_path)
    assert problem.materials["al"].model == "mie_gruneisen"
    assert problem.layers[0].state.tau is None
    assert problem.materials["copper"].model == "mie_gruneisen"
    problem = parse_deck(DECK.format(tau=", tau = 1e8", right="copper"), "d.toml", tmp_path)
    assert problem.layers[0].state.tau == 1e8
    assert problem.layers[0].state.as_dict()["tau"] == 1e8


@pytest.mark.parametrize("tau, right, field", [
    (", tau = 2e8", "copper", "layers[0].state.tau"),
    ("", "stee", "layers[1].material"),
])
def test_deck_errors_name_the_field(tmp_path, tau, right, field):
    with pytest.raises(InputError, match=rf"d\.toml: {re.escape(field)}:"):
        parse_deck(DECK.format(tau=tau, right=right), "d.toml", tmp_path)


def test_deck_unknown_model_lists_mie_gruneisen(tmp_path):
    text = textwrap.dedent(DECK.format(tau="", right="copper")).replace(
        'model = "mie_gruneisen"', 'model = "mie"')
    with pytest.raises(InputError, match="'mie_gruneisen'"):
        parse_deck(text, "d.toml", tmp_path)


def test_tau_on_another_phase_is_refused(tmp_path):
    text = DECK.format(tau="", right="steel").replace(
        "u = 0.0, p = 0.0 }", "u = 0.0, p = 1e5, tau = 0.0 }")
    with pytest.raises(InputError, match=r"layers\[1\]\.state\.tau: tau is a key"):
        parse_deck(text, "d.toml", tmp_path)



@pytest.mark.parametrize("name", ["copper_symmetric_impact", "pyko_test1_al_cu",
                                  "pyko_test9_spall"])
def test_mgr_examples_load(name):
    """The MGR example decks validate, and their materials are Mie-Grueneisen solids."""
    from pathlib import Path

    from emuscl.deck import load_deck

    deck = Path(__file__).resolve().parents[1] / "examples" / f"{name}.toml"
    problem = load_deck(deck)
    assert {m.model for m in problem.materials.values()} == {"mie_gruneisen"}


def test_library_mgr_materials_validate():
    names = ["al6061", "copper", "tantalum", "ss304", "tungsten", "ti6al4v", "pmma", "lif"]
    for name in names:
        material = mats.LIBRARY[name]
        assert material.model == "mie_gruneisen" and material.source
        material.validate()
        assert material.p_v < 0.0 and material.G > 0.0 and material.Y > 0.0
