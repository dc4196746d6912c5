"""``[run] limiter``: van Leer's (5.8) as the paper prints it, or the adaptive bounds of a
gas cell (``emuscl.scheme.limiter``, docs/theory.md, "The adaptive limiter")."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

from emuscl import cli
from emuscl.deck import parse_deck
from emuscl.errors import BAD_INPUT, InputError, InputWarning
from emuscl.problem import LIMITER_NAMES
from emuscl.scheme.limiter import (
    LIMITER_ADAPTIVE, LIMITER_PAPER, LIMITERS, adaptive_bounds, bounded_van_leer,
)
from emuscl.scheme.timestep import STEP_RULES
from emuscl.simulation import CheckpointSchedule, Simulation
from emuscl.verify.norms import observed_orders, riemann_errors, smooth_errors

from conftest import SOD_RUN_DECK, final_state


STEEL = """
title = "steel | steel, problem (I)"
[run]
t_end = 5.07e-4
cfl = 1.0
{limiter}
[[layers]]
material = "steel"
x = [-5.0, 0.0]
cells = 20
state = { rho = 8046.83, u = -1000.0, p = 8.0e9 }
[[layers]]
material = "steel"
x = [0.0, 5.0]
cells = 20
state = { rho = 7755.74, u = 1000.0, p = -1.9e9 }
"""


RIGHT_STAR_RHO = 0.26557  # Sod's exact density between the contact and the shock


def _line(limiter: str | None) -> str:
    return "" if limiter is None else f'limiter = "{limiter}"'


def _sod_text(*, t_end: float, cfl: float, rule: str, limiter: str, half: int) -> str:
    return SOD_RUN_DECK.format(t_end=t_end, cfl=cfl, half=half,
                               run_lines=f'step_rule = "{rule}"\n{limiter}')


def sod(limiter: str | None = None, half: int = 50, t_end: float = 0.2, cfl: float = 0.8,
        rule: str = "godunov", overrides=None):
    text = _sod_text(t_end=t_end, cfl=cfl, rule=rule, limiter=_line(limiter), half=half)
    return parse_deck(text, "sod.toml", Path.cwd(), overrides=overrides)


def test_names_match_the_kernel_codes():
    assert tuple(LIMITERS) == LIMITER_NAMES
    assert (LIMITERS["paper"], LIMITERS["adaptive"]) == (LIMITER_PAPER, LIMITER_ADAPTIVE)
    assert adaptive_bounds(-1.0) == (1.0, 2.0)  # compressed: u at minmod's bound
    assert adaptive_bounds(1.0) == (4.0, 4.0)  # expanding
    assert adaptive_bounds(0.0) == (2.0, 2.0)  # (5.8)
    assert bounded_van_leer(3.0, 1.0, 2.0, 2.0) == 2.0
    assert bounded_van_leer(3.0, 1.0, 2.0, 4.0) == 3.0
    assert bounded_van_leer(3.0, -1.0, 2.0, 4.0) == 0.0


def test_default_is_the_paper_limiter_bitwise():
    absent, explicit = sod(None, t_end=0.05), sod("paper", t_end=0.05)
    assert absent.limiter == "paper"
    a, b = final_state(absent), final_state(explicit)
    assert a[0] == b[0]
    assert np.array_equal(a[1], b[1]) and np.array_equal(a[2], b[2], equal_nan=True)


def test_adaptive_lowers_sods_error_against_the_exact_solution():
    """Sod at 400 cells, the Godunov rule at cfl 0.8: L1(rho) in physical units against
    the exact solution (measured: 9.31e-4 paper, 7.95e-4 adaptive), and the rms density
    noise behind the shock (the cells whose exact state is the right star state, 10 cells
    off the contact and the shock; measured 3.79e-4 and 2.50e-4)."""
    runs = {name: riemann_errors(sod(name, half=200), dataset=False)
            for name in ("paper", "adaptive")}
    noise = {}
    for name, run in runs.items():
        ref, rho = run["reference"]["rho"], run["final"]["rho"]
        inner = np.flatnonzero(np.abs(ref - RIGHT_STAR_RHO) < 1e-3)[10:-10]
        noise[name] = float(np.std(rho[inner] - ref[inner]))
    assert runs["adaptive"]["L1_rho"] < 0.9 * runs["paper"]["L1_rho"]
    assert runs["adaptive"]["L1_u"] < runs["paper"]["L1_u"]
    assert noise["adaptive"] < 0.75 * noise["paper"]
    assert runs["adaptive"]["steps"] == pytest.approx(runs["paper"]["steps"], rel=0.05)


def test_adaptive_keeps_the_smooth_gas_order():
    n_cells = (100, 200, 400)
    for rule in ("paper", "godunov"):
        errors = [smooth_errors("gas", n, 2, cfl=0.8, step_rule=STEP_RULES[rule],
                                limiter=LIMITER_ADAPTIVE)["L1_V"] for n in n_cells]
        assert min(observed_orders(list(n_cells), errors)) >= 1.8, (rule, errors)


def test_solid_cells_keep_the_paper_limiter():
    """Problem (I), two steels: the option changes gas cells only (bitwise the same)."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", ".*put on the yield line", InputWarning)
        runs = [final_state(parse_deck(STEEL.replace("{limiter}", _line(name)), "steel.toml",
                                       Path.cwd())) for name in ("paper", "adaptive")]
    assert runs[0][0] == runs[1][0]
    assert np.array_equal(runs[0][1], runs[1][1])


