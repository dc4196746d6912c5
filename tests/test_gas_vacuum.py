"""Toro's vacuum-generation problem (issue 15, part 2): the targets of a fix.

Two gases at rho = 1, p = 0.4, u = -4 | +4 (gamma = 1.4) open a vacuum between
x = 0.5 -+ 0.03875 at t = 0.15 (gap 0.0775 m). Border positions are compared in metres.
The paper's method closes the vacuum (order 1 at every N, order 2 from 2 x 200 cells on):
these targets are not met yet, so the tests are strict expected failures.
"""

from pathlib import Path

import pytest

from emuscl.verify.cases import load_quietly
from emuscl.verify.norms import riemann_errors

DECK = Path(__file__).resolve().parents[1] / "examples" / "verification" / "gas_vacuum.toml"
REFINES = (1, 2, 4, 8)  # 2 x 50 ... 2 x 400 cells
BORDER_TOLERANCE = 0.05  # of the exact gap, at 2 x 400 cells


def _gaps(order):
    problem, _ = load_quietly(DECK)
    return [riemann_errors(problem, order=order, refine=k, dataset=False) for k in REFINES]


@pytest.mark.xfail(strict=True, reason="issue 15 part 2: the gas-vacuum border is not fixed yet")
def test_gas_vacuum_opens_and_converges_order_2():
    runs = _gaps(2)
    assert all(r["open_vacuums"] == 1 for r in runs), [r["open_vacuums"] for r in runs]
    errors = []
    for r in runs:
        exact = r["x_plus_exact"] - r["x_minus_exact"]
        errors.append(abs((r["x_plus"] - r["x_minus"]) - exact) / exact)
    assert all(a > b for a, b in zip(errors, errors[1:])), errors
    fine = runs[-1]
    tolerance = BORDER_TOLERANCE * (fine["x_plus_exact"] - fine["x_minus_exact"])
    assert abs(fine["x_minus"] - fine["x_minus_exact"]) <= tolerance
    assert abs(fine["x_plus"] - fine["x_plus_exact"]) <= tolerance


@pytest.mark.xfail(strict=True, reason="issue 15 part 2: the gas-vacuum border is not fixed yet")
def test_gas_vacuum_opens_order_1():
    assert all(r["open_vacuums"] == 1 for r in _gaps(1))
