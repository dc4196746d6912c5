"""Where the L1 error of Toro's tests 2 and 5 sits (emuscl.verify.regions): the masks on
a hand-made run, and the region studies' findings on the decks at 100, 200, 400 cells."""

from pathlib import Path

import numpy as np
import pytest

from emuscl.verify import regions
from emuscl.verify.cases import RIEMANN_CASES
from emuscl.verify.convergence import riemann_study

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
REFINES = (1, 2, 4)


def _run(rho, rho_exact, p=None, p_exact=None):
    n = len(rho)
    ones = np.ones(n)
    return dict(final=dict(rho=np.asarray(rho, float), p=ones if p is None else np.asarray(p)),
                reference=dict(rho=np.asarray(rho_exact, float),
                               p=ones if p_exact is None else np.asarray(p_exact)),
                dx=ones / np.asarray(rho, float), dm=ones)


def test_masks_on_a_hand_made_run():
    exact = [1.0] * 6 + [0.1, 0.1] + [1.0] * 6 + [4.0] * 6 + [1.0] * 4
    run = _run(exact, exact)
    assert list(np.nonzero(regions.near_vacuum_mask(run, 0.2))[0]) == [6, 7]
    assert list(regions.jump_cells(run)) == [5, 7, 13, 19]
    mask = regions.outside_jumps_mask(run, window=1)
    assert list(np.nonzero(~mask)[0]) == [5, 6, 7, 8, 13, 14, 19, 20]
    plateau = regions.right_plateau(run)  # centre 12 .. last jump 19
    assert plateau.start >= 12 and plateau.stop <= 20
    noisy = _run(np.array(exact) * (1 + 0.01 * (-1.0) ** np.arange(len(exact))), exact)
    assert regions.plateau_noise(noisy) == pytest.approx(0.01)
    hot = _run(exact, exact, p=[2.0] * len(exact))
    assert regions.entropy_ratio(hot, 1.4, 3) == pytest.approx(2.0)


@pytest.fixture(scope="module")
def studies():
    cases = {c.key: c for c in RIEMANN_CASES}
    return {key: riemann_study(cases[key], REFINES, EXAMPLES, None, figures=False)
            for key in ("toro_2", "toro_5")}


def _check(sec, words):
    found = [c for c in sec.checks if words in c.name]
    assert len(found) == 1, [c.name for c in sec.checks]
    return found[0]


def test_toro_2_converges_outside_the_near_vacuum_and_heats_its_centre_cell(studies):
    sec = studies["toro_2"]
    outside = _check(sec, "outside the near-vacuum")
    assert outside.passed, outside.measured
    orders = [float(v) for v in outside.measured.split(", ")]
    assert min(orders) >= regions.OUTSIDE_ORDER
    heated = _check(sec, "is heated")
    ratios = [float(v) for v in heated.measured.split(", ")]
    assert heated.passed and ratios == sorted(ratios)  # grows with N
    assert any("Where the error sits" in line for line in sec.body)


def test_toro_5_order_2_keeps_a_mesh_independent_plateau_noise(studies):
    sec = studies["toro_5"]
    assert _check(sec, "order 1: L1(ρ) farther").passed
    noise = _check(sec, "mesh-independent")
    assert noise.passed, noise.measured
    values = [float(v.rstrip(" %")) for v in noise.measured.split(", ")]
    assert min(values) > 0.3  # per cent, at every N
