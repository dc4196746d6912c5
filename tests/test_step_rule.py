"""``[run] step_rule``: the paper's (5.10), dt <= cfl dr / (2 max W), or the Godunov rule,
dt <= cfl dr / max W (``emuscl.scheme.timestep``)."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

from emuscl import cli
from emuscl.deck import parse_deck
from emuscl.errors import BAD_INPUT, InputError, InputWarning
from emuscl.problem import GODUNOV_GAS_CFL, STEP_RULE_NAMES
from emuscl.scheme.driver import StepSettings, Workspace, advance_until
from emuscl.scheme.run import REC_DT
from emuscl.scheme.timestep import STEP_RULE_GODUNOV, STEP_RULE_PAPER, STEP_RULES, cfl_bound
from emuscl.simulation import CheckpointSchedule, Simulation
from emuscl.verify.norms import riemann_errors

from conftest import SOD_RUN_DECK, final_state


STEEL = """
title = "steel | steel, problem (I)"
[run]
t_end = 5.07e-4
cfl = 1.0
step_rule = "godunov"
[[layers]]
material = "steel"
x = [-5.0, 0.0]
cells = 5
state = { rho = 8046.83, u = -1000.0, p = 8.0e9 }
[[layers]]
material = "steel"
x = [0.0, 5.0]
cells = 5
state = { rho = 7755.74, u = 1000.0, p = -1.9e9 }
"""


def sod(rule: str | None = None, cfl: float = 0.9, half: int = 50, t_end: float = 0.2,
        overrides=None):
    line = "" if rule is None else f'step_rule = "{rule}"'
    text = SOD_RUN_DECK.format(t_end=t_end, cfl=cfl, run_lines=line, half=half)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", InputWarning)
        return parse_deck(text, "sod.toml", Path.cwd(), overrides=overrides)


def test_names_match_the_kernel_codes():
    assert tuple(STEP_RULES) == STEP_RULE_NAMES
    assert (STEP_RULES["paper"], STEP_RULES["godunov"]) == (STEP_RULE_PAPER, STEP_RULE_GODUNOV)
    assert cfl_bound(1.0, 0.8, STEP_RULE_GODUNOV, 2.0, 5.0) == 0.8 * 2.0 / 5.0
    assert cfl_bound(1.0, 0.8, STEP_RULE_PAPER, 2.0, 5.0) == 0.8 * 2.0 / (2.0 * 5.0)


def test_default_is_the_paper_rule_bitwise():
    absent, explicit = sod(None, t_end=0.05), sod("paper", t_end=0.05)
    assert absent.step_rule == "paper"
    a, b = final_state(absent), final_state(explicit)
    assert a[0] == b[0]
    assert np.array_equal(a[1], b[1]) and np.array_equal(a[2], b[2], equal_nan=True)


def test_godunov_at_cfl_c_is_the_paper_rule_at_2c():
    """Without the factor 2 of (5.10) the bound is the paper's at twice the cfl, bitwise."""
    paper = final_state(sod("paper", cfl=0.8, t_end=0.05))
    godunov = final_state(sod("godunov", cfl=0.4, t_end=0.05))
    other = final_state(sod("godunov", cfl=0.8, t_end=0.05))
    assert paper[0] == godunov[0]
    assert np.array_equal(paper[1], godunov[1])
    assert other[0].steps < paper[0].steps  # the rule reached the kernels


def test_dt_ratio_is_two_where_every_wave_speed_is_equal():
    """A uniform gas at rest: every W is rho c, so the first step of the Godunov rule is
    exactly twice the paper's at the same cfl."""
    dts = {}
    for rule in ("paper", "godunov"):
        text = SOD_RUN_DECK.format(t_end=0.2, cfl=0.7, run_lines="", half=20)
        uniform = parse_deck(text.replace("rho = 0.125, u = 0.0, p = 0.1",
                                          "rho = 1.0, u = 0.0, p = 1.0"), "uniform.toml", Path.cwd())
        sim = Simulation(uniform)
        work = Workspace(sim.grid)
        settings = StepSettings(cfl=0.7, order=2, vacuum_epsilon=uniform.vacuum_epsilon,
                                step_rule=STEP_RULES[rule])
        chunk = advance_until(sim.grid, work, 0.0, 1.0, settings, max_steps=1)
        assert chunk.steps == 1
        dts[rule] = work.steps[0, REC_DT]
    assert dts["godunov"] == 2.0 * dts["paper"]


def test_godunov_at_0_8_is_as_accurate_as_the_paper_rule_at_0_5():
    paper = riemann_errors(sod("paper", cfl=0.5, half=100), dataset=False)
    godunov = riemann_errors(sod("godunov", cfl=0.8, half=100), dataset=False)
    assert godunov["L1_rho"] <= 1.1 * paper["L1_rho"]
    assert godunov["steps"] < 0.7 * paper["steps"]


def test_override_and_with_run():
    assert sod(overrides={"run.step_rule": "godunov"}).step_rule == "godunov"
    assert sod().with_run(step_rule="godunov").step_rule == "godunov"
    with pytest.raises(InputError, match=r"run\.step_rule"):
        sod().with_run(step_rule="fast")
    with pytest.raises(InputError, match=r"run\.step_rule"):
        sod(overrides={"run.step_rule": "fast"})


def test_bad_value_exits_2_with_one_line(tmp_path, capsys):
    deck = tmp_path / "bad.toml"
    deck.write_text(SOD_RUN_DECK.format(t_end=0.2, cfl=0.9, run_lines='step_rule = "fast"', half=5))
    assert cli.main(["run", str(deck), "-o", str(tmp_path / "out.nc"), "--quiet"]) == BAD_INPUT
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "bad.toml" in err[0] and "step_rule" in err[0]
    assert not (tmp_path / "out.nc").exists()
    assert cli.main(["run", str(deck), "--step-rule", "fast"]) == BAD_INPUT
    assert "--step-rule: invalid choice: 'fast'" in capsys.readouterr().err


def test_godunov_above_0_8_warns_on_a_gas_deck_only():
    assert GODUNOV_GAS_CFL == 0.8
    with pytest.warns(InputWarning, match=r"run\.cfl: 0\.9 with step_rule = \"godunov\""):
        Simulation(sod("godunov", cfl=0.9, half=5))
    with warnings.catch_warnings():
        warnings.simplefilter("error", InputWarning)
        Simulation(sod("godunov", cfl=0.8, half=5))
        Simulation(sod("paper", cfl=1.0, half=5))
        warnings.filterwarnings("ignore", ".*put on the yield line", InputWarning)  # the deck's
        Simulation(parse_deck(STEEL, "steel.toml", Path.cwd()))


def test_resume_refuses_a_checkpoint_of_the_other_rule(tmp_path):
    problem = sod("paper", cfl=0.8, half=20)
    out = tmp_path / "run.nc"
    Simulation(problem).run(out, checkpoint_every=CheckpointSchedule(steps=5), max_steps=12)
    with pytest.raises(InputError, match="step rule"):
        Simulation(problem.with_run(step_rule="godunov")).run(out, resume=True)
    Simulation(problem).run(out, resume=True)  # the same rule resumes
