"""The verification report's figures (``emuscl verify``).

Riemann profiles over the exact solution, log-log panels of L1 errors against N, and the
paper's Section 6.2 and 6.3 figures (profiles, x-t diagram, SCS(t), spall and cavitation
zones). Every function draws with the run figures of :mod:`emuscl.plot`, writes one PNG
into ``directory`` (re-encoded with an adaptive palette) and returns its file name. The
data come in as arguments: this module knows nothing of the verification suite.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import (PROFILE_WIDTH, exact_from_solution, plot_style, probes, profiles, save, scs,
               xt_diagram, zones)
from ..analysis import probe_names
from .style import _VAR_INFO, _scale

#: Colours of the adaptive palette of a saved PNG (about 3x smaller for these line plots).
PALETTE_COLORS = 128
#: Reference slopes drawn on a convergence panel by default: N^-1 and N^-2.
SMOOTH_SLOPES = (1.0, 2.0)


def _compact_png(path: Path, colors: int = PALETTE_COLORS) -> None:
    """Re-encode a PNG with an adaptive palette of ``colors`` colours."""
    try:
        from PIL import Image
    except ImportError:  # pragma: no cover - Pillow comes with matplotlib
        return
    try:
        with Image.open(path) as img:
            small = img.convert("RGB").quantize(colors=colors, method=Image.Quantize.MEDIANCUT)
        small.save(path, optimize=True)
    except Exception:  # pragma: no cover - a failed recompression keeps the original
        pass


def _save_figure(fig, directory: Path, name: str) -> str:
    """Write ``fig`` as ``directory / name``, close it and compact the PNG; returns name."""
    with plot_style() as plt:
        try:
            save(fig, directory / name)
        finally:
            plt.close(fig)
    _compact_png(directory / name)
    return name


_X_UNITS = {"m": 1.0, "mm": 1e-3, "µm": 1e-6, "nm": 1e-9}


def _limit_x(fig, lo: float, hi: float) -> None:
    """Set the x range (in m) of every axes of ``fig`` whose x axis reads ``x (unit)``
    (shared axes follow), and fit each y range to the data drawn inside it."""
    factor = None
    for ax in fig.axes:
        label = ax.get_xlabel()
        if label.startswith("x (") and label.endswith(")"):
            factor = _X_UNITS.get(label[3:-1])
            if factor:
                ax.set_xlim(lo / factor, hi / factor)
    if not factor:
        return
    a, b = lo / factor, hi / factor
    for ax in fig.axes:
        ys = []
        for line in ax.get_lines():
            if line.get_transform() != ax.transData:  # axvline & co.
                continue
            x = np.asarray(line.get_xdata(), dtype=float)
            y = np.asarray(line.get_ydata(), dtype=float)
            if x.shape != y.shape:
                continue
            keep = (x >= a) & (x <= b) & np.isfinite(y)
            ys.append(y[keep])
        ys = np.concatenate(ys) if ys else np.zeros(0)
        if ys.size:
            y0, y1 = float(ys.min()), float(ys.max())
            pad = 0.06 * (y1 - y0) if y1 > y0 else max(abs(y0) * 0.05, 1e-12)
            ax.set_ylim(y0 - pad, y1 + pad)


def riemann_figure(ds, solution, t: float, left_x, right_x, directory: Path, name: str,
                   title: str) -> str:
    """Profiles of the run ``ds`` at its last frame over the exact Riemann ``solution`` at
    ``t``; ``left_x`` and ``right_x`` are the two layers' (x0, x1) in m."""
    (x_l0, x_l1), (x_r0, x_r1) = left_x, right_x
    exact = exact_from_solution(solution, t, x_l1, x_l1 - x_l0, x_r1 - x_r0)
    fig = profiles(ds, exact=exact, title=title)
    return _save_figure(fig, directory, name)


