"""The wave diagram: a variable coloured in the (x, t) or (r, t) plane, from the run's x-t
record (:mod:`emuscl.xt_record`) or, in a file without one, from the frames."""

from __future__ import annotations

import numpy as np

from .. import analysis
from .coordinates import (
    VACUUM_R_WIDTH, _check_coordinate, _check_xlim, _check_ylim, _coordinate_label, r_nodes,
)
from .style import (
    _VAR_INFO, _label, _new_figure, _scale, _title, figure_title, plot_style,
    robust_limits,
)

#: The variables the x-t record holds (others come from the frames).
RECORD_FIELDS = ("p", "u")

#: At most this many records are drawn (the plane is about 400 pixels high at 120 dpi).
XT_ROWS_MAX = 600


def xt_record(ds) -> dict | None:
    """The x-t record of a run (``t``, ``step``, ``x_minus``, ``x_plus``, ``vacuum``,
    ``p``, ``u`` and ``every``), from the ``xt_*`` variables of ``ds``
    (:func:`emuscl.xt_record.attach_record`) or the ``xt_record`` group of the file ``ds``
    was opened from; None for a file written before the record existed."""
    from ..xt_record import ATTACHED_PREFIX, RECORD_GROUP, RECORD_VARIABLES

    first = ATTACHED_PREFIX + "t"
    if analysis.has_variable(ds, first):
        out = {name: np.asarray(analysis.variable(ds, ATTACHED_PREFIX + name))
               for name in RECORD_VARIABLES}
        out["every"] = int(ds.attrs.get("xt_record_every", 1))
        return out
    source = (getattr(ds, "encoding", None) or {}).get("source")
    if not source:
        return None
    from ..output import read_group

    try:
        group = read_group(source, RECORD_GROUP)
    except Exception:  # the record is optional: the frames remain
        return None
    if group is None or any(name not in group for name in RECORD_VARIABLES):
        return None
    return group


def _record_arrays(record, variable: str):
    """times, x_minus, x_plus, vacuum, values of the x-t record, as :func:`_frame_arrays`."""
    times = np.asarray(record["t"], dtype=float)
    order = np.argsort(times, kind="stable")
    xm = np.asarray(record["x_minus"], dtype=float)[order]
    return (times[order], xm, np.asarray(record["x_plus"], dtype=float)[order],
            np.asarray(record["vacuum"])[order],
            np.asarray(record[variable], dtype=float)[order])


def _extend(values, lim) -> str:
    """The colour bar's arrows for the values beyond ``lim``."""
    low = bool(values.size and values.min() < lim[0])
    high = bool(values.size and values.max() > lim[1])
    return {(False, False): "neither", (True, False): "min", (False, True): "max"}.get(
        (low, high), "both")


def _open_runs(open_flags: np.ndarray):
    """(first, last) row of each run of consecutive open rows of one node's flags."""
    padded = np.concatenate([[False], open_flags != 0, [False]])
    edges = np.flatnonzero(np.diff(padded.astype(np.int8)))
    return list(zip(edges[0::2], edges[1::2] - 1))


def _frame_arrays(src, variable: str):
    """times (nt), x_minus/x_plus/vacuum (nt, n+1), values (nt, n) of a frame source."""
    times = np.asarray(analysis.variable(src, "time"), dtype=float).ravel()
    xm = np.asarray(analysis.variable(src, "x_minus"), dtype=float)
    xp = (np.asarray(analysis.variable(src, "x_plus"), dtype=float)
          if analysis.has_variable(src, "x_plus") else xm)
    vac = (np.asarray(analysis.variable(src, "vacuum")) if analysis.has_variable(src, "vacuum")
           else np.zeros(xm.shape, dtype=np.int8))
    vals = np.asarray(analysis.variable(src, variable), dtype=float)
    if xm.ndim != 2 or vals.ndim != 2 or xm.shape[0] != times.size \
            or vals.shape != (times.size, xm.shape[1] - 1):
        raise ValueError(f"history: expected time (nt), x_minus (nt, n+1) and {variable} "
                         f"(nt, n); got {times.shape}, {xm.shape}, {vals.shape}")
    order = np.argsort(times, kind="stable")
    return times[order], xm[order], xp[order], vac[order], vals[order]


