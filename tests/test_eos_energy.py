"""The output ``e`` of a solid or water cell: the hydrostatic work from the ambient state,
p_a included (docs/output.md, "What e holds"): de/dV = -w(V), zero at V_a, negative under
small expansions, and e + p_a (V - V_a) >= 0."""

from pathlib import Path

import pytest

from emuscl import eos
from emuscl.materials import LIBRARY, pack

DOCS = Path(__file__).resolve().parents[1] / "docs"


def _w(mat, V):
    """w(V) of (2.3b) / (2.7), written out here."""
    va = 1.0 / mat.rho_a
    if mat.model == "water":
        return mat.p_a * mat.k * ((va / V) ** mat.alpha - 1.0) + mat.p_a
    return mat.m / mat.beta * ((va / V) ** mat.beta - 1.0) + mat.p_a


@pytest.mark.parametrize("name", ["water", "steel"])
def test_e_is_the_work_of_the_hydrostatic_pressure_including_p_a(name):
    mat = LIBRARY[name]
    params = pack([mat])
    va = 1.0 / mat.rho_a

    def e(V):
        return float(eos.specific_internal_energy(params, 0, V, _w(mat, V), 0.0, 0.0, 0.0))

    assert e(va) == 0.0
    for strain in (-1e-3, -1e-5, 1e-6, 1e-4):
        V = va * (1.0 + strain)
        h = 0.1 * abs(V - va)
        assert (e(V + h) - e(V - h)) / (2 * h) == pytest.approx(-_w(mat, V), rel=1e-4)
        assert e(V) + mat.p_a * (V - va) >= 0.0
    V_zero = float(eos.water_volume(params, 0, 0.0))  # expanded to p = 0
    assert V_zero > va and e(V_zero) < 0.0


def test_output_docs_say_what_e_holds():
    text = (DOCS / "output.md").read_text(encoding="utf-8")
    assert "### What `e` holds" in text and "negative" in text
