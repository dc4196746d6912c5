"""Histories against t: SCS(t) split by node kind (Fig. 10d) and the probes."""

from __future__ import annotations

import numpy as np

from ..analysis import (
    CAVITATION, INTERFACE, SPALL, first_openings, has_variable, last_time, probe_names,
    variable,
)
from .style import (
    _VAR_INFO, PANEL_HEIGHT, SERIES, _fmt_time, _label, _new_figure, _scale, _title, figure_title, literal,
    plot_style, robust_limits,
)


def scs(ds, *, title=None):
    """SCS(t): the sum of vacuum widths, total and split into spall (solid), cavitation
    (water) and layer interfaces, against t (the paper's Fig. 10d), with the first
    opening of each kind (from the event list, exact in time) marked on the t axis."""
    t = (np.asarray(variable(ds, "t_step"), dtype=float) if has_variable(ds, "t_step")
         else np.zeros(0))
    series = [("scs", "total"), ("scs_solid", "spall (solid)"),
              ("scs_water", "cavitation (water)"), ("scs_interface", "layer interfaces")]
    data = {key: np.asarray(variable(ds, key), dtype=float) for key, _ in series
            if has_variable(ds, key)}
    first = first_openings(ds)
    all_y = np.concatenate([v for v in data.values()] + [np.zeros(1)])
    yf, yunit = _scale(all_y, "m")
    t_ref = np.concatenate([t, np.asarray(list(first.values()), dtype=float), [last_time(ds)]])
    tf, tunit = _scale(t_ref, "s")
    styles = {"scs": ("black", "-", 1.4), "scs_solid": ("0.3", "--", 1.2),
              "scs_water": ("#00204d", ":", 1.5), "scs_interface": ("0.55", "-.", 1.1)}
    markers = {SPALL: ("^", "black", "spall onset"),
               CAVITATION: ("o", "#00204d", "first cavitation"),
               INTERFACE: ("s", "0.55", "first interface opening")}
    with plot_style() as plt:
        fig, axes = _new_figure(plt, 1, 3.6)
        a = axes[0]
        for key, label in series:
            if key not in data:
                continue
            y = data[key]
            if key != "scs" and not np.any(y != 0):
                continue
            color, ls, lw = styles[key]
            a.plot(t / tf, y / yf, color=color, ls=ls, lw=lw, label=label)
        for kind, (marker, color, label) in markers.items():
            if kind in first:
                a.plot([first[kind] / tf], [0.0], ls="none", marker=marker, ms=6,
                       mfc="white" if kind == CAVITATION else color, mec=color, mew=1.0,
                       clip_on=False, zorder=5,
                       label=f"{label}: t = {_fmt_time(first[kind])}")
        a.set_xlabel(_label("t", tunit))
        a.set_ylabel(_label("scs", yunit))
        if t.size:
            a.set_xlim(0.0 if t[0] >= 0 else t[0] / tf, last_time(ds) / tf)
        a.set_ylim(bottom=0.0)
        a.legend(loc="upper left")
        if not first:
            a.text(0.98, 0.9, "no vacuum opened", transform=a.transAxes, ha="right",
                   va="top", fontsize=8, color="0.3")
        heading = _title(ds) if title is None else title
        text = "SCS: sum of the vacuum widths"
        fig.suptitle(figure_title(fig, heading, text))
    return fig


def probes(ds, *, title=None, names=None, quantities=None, ylim=None, robust=True):
    """Probe histories u, p, x against t, one line style per probe (a panel each).

    ``names``: the probes to draw (default all); ``quantities``: a subset of
    ``("u", "p", "x")``. A panel whose samples are all zero (the pressure of a
    free-surface probe) is left out, with a note in the title. ``ylim``: ``(a, b)`` in SI
    units for the value axis (with one quantity). Otherwise, with ``robust``, a panel
    whose full range is more than 3 times the range of its central 96 % of samples (an
    initial spike) is drawn on that central range, and a note in the panel gives the
    clipped extreme (:func:`robust_limits`).
    """
    from .coordinates import _check_ylim

    available = probe_names(ds)
    if not available:
        raise ValueError("the run has no probes")
    if names is None:
        names = available
    else:
        names = list(names)
        unknown = [n for n in names if n not in available]
        if unknown:
            raise ValueError(f"unknown probe {unknown[0]!r} (probes: {', '.join(available)})")
    wanted = ("u", "p", "x") if quantities is None else tuple(quantities)
    if any(q not in ("u", "p", "x") for q in wanted):
        raise ValueError(f"probe quantities are u, p and x (got {wanted!r})")
    value_lim = _check_ylim(ylim)
    if value_lim is not None and len(wanted) != 1:
        raise ValueError("ylim: give the one quantity it limits (u, p or x)")
    t = np.asarray(variable(ds, "t_step"), dtype=float)
    hist = {name: {q: np.asarray(variable(ds, f"probe_{name}_{q}"), dtype=float)
                   for q in wanted} for name in names}
    shown = [q for q in wanted
             if any(np.any(hist[n][q][np.isfinite(hist[n][q])] != 0.0) for n in names)]
    dropped = [q for q in wanted if q not in shown]
    if not shown:
        shown, dropped = list(wanted[:1]), list(wanted[1:])
    tf, tunit = _scale(t, "s")
    with plot_style() as plt:
        fig, axes = _new_figure(plt, len(shown), 0.7 + PANEL_HEIGHT * max(len(shown), 1.6))
        for a, q in zip(axes, shown):
            _, unit, prefixed = _VAR_INFO[q]
            every = np.concatenate([hist[n][q] for n in names])
            vf, vunit = _scale(every, unit, prefixed)
            for j, name in enumerate(names):
                color, ls, _ = SERIES[j % len(SERIES)]
                a.plot(t / tf, hist[name][q] / vf, color=color, ls=ls, lw=1.2,
                       label=literal(name))
            a.set_ylabel(_label(q, vunit))
            clip = value_lim if value_lim is not None else (
                robust_limits(every) if robust else None)
            if clip is not None:
                vf, vunit = _scale(np.asarray(clip), unit, prefixed)
                for line, name in zip(a.get_lines(), names):
                    line.set_ydata(hist[name][q] / vf)
                a.set_ylabel(_label(q, vunit))
                a.set_ylim(clip[0] / vf, clip[1] / vf)
            if clip is not None and value_lim is None:
                peak = every[np.nanargmax(np.abs(every))]
                a.text(0.99, 0.96, f"clipped: extreme {peak / vf:.4g} {vunit} (--ylim)",
                       transform=a.transAxes, ha="right", va="top", fontsize=7,
                       color="0.25")
        axes[-1].set_xlabel(_label("t", tunit))
        if t.size:
            axes[-1].set_xlim(min(t[0], 0.0) / tf, t[-1] / tf)
        axes[0].legend(loc="lower left", bbox_to_anchor=(0.0, 1.0), ncols=min(len(names), 4),
                       borderaxespad=0.2)
        heading = _title(ds) if title is None else title
        text = "probe histories"
        if dropped:
            text += f" ({', '.join(dropped)} identically zero: not drawn)"
        fig.suptitle(figure_title(fig, heading, text))
    return fig