def convergence_figure(panels, directory: Path, name: str, title: str, ylabel: str,
                       slopes=SMOOTH_SLOPES) -> str:
    """Log-log L1 error against N, one panel per problem, order 1 and 2 (and reference
    slopes). ``panels``: list of (label, n_cells, {order: errors})."""
    with plot_style() as plt:
        n = len(panels)
        cols = 3 if n > 4 else n
        rows = (n + cols - 1) // cols
        fig, axes = plt.subplots(rows, cols, figsize=(PROFILE_WIDTH, 0.6 + 1.9 * rows),
                                 layout="constrained", squeeze=False)
        styles = {1: dict(color="0.45", ls="--", marker="s", mfc="white"),
                  2: dict(color="black", ls="-", marker="o", mfc="black")}
        for k, ax in enumerate(axes.ravel()):
            if k >= n:
                ax.set_visible(False)
                continue
            label, ns, errors = panels[k]
            ns = np.asarray(ns, dtype=float)
            for order, errs in errors.items():
                ax.loglog(ns, errs, ms=3.5, lw=1.1, label=f"order {order}", **styles[order])
            top = max(max(e) for e in errors.values())
            for s in slopes:
                ref = top * (ns / ns[0]) ** (-s)
                ax.loglog(ns, ref, color="0.7", lw=0.8, ls=":")
                ax.annotate(f"N^-{s:g}", (ns[-1], ref[-1]), fontsize=6.5, color="0.45",
                            xytext=(2, 0), textcoords="offset points", va="center")
            ax.set_title(label, fontsize=8)
            ax.tick_params(labelsize=7)
            ax.set_xticks(ns, [str(int(v)) for v in ns])
            ax.xaxis.set_minor_locator(plt.NullLocator())
            ax.yaxis.set_major_locator(plt.LogLocator(base=10.0, subs=(1.0, 2.0, 5.0)))
            ax.yaxis.set_major_formatter(plt.FuncFormatter(lambda v, _pos: f"{v:.2g}"))
            ax.yaxis.set_minor_formatter(plt.NullFormatter())
            if k % cols == 0:
                ax.set_ylabel(ylabel, fontsize=8)
            if k >= n - cols:
                ax.set_xlabel("N (cells)", fontsize=8)
        axes.ravel()[0].legend(loc="lower left", fontsize=6.5)
        fig.suptitle(title)
    return _save_figure(fig, directory, name)


def error_regions_figure(convergence, lines, directory: Path, name: str, title: str,
                         xlabel: str, ylabel: str) -> str:
    """Two panels: left, log-log L1(ρ) against N of the regions of a Riemann problem
    (``convergence``: label -> (n_cells, errors, order, line style)) with a reference
    slope N^-1; right, relative errors along the cells (``lines``: label -> (x, y)).
    The verification report's region studies (:mod:`emuscl.verify.regions`)."""
    with plot_style() as plt:
        fig, (left, right) = plt.subplots(1, 2, figsize=(PROFILE_WIDTH, 2.6),
                                          layout="constrained")
        colors = {1: "0.45", 2: "black"}
        markers = {1: "s", 2: "o"}
        top, ns = 0.0, None
        for label, (n_cells, errors, order, style) in convergence.items():
            ns = np.asarray(n_cells, dtype=float)
            left.loglog(ns, errors, color=colors[order], ls=style, marker=markers[order],
                        ms=3.5, lw=1.1, mfc="white" if order == 1 else colors[order],
                        label=label)
            top = max(top, max(errors))
        reference = top * (ns / ns[0]) ** -1.0
        left.loglog(ns, reference, color="0.7", lw=0.8, ls="--")
        left.annotate("N^-1", (ns[-1], reference[-1]), fontsize=6.5, color="0.45",
                      xytext=(2, 0), textcoords="offset points", va="center")
        left.set_xticks(ns, [str(int(v)) for v in ns])
        left.xaxis.set_minor_locator(plt.NullLocator())
        left.set_xlabel("N (cells)", fontsize=8)
        left.set_ylabel("L1(ρ) (kg/m²)", fontsize=8)
        left.legend(loc="best", fontsize=6)
        shades = np.linspace(0.75, 0.0, len(lines))
        for (label, (x, y)), shade in zip(lines.items(), shades):
            right.plot(x, y, color=str(shade), lw=1.0, marker=".", ms=3, label=label)
        right.axhline(0.0, color="0.6", lw=0.6)
        right.set_xlabel(xlabel, fontsize=8)
        right.set_ylabel(ylabel, fontsize=8)
        right.legend(fontsize=6)
        for ax in (left, right):
            ax.tick_params(labelsize=7)
        fig.suptitle(title, fontsize=9)
    return _save_figure(fig, directory, name)


