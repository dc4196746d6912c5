"""The event rows of a step: a vacuum opening or closing at a node (``E_*`` columns of
:mod:`emuscl.scheme.grid`)."""

from __future__ import annotations

from numba import njit

from ..jit import JIT
from .grid import E_CAUSE, E_KIND, E_NODE


@njit(**JIT)
def record_event(events, n_events, node, kind, cause):
    """Append the event row (node, kind EVENT_*, cause CAUSE_*) at ``n_events`` if there is
    room; the time column is filled by the step driver. Returns the number of rows."""
    if n_events < events.shape[0]:
        events[n_events, E_NODE] = node
        events[n_events, E_KIND] = kind
        events[n_events, E_CAUSE] = cause
        return n_events + 1
    return n_events
