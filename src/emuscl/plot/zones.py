"""The spall/cavitation map in the x-t (or r-t) plane (Fig. 10e), from the event list."""

from __future__ import annotations

import numpy as np

from ..analysis import (
    BOUNDARY, CAVITATION, INTERFACE, OTHER, SPALL, frame_times, interface_nodes, last_time,
    node_kinds, vacuum_intervals, variable,
)
from .coordinates import _check_coordinate, _check_xlim, _coordinate_label, r_nodes
from .style import _label, _new_figure, _scale, _title, figure_title, plot_style

#: Legend names of the node kinds.
_KIND_NAMES = {
    SPALL: "spall (solid)",
    CAVITATION: "cavitation (water)",
    INTERFACE: "layer interface",
    OTHER: "other (gas)",
    BOUNDARY: "boundary",
}


#: Segment and marker styles of :func:`zones` per node kind: distinct in greyscale
#: (black / mid grey-blue / light grey, grey levels 0, 0.48, 0.7), by width and marker.
ZONE_STYLES = {SPALL: dict(color="black", marker="^", lw=1.8, mfc="black"),
               CAVITATION: dict(color="#5b7fb0", marker="o", lw=1.4, mfc="white"),
               INTERFACE: dict(color="0.7", marker="s", lw=2.4, mfc="0.7"),
               OTHER: dict(color="0.35", marker="x", lw=1.0, mfc="0.35"),
               BOUNDARY: dict(color="0.35", marker="x", lw=1.0, mfc="0.35")}


#: Markers at the openings in :func:`zones` only up to this many bars of a kind
#: (beyond, the markers merge into a smear over the stripes).
ZONE_MARKERS_MAX = 300

#: Openings of one node closer in time than this fraction of the plotted time span are
#: drawn as one bar (a node that reopens and closes every few steps is one zone).
ZONE_MERGE_GAP = 0.005


def merge_intervals(intervals, gap: float) -> list[tuple[int, float, float, int]]:
    """``(node, t0, t1, openings)`` bars: the ``(node, t0, t1, ...)`` vacuum intervals of
    each node sorted in time, overlapping ones or ones less than ``gap`` apart merged."""
    by_node: dict[int, list] = {}
    for node, t0, t1, *_ in intervals:
        by_node.setdefault(int(node), []).append((float(t0), float(t1)))
    bars = []
    for node in sorted(by_node):
        spans = sorted(by_node[node])
        start, end, count = spans[0][0], spans[0][1], 1
        for t0, t1 in spans[1:]:
            if t0 <= end + gap:
                end, count = max(end, t1), count + 1
                continue
            bars.append((node, start, end, count))
            start, end, count = t0, t1, 1
        bars.append((node, start, end, count))
    return bars


