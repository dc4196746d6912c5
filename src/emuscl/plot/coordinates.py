"""The horizontal coordinate of the run figures: the position x or the mass coordinate r.

``r = (1 / rho_ref) * integral of rho dx`` (the run file's ``r`` / ``dr`` per cell, node r
from :func:`r_nodes`; a vacuum has no mass and is drawn as a band of fixed width at its
node's r). :func:`auto_coordinate` picks r when the x span grows more than 4-fold (e.g.
detonation products flying out into a vacuum boundary).
"""

from __future__ import annotations

import math

import numpy as np

from ..analysis import frame_times, frame_values, has_variable, variable
from .style import _label

#: The horizontal coordinates of :func:`profiles`, :func:`xt_diagram` and :func:`zones`.
COORDINATES = ("x", "r")

#: Width of a vacuum drawn against r (a vacuum has no mass), as a fraction of the axis.
VACUUM_R_WIDTH = 0.004

#: :func:`auto_coordinate` picks r when the x span grows by more than this factor.
AUTO_R_RATIO = 4.0


def _check_coordinate(coordinate) -> str:
    if coordinate not in COORDINATES:
        raise ValueError(f"coordinate must be 'x' or 'r' (got {coordinate!r})")
    return coordinate


def _check_xlim(xlim):
    """None or (a, b) with a < b, both finite (in m of the coordinate)."""
    if xlim is None:
        return None
    try:
        a, b = (float(v) for v in xlim)
    except (TypeError, ValueError):
        raise ValueError(f"xlim must be a pair (a, b) of numbers (got {xlim!r})") from None
    if not (math.isfinite(a) and math.isfinite(b) and a < b):
        raise ValueError(f"xlim must be finite with a < b (got {xlim!r})")
    return a, b


def r_nodes(ds) -> np.ndarray:
    """The mass coordinate r (m) of every node: the cumulative cell edges,
    ``r_node[0] = r[0] - dr[0] / 2``, then ``+ dr`` per cell (``r``, ``dr`` of the run
    file; r = (1 / rho_ref) * integral of rho dx, fixed in time: the mesh is Lagrangian).
    An open vacuum has no mass: both of its borders sit at its node's r."""
    if not (has_variable(ds, "r") and has_variable(ds, "dr")):
        raise ValueError("coordinate 'r' needs the run's r and dr (cell) variables")
    r = np.asarray(variable(ds, "r"), dtype=float).ravel()
    dr = np.asarray(variable(ds, "dr"), dtype=float).ravel()
    if r.size == 0 or r.shape != dr.shape:
        raise ValueError(f"r and dr: expected two equal non-empty arrays "
                         f"(got {r.shape}, {dr.shape})")
    nodes = np.empty(r.size + 1)
    nodes[0] = r[0] - 0.5 * dr[0]
    nodes[1:] = nodes[0] + np.cumsum(dr)
    return nodes


def _ref_density(ds):
    attrs = getattr(ds, "attrs", None) or {}
    try:
        value = float(attrs["ref_density"])
    except (KeyError, TypeError, ValueError):
        return None
    return value if math.isfinite(value) and value > 0.0 else None


def _coordinate_note(ds) -> str:
    rho_ref = _ref_density(ds)
    return ("mass coordinate" if rho_ref is None
            else f"mass coordinate, ρ_ref = {rho_ref:g} kg/m³")


def _coordinate_label(a, ds, coordinate: str, unit: str) -> None:
    """``x (unit)`` or ``r (unit)`` on the x axis; for r a note (the mass coordinate and
    rho_ref) at the right end of the label's line."""
    a.set_xlabel(_label(coordinate, unit))
    if coordinate == "r":
        a.annotate(_coordinate_note(ds), xy=(1.0, 0.5),
                   xycoords=("axes fraction", a.xaxis.label), ha="right", va="center",
                   fontsize=7.5, color="0.25")


def _node_span(xm: np.ndarray, xp: np.ndarray) -> float:
    both = np.concatenate([np.ravel(xm), np.ravel(xp)])
    both = both[np.isfinite(both)]
    return float(both.max() - both.min()) if both.size else 0.0


def auto_coordinate(ds) -> str:
    """The coordinate :func:`run_plots` uses: ``"r"`` when the x span of the last frame
    (the extent of all nodes, vacuums included) exceeds :data:`AUTO_R_RATIO` (4) times
    the x span of the first frame -- e.g. detonation products expanding into a vacuum
    boundary, which squeeze everything else against one edge -- and the run file has
    ``r`` and ``dr``; otherwise ``"x"``."""
    if not (has_variable(ds, "r") and has_variable(ds, "dr")):
        return "x"
    times = frame_times(ds)
    if times.size < 2:
        return "x"
    order = np.argsort(times, kind="stable")
    first, last = int(order[0]), int(order[-1])
    xp_name = "x_plus" if has_variable(ds, "x_plus") else "x_minus"
    span0 = _node_span(frame_values(ds, "x_minus", first), frame_values(ds, xp_name, first))
    span1 = _node_span(frame_values(ds, "x_minus", last), frame_values(ds, xp_name, last))
    return "r" if span0 > 0.0 and span1 > AUTO_R_RATIO * span0 else "x"


def _positions(ds, k: int, coordinate: str):
    """(cell centres, node x_minus, node x_plus) of frame k in the coordinate."""
    if coordinate == "r":
        nodes = r_nodes(ds)
        return np.asarray(variable(ds, "r"), dtype=float).ravel(), nodes, nodes
    return (frame_values(ds, "x", k).astype(float), frame_values(ds, "x_minus", k).astype(float),
            frame_values(ds, "x_plus", k).astype(float))


def _visible(values, lim, pad: int = 0) -> np.ndarray:
    """Mask of the entries of the sorted-ish ``values`` inside ``lim`` (all without lim),
    widened by ``pad`` neighbours on each side (so lines run to the axis edges)."""
    values = np.asarray(values, dtype=float)
    if lim is None:
        return np.ones(values.shape, dtype=bool)
    mask = (values >= lim[0]) & (values <= lim[1])
    if pad and mask.any():
        idx = np.flatnonzero(mask)
        lo, hi = max(idx[0] - pad, 0), min(idx[-1] + pad, values.size - 1)
        mask[lo:hi + 1] = True
    return mask