def test_override_and_with_run():
    assert sod(overrides={"run.limiter": "adaptive"}).limiter == "adaptive"
    assert sod().with_run(limiter="adaptive").limiter == "adaptive"
    with pytest.raises(InputError, match=r"run\.limiter"):
        sod().with_run(limiter="superbee")
    with pytest.raises(InputError, match=r"run\.limiter"):
        sod(overrides={"run.limiter": "superbee"})


def test_bad_value_exits_2_with_one_line(tmp_path, capsys):
    deck = tmp_path / "bad.toml"
    deck.write_text(_sod_text(t_end=0.2, cfl=0.8, rule="godunov",
                               limiter='limiter = "superbee"', half=5))
    assert cli.main(["run", str(deck), "-o", str(tmp_path / "out.nc"), "--quiet"]) == BAD_INPUT
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "bad.toml" in err[0] and "limiter" in err[0]
    assert not (tmp_path / "out.nc").exists()
    assert cli.main(["run", str(deck), "--limiter", "superbee"]) == BAD_INPUT
    assert "--limiter: invalid choice: 'superbee'" in capsys.readouterr().err


def test_cli_flag_reaches_the_run(tmp_path):
    deck = tmp_path / "sod.toml"
    deck.write_text(_sod_text(t_end=0.05, cfl=0.8, rule="godunov", limiter="", half=20))
    outs = {}
    for name in ("paper", "adaptive"):
        outs[name] = tmp_path / f"{name}.nc"
        assert cli.main(["run", str(deck), "-o", str(outs[name]), "--quiet",
                         "--limiter", name]) == 0
    import xarray as xr

    with xr.open_dataset(outs["paper"]) as a, xr.open_dataset(outs["adaptive"]) as b:
        assert a.attrs["limiter"] == "paper" and b.attrs["limiter"] == "adaptive"
        assert not np.array_equal(a["rho"][-1].values, b["rho"][-1].values)


def test_resume_refuses_a_checkpoint_of_the_other_limiter(tmp_path):
    problem = sod("paper", half=20)
    out = tmp_path / "run.nc"
    Simulation(problem).run(out, checkpoint_every=CheckpointSchedule(steps=5), max_steps=12)
    with pytest.raises(InputError, match="limiter"):
        Simulation(problem.with_run(limiter="adaptive")).run(out, resume=True)
    Simulation(problem).run(out, resume=True)