def profiles_figure(ds, time: float, directory: Path, name: str, title: str,
                    x_range=None) -> str:
    """Profiles of ``ds`` at the frame nearest ``time``; ``x_range`` = (lo, hi) in m cuts
    the x axes (see :func:`_limit_x`)."""
    fig = profiles(ds, time=time, title=title)
    if x_range is not None:
        _limit_x(fig, *x_range)
    return _save_figure(fig, directory, name)


def xt_figure(ds, variable: str, directory: Path, name: str, x_range=None) -> str:
    """``variable`` of ``ds`` coloured in the x-t plane."""
    fig = xt_diagram(ds, variable)
    if x_range is not None:
        _limit_x(fig, *x_range)
    return _save_figure(fig, directory, name)


def scs_figure(ds, directory: Path, name: str) -> str:
    """SCS(t), the sum of the vacuum widths, of ``ds``."""
    return _save_figure(scs(ds), directory, name)


def zones_figure(ds, directory: Path, name: str, x_range=None) -> str:
    """The spall and cavitation zones of ``ds`` in the x-t plane."""
    fig = zones(ds)
    if x_range is not None:
        _limit_x(fig, *x_range)
    return _save_figure(fig, directory, name)


def probes_figure(ds, directory: Path, name: str, title: str | None = None,
                  exact=None) -> str:
    """The probe histories of ``ds``; ``exact = (t, u, label)`` adds a closed-form
    velocity (s, m/s) to the velocity panel as a dashed black line."""
    fig = probes(ds, title=title)
    if exact is not None:
        t, u, label = exact
        tf, _ = _scale(np.asarray(ds["t_step"].values, dtype=float), "s")
        ax = fig.axes[0]
        _, unit, prefixed = _VAR_INFO["u"]
        names = probe_names(ds)
        uf, _ = _scale(np.concatenate([ds[f"probe_{n}_u"].values for n in names]), unit, prefixed)
        with plot_style():
            ax.plot(np.asarray(t) / tf, np.asarray(u) / uf, color="black", ls="--", lw=1.0,
                    label=label)
            ax.legend(loc="best", fontsize=7)
    return _save_figure(fig, directory, name)


#: Line styles of :func:`exact_lines_figure`: cells (circles), exact (solid), others.
_SERIES_STYLES = {
    "cells": dict(color="black", ls="none", marker="o", ms=2.2, mfc="none", mew=0.6),
    "cells_coarse": dict(color="0.55", ls="none", marker="s", ms=1.8, mfc="none", mew=0.5),
    "exact": dict(color="black", ls="-", lw=1.0),
    "line": dict(color="0.45", ls="--", lw=0.9),
}


def exact_lines_figure(panels, directory: Path, name: str, title: str) -> str:
    """Panels of computed cell values over exact profiles, side by side. ``panels``: list
    of (title, xlabel, ylabel, series) with series a list of (x, y, label, kind), kind
    one of "cells", "cells_coarse", "exact", "line"."""
    with plot_style() as plt:
        n = len(panels)
        fig, axes = plt.subplots(1, n, figsize=(PROFILE_WIDTH, 2.6), layout="constrained",
                                 squeeze=False)
        for ax, (label, xlabel, ylabel, series) in zip(axes.ravel(), panels):
            for x, y, text, kind in series:
                ax.plot(np.asarray(x), np.asarray(y), label=text, **_SERIES_STYLES[kind])
            ax.set_title(label, fontsize=8)
            ax.set_xlabel(xlabel, fontsize=8)
            ax.set_ylabel(ylabel, fontsize=8)
            ax.tick_params(labelsize=7)
            ax.legend(loc="best", fontsize=6)
        fig.suptitle(title, fontsize=9)
    return _save_figure(fig, directory, name)
