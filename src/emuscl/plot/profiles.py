"""Profiles: rho, u, p (and tau with solids) against x or r at one frame (Figs. 2-4)."""

from __future__ import annotations

import numpy as np

from ..analysis import frame_times, frame_values, has_variable, interface_nodes
from ..analysis import variable as run_variable
from ..materials import SOLID
from .coordinates import (
    VACUUM_R_WIDTH, _check_coordinate, _check_xlim, _check_ylim, _coordinate_label, _positions,
    _visible,
)
from .style import (
    _CELL_MARKER, _EXACT_LINE, _INTERFACE_LINE, _VACUUM_PATCH, _VACUUM_R_LINE,
    _VACUUM_R_PATCH, _VAR_INFO, PANEL_HEIGHT, _fmt_time, _label, _new_figure, _scale,
    _title, figure_title, plot_style,
)


def _frame_index(ds, frame=None, time=None) -> int:
    times = frame_times(ds)
    nt = times.size
    if nt == 0:
        raise ValueError("the run has no frames")
    if time is None and isinstance(frame, (float, np.floating)):
        time, frame = float(frame), None
    if time is not None:
        if frame is not None:
            raise ValueError("give a frame index or a time, not both")
        return int(np.argmin(np.abs(times - float(time))))
    if frame is None:
        return nt - 1
    if isinstance(frame, bool) or not isinstance(frame, (int, np.integer)):
        raise TypeError(f"frame must be an integer index or a float time (got {frame!r})")
    if not -nt <= int(frame) < nt:
        raise IndexError(f"frame {frame} out of range for {nt} frames")
    return int(frame) % nt


def _shade_vacuums(ax, xm, xp, vac, factor, span, fixed_width=None):
    """Hatch open vacuums; ones too narrow to see get a heavy grey line.

    ``fixed_width`` (axis units): draw every vacuum as a band of that width centred on
    its node (the r coordinate, where a vacuum has no extent), with a grey centre line.
    All bands of a panel are one collection, all lines another (hundreds of open
    vacuums stay two artists).
    """
    from matplotlib.collections import LineCollection, PolyCollection

    bands, lines, narrow = [], [], []
    for i in np.flatnonzero(np.asarray(vac) != 0):
        a, b = xm[i] / factor, xp[i] / factor
        if not (np.isfinite(a) and np.isfinite(b)) or b < a:
            continue
        if fixed_width is not None:
            mid = 0.5 * (a + b)
            bands.append((mid - 0.5 * fixed_width, mid + 0.5 * fixed_width))
            lines.append(mid)
        elif b - a < 2e-3 * span:
            narrow.append(0.5 * (a + b))
        else:
            bands.append((a, b))
    trans = ax.get_xaxis_transform()  # x in data, y in axes fraction
    style = _VACUUM_R_PATCH if fixed_width is not None else _VACUUM_PATCH
    if bands:
        ax.add_collection(PolyCollection(
            [((lo, 0.0), (hi, 0.0), (hi, 1.0), (lo, 1.0)) for lo, hi in bands],
            transform=trans, zorder=0.5, facecolors=style["facecolor"],
            edgecolors=style["edgecolor"], hatch=style["hatch"], linewidths=style["lw"]),
            autolim=False)
    if lines:
        ax.add_collection(LineCollection([((m, 0.0), (m, 1.0)) for m in lines],
                                         transform=trans, zorder=0.6,
                                         colors=_VACUUM_R_LINE["color"],
                                         linewidths=_VACUUM_R_LINE["lw"]), autolim=False)
    if narrow:
        ax.add_collection(LineCollection([((m, 0.0), (m, 1.0)) for m in narrow],
                                         transform=trans, zorder=0.5, colors="0.55",
                                         linewidths=2.2, alpha=0.7), autolim=False)
    return bool(bands or narrow)


def _vacuum_handle(coordinate: str):
    from matplotlib.patches import Patch

    if coordinate == "r":
        return Patch(label="vacuum (at its node's r)", **_VACUUM_R_PATCH)
    return Patch(label="vacuum", **_VACUUM_PATCH)


def _interface_positions(xm, xp, nodes) -> list[float]:
    pos = []
    for i in nodes:
        pos.append(xm[i])
        if xp[i] != xm[i]:
            pos.append(xp[i])
    return pos


