"""A velocity trace with its spall readings (``emuscl plot --kind velocimetry``), a probe
against a measured trace (``emuscl compare``) and a fit's best run (``emuscl fit``)."""

from __future__ import annotations

import numpy as np

from .style import _label, _new_figure, _scale, figure_title, literal, plot_style

_UNITS = {"u": ("u", "m/s", False), "p": ("p", "Pa", True), "x": ("x", "m", True)}


def velocimetry(t, u, readings, *, probe: str = "", title: str = ""):
    """The trace ``u(t)`` with the readings of :func:`emuscl.velocimetry.read_spall`
    marked: ``u_max`` and ``u_min`` (the pull-back between them), the ring-down peaks, and
    the spall strength, strain rate and thickness in a text box."""
    t = np.asarray(t, dtype=float)
    u = np.asarray(u, dtype=float)
    tf, tunit = _scale(t, "s")
    r = readings
    with plot_style() as plt:
        fig, axes = _new_figure(plt, 1, 3.6)
        a = axes[0]
        a.plot(t / tf, u, color="black", lw=1.2,
               label=literal(f"probe {probe}") if probe else "u")
        if r.u_max is not None:
            s = r.direction
            a.axhline(s * r.u_max, color="0.45", lw=0.8, ls="--")
            a.axhline(s * r.u_min, color="0.45", lw=0.8, ls=":")
            a.plot([r.t_max / tf], [s * r.u_max], "v", color="black", ms=6,
                   label=f"u_max = {r.u_max:.1f} m/s")
            a.plot([r.t_min / tf], [s * r.u_min], "^", mfc="white", mec="black", ms=6,
                   label=f"u_min = {r.u_min:.1f} m/s")
            a.annotate("", xy=(r.t_min / tf, s * r.u_min), xytext=(r.t_min / tf, s * r.u_max),
                       arrowprops=dict(arrowstyle="<->", color="0.3", lw=0.9))
            if r.ring_peaks:
                peaks = np.asarray(r.ring_peaks)
                a.plot(peaks / tf, np.interp(peaks, t, u), "o", mfc="none", mec="0.35",
                       ms=6, label="ring-down peaks")
        a.set_xlabel(_label("t", tunit))
        a.set_ylabel(_label("u", "m/s"))
        if r.u_max is not None:
            low, high = a.get_ylim()
            a.set_ylim(low, high + 0.3 * (high - low))
        a.legend(loc="upper left", fontsize=8)
        a.text(0.98, 0.97, _readings_text(r), transform=a.transAxes, ha="right", va="top",
               multialignment="left", fontsize=7.5, family="monospace",
               bbox=dict(facecolor="white", edgecolor="0.7", lw=0.6))
        text = "velocimetry: pull-back and spall readings"
        fig.suptitle(figure_title(fig, title, text))
    return fig


def _readings_text(r) -> str:
    def show(value, unit, scale=1.0, fmt=".3g"):
        return "n/a" if value is None else f"{value / scale:{fmt}} {unit}"

    return "\n".join([
        f"pull-back      {show(r.pullback, 'm/s', fmt='.1f')}",
        f"spall strength {show(r.spall_strength, 'GPa', 1e9)} (Kanel)",
        f"  acoustic     {show(r.spall_strength_acoustic, 'GPa', 1e9)}",
        f"strain rate    {show(r.strain_rate, '1/s')}",
        f"period         {show(r.period, 'µs', 1e-6)}",
        f"thickness      {show(r.thickness, 'mm', 1e-3)}",
    ])


def comparison(run, trace, result, *, quantity: str = "u", probe: str = "",
               title: str = "", run_label: str | None = None, window=None):
    """The probe history ``run`` (shifted by ``result.shift``) and the measured ``trace``
    (:class:`emuscl.traces.Trace`), and their difference over the overlap below.
    ``result``: a :class:`emuscl.traces.Comparison` (``rms``, ``shift``, ...); ``window``
    ``(t0, t1)``: the fitted part of the trace, the rest shaded."""
    from ..traces import differences

    symbol, unit, prefixed = _UNITS[quantity]
    t_all = np.concatenate([run.t + result.shift, trace.t])
    tf, tunit = _scale(t_all, "s")
    vf, vunit = _scale(np.concatenate([run.value, trace.value]), unit, prefixed)
    td, diff = differences(run, trace, result.shift)
    with plot_style() as plt:
        fig, axes = _new_figure(plt, 2, 4.6)
        a, b = axes
        a.plot(trace.t / tf, trace.value / vf, color="0.55", lw=2.2, label="trace")
        label = run_label or (f"probe {probe}" if probe else "run") + (
            f" (shifted {result.shift / tf:+.3g} {tunit})" if result.shift else "")
        a.plot((run.t + result.shift) / tf, run.value / vf, color="black", lw=1.0,
               label=literal(label))
        a.set_ylabel(_label(symbol, vunit))
        a.legend(loc="best", fontsize=8)
        b.set_title(f"RMS {result.rms / vf:.3g} {vunit}, max "
                    f"{result.max_difference / vf:.3g} {vunit}, arrival (trace - run) "
                    f"{result.arrival_difference / tf:+.3g} {tunit}", loc="left",
                    fontsize=8, color="0.25")
        b.plot(td / tf, diff / vf, color="black", lw=0.9)
        b.axhline(0.0, color="0.6", lw=0.6)
        b.set_ylabel(f"run - trace ({vunit})")
        if window is not None:
            lo, hi = t_all.min() / tf, t_all.max() / tf
            for ax in (a, b):
                if window[0] / tf > lo:
                    ax.axvspan(lo, window[0] / tf, color="0.92", zorder=0)
                if window[1] / tf < hi:
                    ax.axvspan(window[1] / tf, hi, color="0.92", zorder=0)
        b.set_xlabel(_label("t", tunit))
        text = "probe against a measured trace"
        fig.suptitle(figure_title(fig, title, text))
    return fig
