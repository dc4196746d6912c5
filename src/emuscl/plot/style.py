"""The one style of every emuscl figure: rcParams, sizes, series, units with prefixes.

Figures are drawn inside :func:`plot_style` (the rcParams dictionary :data:`STYLE` and the
Agg backend); 6.5 in wide figures (a page width), PNGs at 120 dpi (margins from the
constrained layout, no second "tight" drawing pass), axis labels with units
(SI, with a prefix chosen per axis from the data, e.g. ``x (mm)``, ``p (GPa)``,
``t (µs)``), the greyscale-safe colour map ``cividis`` and line styles / markers that stay
distinct when printed in grey.

The Agg backend is selected inside the functions (``matplotlib.use("Agg")`` before the
first import of pyplot), so importing :mod:`emuscl.plot` costs nothing and plotting works
without a display; a process that imported pyplot already (a notebook) keeps its backend.
"""

from __future__ import annotations

import contextlib
import sys
import textwrap
from pathlib import Path

import numpy as np

from ..errors import InputError

DPI = 120
PROFILE_WIDTH = 6.5  # in: a page width (the paper's figures are about this wide)
PANEL_HEIGHT = 1.55  # in per stacked panel

#: The one rcParams dictionary of every emuscl figure (applied by :func:`plot_style`).
STYLE = {
    "figure.dpi": 100,
    "savefig.dpi": DPI,
    "savefig.bbox": "standard",  # the constrained layout fits; "tight" would draw twice
    "savefig.pad_inches": 0.05,
    "font.family": "DejaVu Sans",
    "font.size": 9.0,
    "axes.titlesize": 9.0,
    "axes.labelsize": 9.0,
    "xtick.labelsize": 8.0,
    "ytick.labelsize": 8.0,
    "legend.fontsize": 7.5,
    "legend.frameon": False,
    "legend.handlelength": 2.6,
    "figure.titlesize": 9.5,
    "axes.linewidth": 0.7,
    "axes.grid": True,
    "grid.linewidth": 0.4,
    "grid.alpha": 0.35,
    "grid.color": "0.6",
    "lines.linewidth": 1.2,
    "lines.markersize": 3.2,
    "lines.markeredgewidth": 0.7,
    "xtick.direction": "in",
    "ytick.direction": "in",
    "xtick.top": True,
    "ytick.right": True,
    "axes.formatter.limits": (-3, 4),
    "axes.formatter.use_mathtext": False,  # mathtext tick labels cost ~0.5 s a figure
    "mathtext.default": "regular",
    "image.cmap": "cividis",
    "hatch.linewidth": 0.6,
    "hatch.color": "0.45",
}


#: Greyscale-safe series styles: (colour, line style, marker), in order of use.
SERIES = (
    ("black", "-", "o"),
    ("0.45", "--", "s"),
    ("#00204d", ":", "^"),  # dark end of cividis
    ("#7c7b78", "-.", "D"),  # middle of cividis
    ("0.25", (0, (5, 1, 1, 1, 1, 1)), "v"),
    ("0.6", (0, (1, 1)), "x"),
)


_CELL_MARKER = dict(ls="none", marker="o", mfc="none", mec="black", ms=3.2, mew=0.7)
_EXACT_LINE = dict(color="0.35", lw=1.1, ls="-")
_INTERFACE_LINE = dict(color="black", lw=0.8, ls=(0, (1, 1.6)))
_VACUUM_PATCH = dict(facecolor="0.88", edgecolor="0.45", hatch="////", lw=0.0)
_VACUUM_R_PATCH = dict(facecolor="0.82", edgecolor="0.6", hatch="||||", lw=0.0)
_VACUUM_R_LINE = dict(color="0.45", lw=0.5)
_VAR_INFO = {
    # name: (symbol, unit, prefixed?)
    "rho": ("ρ", "kg/m³", False),
    "u": ("u", "m/s", False),
    "p": ("p", "Pa", True),
    "tau": ("τ", "Pa", True),
    "e": ("e", "J/kg", True),
    "x": ("x", "m", True),
    "r": ("r", "m", True),
    "t": ("t", "s", True),
    "scs": ("SCS", "m", True),
}


_PREFIXES_UP = ((1e9, "G"), (1e6, "M"), (1e3, "k"), (1.0, ""))
_PREFIXES_DOWN = ((1.0, ""), (1e-3, "m"), (1e-6, "µ"), (1e-9, "n"))


def _pyplot():
    """pyplot with the Agg backend unless the process chose a backend already."""
    import matplotlib

    if "matplotlib.pyplot" not in sys.modules:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


@contextlib.contextmanager
def plot_style():
    """Apply :data:`STYLE` (and the Agg backend) for the figures made inside the block."""
    plt = _pyplot()
    with plt.rc_context(STYLE):
        yield plt