def profiles(ds, frame=None, *, time=None, exact=None, ax=None, title=None,
             coordinate="x", xlim=None, variable=None, ylim=None):
    """rho, u, p (and tau if any cell is solid) against x (or r) at one frame.

    ``frame``: a frame index (default the last; negative counts from the end) or a float
    time (the nearest frame is drawn, as with ``time=``). ``exact``: an optional mapping
    with arrays ``x``, ``rho``, ``u``, ``p`` (optional ``tau`` and ``r``; NaN rows break
    the line, as :meth:`emuscl.riemann.solution.RiemannSolution.eulerian` leaves in a
    vacuum) drawn as solid lines under the cells (circles), as in the paper's Figs. 2-4.
    ``ax``: an optional sequence of 3 (4 with tau) Axes to draw into. Material interfaces
    are dotted vertical lines, open vacuums hatched.

    ``coordinate``: ``"x"`` (position, default) or ``"r"``, the mass coordinate of the
    paper (``r = (1 / rho_ref) * integral of rho dx``, the run file's ``r`` per cell;
    label ``r (m)`` with a note giving rho_ref). Against r the cells sit at their fixed r,
    interfaces at their node's r (:func:`r_nodes`), and an open vacuum -- which has no
    mass -- is a hatched band of fixed width (:data:`VACUUM_R_WIDTH` of the axis)
    centred on its node. The exact solution is drawn against r only if ``exact`` has an
    ``r`` array (otherwise it is left out and the title says so). ``xlim``: ``(a, b)``
    in m of the coordinate: only that range is drawn (the value axes fit the cells in
    it). ``variable`` (rho, u, p, e or tau): only that panel; ``ylim``: ``(a, b)`` in SI
    units (Pa, m/s, ...) of ``variable`` (or of the one panel) for its value axis.
    Returns the Figure.
    """
    coordinate = _check_coordinate(coordinate)
    lim = _check_xlim(xlim)
    k = _frame_index(ds, frame, time)
    t = float(frame_times(ds)[k])
    phase = np.asarray(run_variable(ds, "phase"))
    names = ["rho", "u", "p"]
    if np.any(phase == SOLID) and has_variable(ds, "tau"):
        names.append("tau")
    if variable is not None:
        if variable not in _VAR_INFO or not has_variable(ds, variable):
            raise ValueError(f"variable must be one of rho, u, p, e, tau (got {variable!r})")
        names = [variable]
    value_lim = _check_ylim(ylim)
    if value_lim is not None and len(names) != 1:
        raise ValueError("ylim: give the variable of the panel it limits (variable=...)")
    cells = {name: frame_values(ds, name, k).astype(float) for name in names}
    pos, xm, xp = _positions(ds, k, coordinate)
    vac = (frame_values(ds, "vacuum", k) if has_variable(ds, "vacuum")
           else np.zeros(xm.size, np.int8))
    interfaces = interface_nodes(run_variable(ds, "layer"))
    note = ""
    if exact is not None:
        missing = [key for key in ("x", "rho", "u", "p") if key not in exact]
        if missing:
            raise ValueError(f"exact: missing arrays {missing} (needs x, rho, u, p)")
        if coordinate == "r" and "r" not in exact:
            exact, note = None, "exact omitted: it has no r (mass coordinate)"
    if exact is not None:
        ex_pos = np.asarray(exact[coordinate], dtype=float)
        ex_sel = _visible(ex_pos, lim, pad=1)
    sel = _visible(pos, lim)

    with plot_style() as plt:
        if ax is None:
            fig, axes = _new_figure(plt, len(names), 0.7 + PANEL_HEIGHT * len(names))
        else:
            axes = list(np.ravel(ax)) if not hasattr(ax, "plot") else [ax]
            if len(axes) < len(names):
                raise ValueError(f"ax: need {len(names)} Axes ({', '.join(names)}), "
                                 f"got {len(axes)}")
            axes = axes[: len(names)]
            fig = axes[0].figure
        if lim is None:
            x_all = np.concatenate([pos, xm, xp])
        else:
            x_all = np.concatenate([pos[sel], lim])
        xf, xunit = _scale(x_all, "m")
        finite = x_all[np.isfinite(x_all)]
        span = float(np.ptp(finite)) / xf if finite.size else 1.0
        band = VACUUM_R_WIDTH * span if coordinate == "r" else None
        n_cells = int(sel.sum())
        cell_style = dict(_CELL_MARKER)
        if n_cells > 600:  # circles would merge into a band: a thin line with dots
            cell_style.update(ls="-", lw=0.6, color="black", marker=".", ms=1.5, mfc="black")
        handles = {}
        for a, name in zip(axes, names):
            symbol, unit, prefixed = _VAR_INFO[name]
            series = [cells[name][sel]]
            if exact is not None and name in exact:
                series.append(np.asarray(exact[name], dtype=float)[ex_sel])
            vf, vunit = _scale(np.concatenate(series), unit, prefixed)
            if exact is not None and name in exact:
                (h,) = a.plot(ex_pos[ex_sel] / xf,
                              np.asarray(exact[name], dtype=float)[ex_sel] / vf, zorder=2,
                              label="exact", **_EXACT_LINE)
                handles.setdefault("exact", h)
            (h,) = a.plot(pos[sel] / xf, cells[name][sel] / vf, zorder=3,
                          label="E-MUSCL (cell averages)", **cell_style)
            handles.setdefault("cells", h)
            for xi in _interface_positions(xm, xp, interfaces):
                h = a.axvline(xi / xf, zorder=1, label="material interface", **_INTERFACE_LINE)
                handles.setdefault("interface", h)
            if _shade_vacuums(a, xm, xp, vac, xf, span, fixed_width=band):
                handles.setdefault("vacuum", _vacuum_handle(coordinate))
            a.set_ylabel(_label(name, vunit))
            if value_lim is not None:
                a.set_ylim(value_lim[0] / vf, value_lim[1] / vf)
        if lim is not None:
            axes[-1].set_xlim(lim[0] / xf, lim[1] / xf)
        elif coordinate == "r":
            margin = 0.01 * (xm[-1] - xm[0])
            axes[-1].set_xlim((xm[0] - margin) / xf, (xm[-1] + margin) / xf)
        _coordinate_label(axes[-1], ds, coordinate, xunit)
        order = [handles[key] for key in ("cells", "exact", "interface", "vacuum")
                 if key in handles]
        axes[0].legend(handles=order, loc="lower left", bbox_to_anchor=(0.0, 1.0),
                       ncols=len(order), borderaxespad=0.2)
        heading = _title(ds) if title is None else title
        if note:
            heading = f"{heading}; {note}" if heading else note
        text = f"t = {_fmt_time(t)}" + (f"  (frame {k})" if ax is None else "")
        if ax is None:
            fig.suptitle(figure_title(fig, heading, text))
        else:
            axes[0].set_title(f"{text}; {note}" if note else text)
    return fig
