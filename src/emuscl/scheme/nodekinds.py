"""The kind of a node, from its two cells: the one rule behind the split of the SCS
(Fig. 10d) into spall, cavitation and interfaces, and behind every spall/cavitation map.

Node ``i`` (0 < i < n) sits between cells ``i - 1`` and ``i``. Between two layers it is an
``INTERFACE``; inside one layer it is ``SPALL`` when both cells are solid, ``CAVITATION``
when both are water and ``OTHER`` otherwise (gas). The end nodes 0 and n are ``BOUNDARY``.
"""

from __future__ import annotations

from numba import njit

from ..jit import INLINE, JIT
from ..materials import SOLID, WATER

#: Node kinds (the codes of :func:`node_kind` and :func:`classify_nodes`).
BOUNDARY, SPALL, CAVITATION, INTERFACE, OTHER = range(5)


@njit(**INLINE)
def node_kind(phase_left, phase_right, layer_left, layer_right):
    """Kind of an interior node from the phase codes and layer indices of its two cells."""
    if layer_left != layer_right:
        return INTERFACE
    if phase_left == SOLID and phase_right == SOLID:
        return SPALL
    if phase_left == WATER and phase_right == WATER:
        return CAVITATION
    return OTHER


@njit(**JIT)
def classify_nodes(phase, layer, kinds):
    """Fill ``kinds`` (n + 1 nodes) from the cells' ``phase`` codes and ``layer`` indices
    (n cells each)."""
    n = phase.shape[0]
    kinds[0] = BOUNDARY
    kinds[n] = BOUNDARY
    for i in range(1, n):
        kinds[i] = node_kind(phase[i - 1], phase[i], layer[i - 1], layer[i])