def zones(ds, *, title=None, coordinate="x", xlim=None):
    """The spall/cavitation map in the x-t (or r-t) plane (the paper's Fig. 10e).

    The vacuum openings of the event list are drawn as bars along their node's path from
    the opening time to the closing time (or the end of the run), one bar per node and
    open interval: the openings of a node that overlap or lie less than
    :data:`ZONE_MERGE_GAP` of the time span apart are merged into one bar
    (:func:`merge_intervals`), so that a node chattering open and shut hundreds of times
    reads as one zone; the legend counts openings and bars. x horizontal, t upwards, the
    node's position (x_minus) interpolated linearly between frames. With
    ``coordinate="r"`` (the mass coordinate, see :func:`profiles`) a node stays at its r,
    so every opening is a vertical segment and the zones read as stripes, as in the
    paper's figure. A marker sits at each opening (for kinds with at most
    :data:`ZONE_MARKERS_MAX` openings); spall (solid), cavitation (water) and
    layer-interface openings differ in grey level, line width and marker. Material
    interfaces are thin grey lines, the domain ends dashed; every line style is in the
    legend. ``xlim=(a, b)`` (m of the coordinate) limits the horizontal range.
    """
    coordinate = _check_coordinate(coordinate)
    lim = _check_xlim(xlim)
    times = frame_times(ds)
    order = np.argsort(times, kind="stable")
    times = times[order]
    if coordinate == "r":
        nodes = r_nodes(ds)
        xm_all = np.broadcast_to(nodes, (times.size, nodes.size))
    else:
        xm_all = np.asarray(variable(ds, "x_minus"), dtype=float)[order]
    kinds = node_kinds(ds)
    intervals = vacuum_intervals(ds)
    interfaces = interface_nodes(variable(ds, "layer"))
    t_end = last_time(ds)
    styles = ZONE_STYLES
    xf, xunit = _scale(xm_all if lim is None else np.asarray(lim), "m")
    tf, tunit = _scale(np.concatenate([times, [t_end]]), "s")

    def x_at(node, tt):
        if coordinate == "r":
            return np.full(np.shape(tt), nodes[node])
        return np.interp(tt, times, xm_all[:, node])

    with plot_style() as plt:
        from matplotlib.collections import LineCollection
        from matplotlib.lines import Line2D

        fig, axes = _new_figure(plt, 1, 4.8)
        a = axes[0]
        t_lo, t_hi = min(times[0], 0.0), t_end
        for i in interfaces:
            if coordinate == "r":
                a.plot([nodes[i] / xf] * 2, [t_lo / tf, t_hi / tf], color="0.6", lw=0.8,
                       zorder=1)
            else:
                a.plot(xm_all[:, i] / xf, times / tf, color="0.6", lw=0.8, zorder=1)
        for edge in (0, xm_all.shape[1] - 1):
            if coordinate == "r":
                a.plot([nodes[edge] / xf] * 2, [t_lo / tf, t_hi / tf], color="0.6",
                       lw=0.8, ls="--", zorder=1)
            else:
                a.plot(xm_all[:, edge] / xf, times / tf, color="0.6", lw=0.8, ls="--",
                       zorder=1)
        by_kind: dict[int, list] = {}
        openings: dict[int, int] = {}
        for node, t0, t1, count in merge_intervals(intervals, ZONE_MERGE_GAP * (t_hi - t_lo)):
            inner = times[(times > t0) & (times < t1)] if coordinate == "x" else []
            tt = np.concatenate([[t0], inner, [t1]])
            seg = np.column_stack([x_at(node, tt) / xf, tt / tf])
            kind = int(kinds[node])
            by_kind.setdefault(kind, []).append(seg)
            openings[kind] = openings.get(kind, 0) + count
        handles, labels = [], []
        for kind in (SPALL, CAVITATION, INTERFACE, OTHER, BOUNDARY):
            segs = by_kind.get(kind)
            if not segs:
                continue
            st = styles[kind]
            a.add_collection(LineCollection(segs, colors=st["color"], linewidths=st["lw"],
                                            zorder=3, capstyle="butt"))
            marked = len(segs) <= ZONE_MARKERS_MAX
            if marked:
                starts = np.array([s[0] for s in segs])
                a.plot(starts[:, 0], starts[:, 1], ls="none", marker=st["marker"], ms=3.5,
                       mec=st["color"], mfc=st["mfc"], mew=0.8, zorder=4)
            handles.append(Line2D([], [], color=st["color"], lw=st["lw"],
                                  marker=st["marker"] if marked else None, ms=3.5,
                                  mec=st["color"], mfc=st["mfc"], mew=0.8))
            n_open = openings[kind]
            labels.append(f"{_KIND_NAMES[kind]}: {n_open} opening{'s' if n_open != 1 else ''}"
                          + (f" ({len(segs)} bars)" if len(segs) != n_open else ""))
        if interfaces.size:
            handles.append(Line2D([], [], color="0.6", lw=0.8))
            labels.append("material interface")
        handles.append(Line2D([], [], color="0.6", lw=0.8, ls="--"))
        labels.append("domain end")
        _coordinate_label(a, ds, coordinate, xunit)
        a.set_ylabel(_label("t", tunit))
        if lim is not None:
            a.set_xlim(lim[0] / xf, lim[1] / xf)
        else:
            xs = xm_all[np.isfinite(xm_all)]
            if xs.size:
                lo, hi = xs.min() / xf, xs.max() / xf
                margin = 0.01 * (hi - lo)
                a.set_xlim(lo - margin, hi + margin)
        a.set_ylim(t_lo / tf, t_hi / tf)
        if handles:  # above the plane, so that no zone hides behind it
            a.legend(handles, labels, loc="lower left", bbox_to_anchor=(0.0, 1.0),
                     ncols=min(len(handles), 2), borderaxespad=0.2)
        if not intervals:
            a.text(0.5, 0.5, "no vacuum opened", transform=a.transAxes, ha="center",
                   va="center", color="0.3")
        heading = _title(ds) if title is None else title
        text = "spall and cavitation zones (vacuum openings)"
        fig.suptitle(figure_title(fig, heading, text))
    return fig
