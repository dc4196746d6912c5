"""The slope limiters of :func:`emuscl.scheme.step.new_cell_slopes` (``[run] limiter``).

``LIMITER_PAPER``: van Leer's monotonicity algorithm (5.8) as the paper prints it, the
raw slope (5.2c) bounded by twice the differences to both neighbours, on u, P and (gas
cells only) V. ``LIMITER_ADAPTIVE``: in a gas cell the bounds of (5.8) follow the cell's
raw velocity slope (5.2c): a cell being compressed (du < 0, a shock) bounds its u slope
by the differences themselves (minmod's bound, against the post-shock entropy noise), an
expanding one (du > 0, a rarefaction) bounds u, P and V by four times them, so that the
raw slope from the time-averaged node values survives at a rarefaction's kinks; P and V
of a compressed cell keep the paper's bound. Solid and water cells keep the paper's
limiter. docs/theory.md, "The adaptive limiter", has the measurements.
"""

from __future__ import annotations

import math

from numba import njit

from ..jit import JIT

#: The kernels' limiter codes (``Grid.bc_kind[BK_LIMITER]``).
LIMITER_PAPER = 0
LIMITER_ADAPTIVE = 1
#: ``[run] limiter`` names and their codes.
LIMITERS = {"paper": LIMITER_PAPER, "adaptive": LIMITER_ADAPTIVE}

PAPER_BOUND = 2.0  # (5.8): |slope| <= 2 |difference to either neighbour|
COMPRESSED_U_BOUND = 1.0  # u of a compressed gas cell (raw du < 0)
EXPANDING_BOUND = 4.0  # u, P and V of an expanding gas cell (raw du > 0)


@njit(**JIT)
def bounded_van_leer(raw, back, forward, bound):
    """Van Leer's monotonicity algorithm (5.8) with ``bound`` in place of its factor 2:
    zero unless ``raw``, ``back`` and ``forward`` have one sign, else ``raw`` with its
    magnitude at most ``bound`` times that of ``back`` and of ``forward`` (a non-finite
    ``raw`` takes that bound)."""
    if not (raw > 0.0 and back > 0.0 and forward > 0.0) and not (
            raw < 0.0 and back < 0.0 and forward < 0.0):
        return 0.0
    magnitude = min(bound * abs(back), bound * abs(forward))
    if math.isfinite(raw):
        magnitude = min(magnitude, abs(raw))
    return magnitude if raw > 0.0 else -magnitude


@njit(**JIT)
def adaptive_bounds(raw_u):
    """(bound of u, bound of P and V) of a gas cell under ``LIMITER_ADAPTIVE``, from its
    raw velocity slope (5.2c) ``raw_u``."""
    if raw_u < 0.0:
        return COMPRESSED_U_BOUND, PAPER_BOUND
    if raw_u > 0.0:
        return EXPANDING_BOUND, EXPANDING_BOUND
    return PAPER_BOUND, PAPER_BOUND
