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


def _check_pair(name: str, value):
    """None or (a, b) with a < b, both finite."""
    if value is None:
        return None
    try:
        a, b = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a pair (a, b) of numbers (got {value!r})") from None
    if not (math.isfinite(a) and math.isfinite(b) and a < b):
        raise ValueError(f"{name} must be finite with a < b (got {value!r})")
    return a, b


def _check_xlim(xlim):
    """None or (a, b) with a < b, both finite (in m of the coordinate)."""
    return _check_pair("xlim", xlim)


def _check_ylim(ylim):
    """None or (a, b) with a < b, both finite (SI units of the value axis)."""
    return _check_pair("ylim", ylim)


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


def _coordinate_note(ds, geometry: str = "planar") -> str:
    """What r means, for the axis label: r = (1 / rho_ref) * integral of rho dx, with
    rho_ref; with rho_ref = 1 kg/m³ its value is the mass per area in kg/m². Off planar
    r = m / rho_ref with m the mass per radian and metre or per steradian."""
    if geometry != "planar":
        per = "per radian and metre" if geometry == "cylindrical" else "per steradian"
        return f"mass {per} / ρ_ref"
    rho_ref = _ref_density(ds)
    if rho_ref is None:
        return "mass coordinate ∫ρ dx / ρ_ref"
    note = f"mass coordinate ∫ρ dx / ρ_ref, ρ_ref = {rho_ref:g} kg/m³"
    if rho_ref == 1.0:
        note += ": r in m is the mass per area in kg/m²"
    return note


def _coordinate_label(a, ds, coordinate: str, unit: str) -> None:
    """``x (unit)`` (``radius x (unit)`` off planar), or for r the label that says what r
    is (:func:`_coordinate_note`)."""
    from ..output.schema import PLANAR, run_geometry

    geometry = run_geometry(getattr(ds, "attrs", {}))
    if coordinate == "r":
        a.set_xlabel(f"{_label(coordinate, unit)}: {_coordinate_note(ds, geometry)}")
    elif geometry != PLANAR:
        a.set_xlabel(f"radius {_label(coordinate, unit)}")
    else:
        a.set_xlabel(_label(coordinate, unit))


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
