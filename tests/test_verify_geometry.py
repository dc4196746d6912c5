"""The geometry study of `emuscl verify` (emuscl.verify.geometry): every check passes on
this build, and the checks fail when the physics is wrong."""

import warnings

import pytest

from emuscl.verify import geometry
from emuscl.verify.checks import Section
from emuscl.verify.geometry import (NOH_CELLS, PULSE_CELLS, PULSE_ORDER_2,
                                    geometry_study, noh_problem)
from emuscl.verify.norms import observed_orders


def test_geometry_study_passes_and_its_order_check_separates_the_orders():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sec = geometry_study(None, figures=False)
    failed = [(c.name, c.measured) for c in sec.checks if not c.passed]
    assert not failed
    assert len(sec.checks) >= 20
    first = sec.data["pulse"][("spherical", 1)]
    order_1 = observed_orders(list(PULSE_CELLS), [r["L1_p"] for r in first])[-1]
    assert order_1 < PULSE_ORDER_2  # the order-2 bound would fail the first-order scheme


def test_noh_checks_fail_on_a_planar_run(monkeypatch):
    """Noh's spherical checks applied to a planar run (no geometric terms): the plateau
    is 4 instead of 64 and the shock in the wrong place, so they fail."""
    monkeypatch.setattr(geometry, "noh_problem",
                        lambda g, cells, order=2: noh_problem("planar", cells, order))
    results = {("spherical", NOH_CELLS[0]): geometry.noh_measure("spherical", NOH_CELLS[0])}
    sec = Section("geometry", "test")
    geometry._noh_checks(sec, "geometry", results)
    verdicts = {c.name.split(": ")[1]: c.passed for c in sec.checks}
    assert verdicts["shock position"] is False
    assert verdicts[f"plateau density on {geometry.NOH_PLATEAU}"] is False
    assert verdicts["pre-shock density at x = 0.5"] is False


def test_sedov_radius_check_rejects_the_gamma_53_constant():
    """The issue quoted xi0 ~ 1.15 (gamma = 5/3's) for gamma = 1.4: 11 % off, far outside
    the check's tolerance."""
    from emuscl.verify.exact_sedov import SedovSolution

    wrong = SedovSolution("spherical", 5.0 / 3.0).xi0 / SedovSolution("spherical", 1.4).xi0
    assert wrong - 1.0 > 10 * geometry.SEDOV_RADIUS_TOLERANCE
    assert wrong == pytest.approx(1.1151, abs=1e-3)