def xt_diagram(ds, variable: str = "p", *, history=None, record=None, title=None,
               coordinate="x", xlim=None, use_record=True, clim=None):
    """A wave diagram: ``variable`` (p, rho, u, e or tau) coloured in the (x, t) plane.

    x runs horizontally and t upwards, as in the paper. For p and u the picture is built
    from the run's *x-t record* (the ``xt_record`` group of the run file: the node
    positions, vacuums, p and u sampled every k steps, up to 1200 records,
    :mod:`emuscl.xt_record`; ``record`` passes one explicitly, ``use_record=False``
    ignores it); otherwise (rho, e, tau, or a file written before the record) from the
    *frames*. Each sample (record or frame) colours the band of time between the
    midpoints to its neighbours, on a mesh whose cell edges (x_plus / x_minus of the
    nodes) move linearly in time between samples, so the mesh follows the material. The
    title says what the picture was sampled from ("sampled every k steps, M records" or
    "from N frames"). With the frames only, add frames to the deck (``run.frames``) for
    a readable diagram, or pass ``history``: a denser sampling with the same frame
    variables (``time``, ``x_minus``, ``x_plus``, ``vacuum``, ``variable`` on (time,
    node) / (time, cell)), e.g. the Dataset of a rerun with more frames, or a mapping of
    numpy arrays. Material interfaces are black lines (node trajectories), open vacuums
    white with hatching.

    ``coordinate="r"``: the (r, t) plane instead, r the mass coordinate (see
    :func:`profiles`; the cells of ``ds``, fixed in r): the cells are columns, the
    material interfaces vertical lines at their node's r, and an open vacuum (no mass) a
    hatched white band of fixed width (:data:`VACUUM_R_WIDTH` of the axis) centred on its
    node for the frames it is open in. ``xlim=(a, b)`` (m of the coordinate) limits the
    horizontal range; the colour scale then fits the cells in it. ``clim=(a, b)`` (SI
    units of ``variable``) fixes the colour range (values beyond it take the end
    colours, the colour bar shows arrows). Without it the colour range is the central
    96 % of the samples when the full range is more than 3 times that
    (:func:`emuscl.plot.style.robust_limits`: a short spike, such as a detonation's
    first 60 GPa, would leave the rest of the diagram one colour); the title then says
    so, with the extreme value.
    """
    if variable not in ("p", "rho", "u", "e", "tau"):
        raise ValueError(f"variable must be one of p, rho, u, e, tau (got {variable!r})")
    coordinate = _check_coordinate(coordinate)
    lim = _check_xlim(xlim)
    color_lim = _check_ylim(clim)
    if record is None and history is None and use_record and variable in RECORD_FIELDS:
        record = xt_record(ds)
    if history is None and record is not None and variable in RECORD_FIELDS:
        times, xm, xp, vac, vals = _record_arrays(record, variable)
        source = f"sampled every {int(record.get('every', 1))} steps, {times.size} records"
        stride = -(-times.size // XT_ROWS_MAX)
        if stride > 1:  # more rows than the figure has pixels: draw every stride-th
            rows = np.unique(np.concatenate([np.arange(0, times.size, stride),
                                             [times.size - 1]]))
            times, xm, xp, vac, vals = (arr[rows] for arr in (times, xm, xp, vac, vals))
            source += f", every {stride}th drawn"
    else:
        src = ds if history is None else history
        times, xm, xp, vac, vals = _frame_arrays(src, variable)
        source = f"from {times.size} frames" + (
            "" if times.size >= 10 else " (coarse: add run.frames)")
    nt, nn = xm.shape
    if nt < 2:
        raise ValueError("an x-t diagram needs at least two frames (add run.frames)")
    n = nn - 1
    layer = np.asarray(analysis.variable(ds, "layer"))
    interfaces = analysis.interface_nodes(layer) if layer.size == n else np.zeros(0, int)
    if coordinate == "r":
        nodes = r_nodes(ds)
        if nodes.size != nn:
            raise ValueError(f"history: {n} cells, but the run has {nodes.size - 1} "
                             f"(coordinate 'r' takes r and dr from the run)")
        xm = np.broadcast_to(nodes, xm.shape)
        xp = xm

    # band boundaries in t and the node positions there (linear in time between frames)
    tb = np.empty(nt + 1)
    tb[0], tb[-1] = times[0], times[-1]
    tb[1:-1] = 0.5 * (times[:-1] + times[1:])
    xmb = np.empty((nt + 1, nn))
    xpb = np.empty((nt + 1, nn))
    xmb[0], xmb[-1], xpb[0], xpb[-1] = xm[0], xm[-1], xp[0], xp[-1]
    xmb[1:-1] = 0.5 * (xm[:-1] + xm[1:])
    xpb[1:-1] = 0.5 * (xp[:-1] + xp[1:])
    # interleaved edges: gap 0, cell 0, gap 1, cell 1, ..., cell n-1, gap n
    X = np.empty((nt + 1, 2 * nn))
    X[:, 0::2] = xmb
    X[:, 1::2] = xpb
    C = np.full((nt, 2 * nn - 1), np.nan)
    C[:, 1::2] = vals

    symbol, unit, prefixed = _VAR_INFO[variable]
    if lim is None:
        shown = vals
        xf, xunit = _scale(X, "m")
    else:  # cells whose column meets [a, b] at some time
        left, right = X[:, 1:-1:2], X[:, 2::2]
        meets = (np.nanmax(right, axis=0) >= lim[0]) & (np.nanmin(left, axis=0) <= lim[1])
        shown = vals[:, meets]
        xf, xunit = _scale(np.asarray(lim), "m")
    vf, vunit = _scale(shown, unit, prefixed)
    tf, tunit = _scale(times, "s")
    T = np.repeat(tb[:, None], 2 * nn, axis=1)
    xs = X[np.isfinite(X)]
    if lim is not None:
        x_lo, x_hi = lim[0] / xf, lim[1] / xf
    elif xs.size:
        x_lo, x_hi = xs.min() / xf, xs.max() / xf
    else:
        x_lo, x_hi = 0.0, 1.0
    band = VACUUM_R_WIDTH * (x_hi - x_lo)

    with plot_style() as plt:
        from matplotlib.collections import PolyCollection
        from matplotlib.lines import Line2D
        from matplotlib.patches import Patch

        fig, axes = _new_figure(plt, 1, 4.5)
        a = axes[0]
        a.grid(False)
        a.set_facecolor("white")
        finite = shown[np.isfinite(shown)]
        clipped = False
        if color_lim is None:
            color_lim = robust_limits(finite)
            clipped = color_lim is not None
        if color_lim is not None:
            vf, vunit = _scale(np.asarray(color_lim), unit, prefixed)
            vmin, vmax = color_lim[0] / vf, color_lim[1] / vf
        else:
            vmin = finite.min() / vf if finite.size else None
            vmax = finite.max() / vf if finite.size else None
        if clipped:
            peak = float(finite[np.argmax(np.abs(finite))])
            source += f"; colours clipped, extreme {peak / vf:.4g} {vunit}"
        mesh = a.pcolormesh(X / xf, T / tf, np.ma.masked_invalid(C / vf), cmap="cividis",
                            shading="flat", rasterized=True, vmin=vmin, vmax=vmax)
        extend = "neither" if color_lim is None else _extend(finite, color_lim)
        cbar = fig.colorbar(mesh, ax=a, pad=0.02, aspect=30, extend=extend)
        cbar.set_label(_label(variable, vunit))
        handles = []
        # vacuum polygons: one per run of samples a node's vacuum is open in
        polys = []
        for i in np.flatnonzero(np.any(vac != 0, axis=0)):
            for k0, k1 in _open_runs(vac[:, i]):
                t_lo, t_hi = tb[k0] / tf, tb[k1 + 1] / tf
                if coordinate == "r":
                    c = X[k0, 2 * i] / xf
                    polys.append(((c - 0.5 * band, t_lo), (c + 0.5 * band, t_lo),
                                  (c + 0.5 * band, t_hi), (c - 0.5 * band, t_hi)))
                    continue
                rows = np.arange(k0, k1 + 2)
                left = np.column_stack([X[rows, 2 * i] / xf, tb[rows] / tf])
                right = np.column_stack([X[rows, 2 * i + 1] / xf, tb[rows] / tf])
                polys.append(np.concatenate([left, right[::-1]]))
        if polys:
            label = ("vacuum (open; at its node's r)" if coordinate == "r"
                     else "vacuum (open)")
            a.add_collection(PolyCollection(polys, facecolors="white", edgecolors="0.3",
                                            hatch="////", linewidths=0.3, zorder=2))
            handles.append(Patch(facecolor="white", edgecolor="0.3", hatch="////",
                                 label=label))
        for i in interfaces:
            if coordinate == "r":
                a.axvline(xm[0, i] / xf, color="black", lw=0.9, zorder=3)
                continue
            a.plot(xm[:, i] / xf, times / tf, color="black", lw=0.9, zorder=3)
            if np.any(xp[:, i] != xm[:, i]):
                a.plot(xp[:, i] / xf, times / tf, color="black", lw=0.9, zorder=3)
        if interfaces.size:
            handles.insert(0, Line2D([], [], color="black", lw=0.9, label="material interface"))
        _coordinate_label(a, ds, coordinate, xunit)
        a.set_ylabel(_label("t", tunit))
        a.set_ylim(times[0] / tf, times[-1] / tf)
        a.set_xlim(x_lo, x_hi)
        if handles:  # above the plane: a legend inside would hide part of the diagram
            a.legend(handles=handles, loc="lower left", bbox_to_anchor=(0.0, 1.0),
                     ncols=len(handles), borderaxespad=0.2, fontsize=7)
        heading = _title(ds) if title is None else title
        plane = "x-t" if coordinate == "x" else "r-t"
        text = f"{symbol} in the {plane} plane, {source}"
        fig.suptitle(figure_title(fig, heading, text))
    return fig