#: zlib level of the PNGs: 1 writes several times faster than the default 6, for files
#: a little larger.
PNG_COMPRESSION = 1

#: The file formats of :func:`save` (by the path's suffix).
FORMATS = ("png", "pdf", "svg")


#: The robust value axis of the probe plots and the colour range of the x-t diagram
#: (:func:`robust_limits`): the central ``ROBUST_PERCENTILES`` of the
#: samples, padded by ``ROBUST_PAD`` of their range, is used when the full range is more
#: than ``ROBUST_RATIO`` times it (a short initial spike would flatten the rest).
ROBUST_PERCENTILES = (2.0, 98.0)
ROBUST_PAD = 0.08
ROBUST_RATIO = 3.0


def robust_limits(values) -> tuple[float, float] | None:
    """The clipped (lo, hi) of a probe panel or an x-t colour range, or None when the full range reads well
    (see :data:`ROBUST_RATIO`)."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size < 20:
        return None
    lo, hi = np.percentile(v, ROBUST_PERCENTILES)
    full = float(v.max() - v.min())
    core = float(hi - lo)
    if core <= 0.0 or full <= ROBUST_RATIO * core:
        return None
    pad = ROBUST_PAD * core
    return float(lo - pad), float(hi + pad)


def save(fig, path, dpi=None) -> Path:
    """Write ``fig`` to ``path`` (PNG, PDF or SVG by its suffix; ``dpi`` default
    :data:`DPI`); an unwritable path is an InputError."""
    path = Path(path)
    with plot_style():
        try:
            extra = {"pil_kwargs": {"compress_level": PNG_COMPRESSION}} \
                if path.suffix.lower() == ".png" else {}
            fig.savefig(path, dpi=DPI if dpi is None else dpi, **extra)
        except OSError as exc:
            raise InputError(f"{path}: cannot write the plot: {exc.strerror or exc}") from None
    return path


def _scale(values, unit: str, prefixed: bool = True) -> tuple[float, str]:
    """(factor, unit with SI prefix) so that the largest |value| / factor is in [1, 1000)
    (lengths and times: in [0.1, 1000) without a prefix, only m, µ, n below)."""
    if not prefixed:
        return 1.0, unit
    arr = np.asarray(values, dtype=float)
    arr = arr[np.isfinite(arr)]
    big = float(np.max(np.abs(arr))) if arr.size else 0.0
    if big == 0.0:
        return 1.0, unit
    if unit in ("m", "s"):  # lengths and times: only downwards (no km, no ks)
        if big >= 0.1:  # 0.5 m stays "m" (not 500 mm), 0.08 m is 80 mm
            return 1.0, unit
        for factor, prefix in _PREFIXES_DOWN[1:]:
            if big >= factor:
                return factor, prefix + unit
        return _PREFIXES_DOWN[-1][0], _PREFIXES_DOWN[-1][1] + unit
    for factor, prefix in _PREFIXES_UP:
        if big >= factor:
            return factor, prefix + unit
    return 1.0, unit


def _label(name: str, unit: str) -> str:
    symbol = _VAR_INFO[name][0] if name in _VAR_INFO else name
    return f"{symbol} ({unit})"


def _fmt_time(t: float) -> str:
    """A time for titles and legends, with a prefixed unit: '7.96 µs'."""
    factor, unit = _scale([t], "s")
    return f"{t / factor:.4g} {unit}"


def literal(text: str) -> str:
    """``text`` to be drawn as written: Matplotlib reads the text between two ``$`` as
    math (an unbalanced ``$\\frac{$`` in a deck's title would stop the figure), so every
    ``$`` is escaped. Every figure text that comes from the user (titles, probe, material
    and parameter names, values) goes through this."""
    return str(text).replace("$", r"\$")


TITLE_CHARACTERS_PER_INCH = 11.5


def figure_title(fig, heading: str, text: str) -> str:
    """The suptitle of ``fig``: the user's ``heading`` (a deck title may be long) wrapped
    to the figure's width, then the figure's own ``text``, both drawn literally."""
    width = max(40, int(fig.get_figwidth() * TITLE_CHARACTERS_PER_INCH))
    lines = textwrap.wrap(heading, width) if heading else []
    return literal("\n".join(lines + textwrap.wrap(text, width)))


def _title(ds) -> str:
    title = ds.attrs.get("title", "") if hasattr(ds, "attrs") else ""
    return str(title) if title else ""


def _new_figure(plt, n_rows: int, height: float, sharex=True):
    fig, axes = plt.subplots(n_rows, 1, sharex=sharex, figsize=(PROFILE_WIDTH, height),
                             layout="constrained", squeeze=False)
    return fig, list(axes[:, 0])
