"""The node loop's gas-pair path (:func:`emuscl.riemann.exact.solve_gas_pair`) gives the
general solver's :class:`~emuscl.riemann.exact.NodeSolution` bit for bit wherever it
accepts a problem, and accepts the nearly equal states of a smooth flow."""

import math

import numpy as np
import pytest

from emuscl.materials import IdealGas, pack
from emuscl.riemann import exact


def _flat(solution):
    """The solution's fields as float64 bits (rows unpacked), NaN-safe for comparison."""
    values = []
    for field in solution:
        values.extend(field if isinstance(field, tuple) else (field,))
    return np.array(values, dtype=np.float64).view(np.int64)


def _cases(rng, count, spread):
    """Random gas pairs: the left state, the right one a relative ``spread`` from it, a
    GRP-like guess near the acoustic estimate (or none)."""
    for _ in range(count):
        rho = math.exp(rng.uniform(math.log(1e-2), math.log(1e3)))
        P = math.exp(rng.uniform(math.log(1e-2), math.log(1e9)))
        c = math.sqrt(1.4 * P * rho)
        u = rng.uniform(-1.0, 1.0) * c / rho
        s = spread * math.exp(rng.uniform(math.log(1e-6), 0.0))
        V_l, u_l, P_l = 1.0 / rho, u, P
        V_r = V_l * (1.0 + s * rng.uniform(-1.0, 1.0))
        P_r = P_l * (1.0 + s * rng.uniform(-1.0, 1.0))
        u_r = u_l + s * rng.uniform(-1.0, 1.0) * c / rho
        guess = math.nan if rng.uniform() < 0.3 else P * (1.0 + s * rng.uniform(-1.0, 1.0))
        yield V_l, u_l, P_l, V_r, u_r, P_r, guess


@pytest.mark.parametrize("spread", [1e-6, 1e-3, 0.3, 3.0, 50.0])
@pytest.mark.parametrize("rows", [(0, 0), (0, 1), (1, 0)])
def test_gas_pair_is_the_general_solution(spread, rows):
    params = pack([IdealGas(gamma=1.4), IdealGas(gamma=5.0 / 3.0)])
    row_l, row_r = rows
    rng = np.random.default_rng(int(spread * 1000) + 7 * row_l + 13 * row_r)
    accepted = 0
    total = 0
    for V_l, u_l, P_l, V_r, u_r, P_r, guess in _cases(rng, 400, spread):
        total += 1
        ok, fast = exact.solve_gas_pair(params, row_l, V_l, u_l, P_l, row_r, V_r, u_r, P_r,
                                        0.0, guess)
        general = exact.solve_node(params, row_l, V_l, u_l, P_l, 0.0, row_r, V_r, u_r, P_r,
                                   0.0, 0.0, guess)
        if ok:
            accepted += 1
            assert general.status == exact.OK and general.iterations == 1
            assert np.array_equal(_flat(fast), _flat(general)), (V_l, u_l, P_l, V_r, u_r, P_r,
                                                                 guess)
        elif general.status == exact.OK:
            assert general.iterations > 1 or general.vacuum == 1
    if spread <= 1e-3:  # a smooth flow: nearly every node
        assert accepted >= (0.95 if spread <= 1e-6 else 0.8) * total


def test_gas_pair_declines_what_it_does_not_solve():
    params = pack([IdealGas(gamma=1.4)])
    # a vacuum opens (F(0) >= 0), an invalid state, the same state on both sides
    assert not exact.solve_gas_pair(params, 0, 1.0, -10.0, 1.0, 0, 1.0, 10.0, 1.0, 0.0,
                                    math.nan)[0]
    assert not exact.solve_gas_pair(params, 0, 1.0, 0.0, -1.0, 0, 1.0, 0.0, 1.0, 0.0,
                                    math.nan)[0]
    assert not exact.solve_gas_pair(params, 0, 1.0, 0.0, 1.0, 0, 1.0, 0.0, 1.0, 0.0,
                                    math.nan)[0]
    assert exact.solve_gas_pair(params, 0, 1.0, 0.0, 1.0, 0, 1.0, 0.0, 1.0 + 1e-9, 0.0,
                                math.nan)[0]
