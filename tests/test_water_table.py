"""A water ``table`` profile with rho, u and p columns (as other codes export them): the
columns are accepted when rho and p agree with the Tait equation (2.7) to
WATER_AGREEMENT (relative, in rho), p kept; otherwise the deck is refused at the row."""

from __future__ import annotations

import subprocess
import sys
import warnings

import numpy as np
import pytest

from emuscl.deck import parse_deck
from emuscl.errors import BAD_INPUT, InputError, InputWarning
from emuscl.materials import LIBRARY
from emuscl.states import WATER_AGREEMENT, resolve_state

WATER = LIBRARY["water"]

DECK = """\
[run]
t_end = 1e-6

[[layers]]
material = "water"
x = [0.0, 1.0]
cells = 10
profile = { kind = "table", file = "water.csv" }
"""


def tait_rho(p):
    """rho(p) of (2.7), written out independently of the kernels."""
    return WATER.rho_a * (1.0 + (p - WATER.p_a) / (WATER.p_a * WATER.k)) ** (1.0 / WATER.alpha)


PRESSURES = np.array([1.0e5, 2.0e8, 1.0e9])


def _write(tmp_path, rho):
    lines = ["x,rho,u,p"] + [f"{float(x)!r},{float(r)!r},0.0,{float(p)!r}" for x, r, p in
                              zip((0.0, 0.5, 1.0), rho, PRESSURES)]
    (tmp_path / "water.csv").write_text("\n".join(lines) + "\n")


def _parse(tmp_path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", InputWarning)
        return parse_deck(DECK, "deck.toml", tmp_path)


def test_agreeing_rho_and_p_columns_are_accepted_and_p_is_kept(tmp_path):
    rho = tait_rho(PRESSURES) * (1.0 + np.array([0.0, 0.9, -0.9]) * WATER_AGREEMENT)
    _write(tmp_path, rho)
    profile = _parse(tmp_path).layers[0].profile
    np.testing.assert_array_equal(profile.p, PRESSURES)
    np.testing.assert_allclose(profile.rho, tait_rho(PRESSURES), rtol=1e-13)
    # the same table with p alone resolves to the same states
    (tmp_path / "water.csv").write_text("x,u,p\n" + "".join(
        f"{float(x)!r},0.0,{float(p)!r}\n" for x, p in zip((0.0, 0.5, 1.0), PRESSURES)))
    alone = _parse(tmp_path).layers[0].profile
    np.testing.assert_array_equal(alone.rho, profile.rho)


def test_disagreeing_row_is_refused_with_its_number(tmp_path):
    rho = tait_rho(PRESSURES) * (1.0 + np.array([0.0, 0.0, 3.0]) * WATER_AGREEMENT)
    _write(tmp_path, rho)
    with pytest.raises(InputError) as info:
        _parse(tmp_path)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith("deck.toml: ")
    assert "'water.csv' data row 3" in message and "disagree" in message


def test_cli_refuses_a_disagreeing_table_with_exit_2_and_one_line(tmp_path):
    rho = tait_rho(PRESSURES) * (1.0 + np.array([0.0, 1e-3, 0.0]))
    _write(tmp_path, rho)
    (tmp_path / "deck.toml").write_text(DECK)
    result = subprocess.run([sys.executable, "-m", "emuscl", "deck", "--check", "deck.toml"],
                            capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert result.returncode == BAD_INPUT == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert "deck.toml" in lines[0] and "water.csv" in lines[0] and "data row 2" in lines[0]


def test_one_rule_for_deck_states_and_riemann_inputs():
    """A uniform water state (the deck's and solve()'s) follows the same rule."""
    p = 5.0e8
    good = resolve_state(WATER, tait_rho(p) * (1 + 0.5 * WATER_AGREEMENT), 0.0, p)
    assert good.p == p and good.rho == pytest.approx(tait_rho(p), rel=1e-13)
    with pytest.raises(ValueError, match="disagree"):
        resolve_state(WATER, tait_rho(p) * (1 + 2 * WATER_AGREEMENT), 0.0, p)
