"""Plots of a run: profiles, x-t wave diagrams, SCS(t), probe histories, spall/cavitation maps.

This is the only module of emuscl that imports matplotlib (STYLE.md, item 8: stepping
never plots, plotting never steps). It reads the run file of :mod:`emuscl.output` (an
:class:`xarray.Dataset` from :func:`emuscl.output.open_run`, or anything with the same
variables) and returns :class:`matplotlib.figure.Figure` objects:

* :func:`profiles` -- rho, u, p (and tau when there are solid cells) against x at one
  frame, cells as open circles as in the paper's Figs. 2-4, an optional exact solution as
  solid lines, material interfaces as dotted lines and open vacuums shaded.
* :func:`xt_diagram` -- a variable (default p) coloured in the (x, t) plane, with the
  material interfaces and the vacuum zones.
* :func:`scs` -- SCS(t): total, spall (solid), cavitation (water), interfaces (Fig. 10d),
  with the first openings from the event list marked.
* :func:`probes` -- probe histories u, p, x against t.
* :func:`zones` -- the spall/cavitation map in the x-t plane (Fig. 10e) from the events.
* :func:`run_plots` -- all of the above that apply, written as PNG files
  (``emuscl run --plots DIR``).

:func:`profiles`, :func:`xt_diagram` and :func:`zones` take ``coordinate="x"`` (position)
or ``"r"``: the paper's mass coordinate ``r = (1 / rho_ref) * integral of rho dx`` (the
run file's ``r`` / ``dr`` per cell, node r from :func:`r_nodes`; a vacuum has no mass and
is drawn as a band of fixed width at its node's r), and ``xlim=(a, b)``. :func:`run_plots`
picks the coordinate by :func:`auto_coordinate` (r when the x span grows more than 4-fold,
e.g. detonation products flying out into a vacuum boundary).
* :func:`exact_riemann_profiles` -- the exact solution of ``emuscl riemann --plot``.

Style: one rcParams dictionary (:data:`STYLE`) applied by the context manager
:func:`plot_style` around every figure; 6.5 in wide figures (a page width), PNGs at
150 dpi, axis labels with units (SI, with a prefix chosen per axis from the data, e.g.
``x (mm)``, ``p (GPa)``, ``t (µs)``), the greyscale-safe colour map ``cividis`` and line
styles / markers that stay distinct when printed in grey.

The Agg backend is selected inside the functions (``matplotlib.use("Agg")`` before the
first import of pyplot), so importing :mod:`emuscl.plot` costs nothing and plotting works
without a display; a process that imported pyplot already (a notebook) keeps its backend.
Figures are created through pyplot; :func:`run_plots` closes its own,
callers of the figure functions close the figures they get (``plt.close(fig)``).

Node and cell conventions (see :mod:`emuscl.output`): node ``i`` sits between cells
``i - 1`` and ``i``; cell ``j`` spans ``[x_plus[j], x_minus[j + 1]]``; an open vacuum at
node ``i`` spans ``[x_minus[i], x_plus[i]]``. A node is a material interface when the
``layer`` of its two cells differs; a vacuum there counts as "interface", one inside a
solid layer as spall, one inside a water layer as cavitation (the split of ``scs_solid``,
``scs_water``, ``scs_interface``).
"""

from __future__ import annotations

import contextlib
import math
import os
import re
import sys
import warnings
from pathlib import Path

import numpy as np

from .errors import InputError

__all__ = [
    "STYLE",
    "plot_style",
    "profiles",
    "xt_diagram",
    "scs",
    "probes",
    "zones",
    "run_plots",
    "exact_riemann_profiles",
    "exact_from_solution",
    "vacuum_intervals",
    "node_kinds",
    "r_nodes",
    "auto_coordinate",
    "save",
]

SOLID, WATER, GAS = 1, 2, 3  # phase codes of the run file (emuscl.materials)

#: Node kinds returned by :func:`node_kinds`.
BOUNDARY, SPALL, CAVITATION, INTERFACE, OTHER = 0, 1, 2, 3, 4
_KIND_NAMES = {
    SPALL: "spall (solid)",
    CAVITATION: "cavitation (water)",
    INTERFACE: "layer interface",
    OTHER: "other (gas)",
    BOUNDARY: "boundary",
}

DPI = 150
PROFILE_WIDTH = 6.5  # in: a page width (the paper's figures are about this wide)
PANEL_HEIGHT = 1.55  # in per stacked panel

#: The one rcParams dictionary of every emuscl figure (applied by :func:`plot_style`).
STYLE = {
    "figure.dpi": 100,
    "savefig.dpi": DPI,
    "savefig.bbox": "tight",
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
#: The horizontal coordinates of :func:`profiles`, :func:`xt_diagram` and :func:`zones`.
COORDINATES = ("x", "r")
#: Width of a vacuum drawn against r (a vacuum has no mass), as a fraction of the axis.
VACUUM_R_WIDTH = 0.004
#: :func:`auto_coordinate` picks r when the x span grows by more than this factor.
AUTO_R_RATIO = 4.0

_PREFIXES_UP = ((1e9, "G"), (1e6, "M"), (1e3, "k"), (1.0, ""))
_PREFIXES_DOWN = ((1.0, ""), (1e-3, "m"), (1e-6, "µ"), (1e-9, "n"))


# --------------------------------------------------------------------------------------
# style, backend, small helpers
# --------------------------------------------------------------------------------------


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


def save(fig, path) -> Path:
    """Write ``fig`` as PNG (150 dpi) to ``path``; an unwritable path is an InputError."""
    path = Path(path)
    with plot_style():
        try:
            fig.savefig(path, dpi=DPI)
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


def _title(ds) -> str:
    title = ds.attrs.get("title", "") if hasattr(ds, "attrs") else ""
    return str(title) if title else ""


def _values(ds, name: str) -> np.ndarray:
    return np.asarray(ds[name].values if hasattr(ds[name], "values") else ds[name])


def _has(ds, name: str) -> bool:
    try:
        return name in ds.variables if hasattr(ds, "variables") else name in ds
    except TypeError:
        return False


def _times(ds) -> np.ndarray:
    return np.asarray(_values(ds, "time"), dtype=float).ravel()


def _frame_index(ds, frame=None, time=None) -> int:
    times = _times(ds)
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


def _row(ds, name: str, k: int) -> np.ndarray:
    var = ds[name]
    if hasattr(var, "isel"):
        return np.asarray(var.isel(time=k).values)
    return np.asarray(var)[k]


def _interface_nodes(layer: np.ndarray) -> np.ndarray:
    """Nodes (1..n-1) whose two cells belong to different layers."""
    layer = np.asarray(layer)
    return np.flatnonzero(layer[1:] != layer[:-1]) + 1


def node_kinds(ds) -> np.ndarray:
    """Kind of every node: BOUNDARY, SPALL, CAVITATION, INTERFACE or OTHER.

    Interior nodes between two layers are INTERFACE; inside a layer, SPALL between two
    solid cells, CAVITATION between two water cells, OTHER otherwise (the split of
    ``scs_solid`` / ``scs_water`` / ``scs_interface``). Nodes 0 and n are BOUNDARY.
    """
    layer = np.asarray(_values(ds, "layer"))
    phase = np.asarray(_values(ds, "phase"))
    n = layer.size
    kinds = np.full(n + 1, BOUNDARY, dtype=np.int8)
    if n < 2:
        return kinds
    pl, pr = phase[:-1], phase[1:]
    inner = np.full(n - 1, OTHER, dtype=np.int8)
    inner[(pl == SOLID) & (pr == SOLID)] = SPALL
    inner[(pl == WATER) & (pr == WATER)] = CAVITATION
    inner[layer[:-1] != layer[1:]] = INTERFACE
    kinds[1:n] = inner
    return kinds


def _events(ds):
    if not _has(ds, "event_t"):
        z = np.zeros(0)
        return z, z.astype(int), z.astype(int), z.astype(int)
    return (np.asarray(_values(ds, "event_t"), dtype=float),
            np.asarray(_values(ds, "event_node"), dtype=int),
            np.asarray(_values(ds, "event_kind"), dtype=int),
            np.asarray(_values(ds, "event_cause"), dtype=int))


def _t_last(ds) -> float:
    t = float(_times(ds)[-1]) if _times(ds).size else 0.0
    if _has(ds, "t_step"):
        ts = np.asarray(_values(ds, "t_step"), dtype=float)
        if ts.size:
            t = max(t, float(ts[-1]))
    return t


def vacuum_intervals(ds) -> list[tuple[int, float, float, bool]]:
    """Open intervals of every vacuum from the event list: ``(node, t_open, t_close,
    still_open)``; a vacuum still open at the end closes at the run's last time."""
    t, node, kind, _ = _events(ds)
    t_end = _t_last(ds)
    opened: dict[int, float] = {}
    out: list[tuple[int, float, float, bool]] = []
    for ti, ni, ki in zip(t, node, kind):
        ni = int(ni)
        if ki == 1:
            opened.setdefault(ni, float(ti))
        elif ni in opened:
            out.append((ni, opened.pop(ni), float(ti), False))
    for ni, t0 in opened.items():
        out.append((ni, t0, max(t_end, t0), True))
    out.sort(key=lambda r: (r[1], r[0]))
    return out


def _first_openings(ds) -> dict[int, float]:
    """First opening time per node kind (SPALL, CAVITATION, INTERFACE, ...)."""
    t, node, kind, _ = _events(ds)
    if t.size == 0:
        return {}
    kinds = node_kinds(ds)
    first: dict[int, float] = {}
    for ti, ni, ki in zip(t, node, kind):
        if ki != 1 or not 0 <= ni < kinds.size:
            continue
        first.setdefault(int(kinds[ni]), float(ti))
    return first


def _probe_names(ds) -> list[str]:
    names = []
    variables = ds.variables if hasattr(ds, "variables") else ds
    for key in variables:
        m = re.fullmatch(r"probe_(.+)_u", str(key))
        if m and _has(ds, f"probe_{m.group(1)}_p") and _has(ds, f"probe_{m.group(1)}_x"):
            names.append(m.group(1))
    return names


def _new_figure(plt, n_rows: int, height: float, sharex=True):
    fig, axes = plt.subplots(n_rows, 1, sharex=sharex, figsize=(PROFILE_WIDTH, height),
                             layout="constrained", squeeze=False)
    return fig, list(axes[:, 0])


# --------------------------------------------------------------------------------------
# the horizontal coordinate: x or the mass coordinate r
# --------------------------------------------------------------------------------------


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
    if not (_has(ds, "r") and _has(ds, "dr")):
        raise ValueError("coordinate 'r' needs the run's r and dr (cell) variables")
    r = np.asarray(_values(ds, "r"), dtype=float).ravel()
    dr = np.asarray(_values(ds, "dr"), dtype=float).ravel()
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
    if not (_has(ds, "r") and _has(ds, "dr")):
        return "x"
    times = _times(ds)
    if times.size < 2:
        return "x"
    order = np.argsort(times, kind="stable")
    first, last = int(order[0]), int(order[-1])
    xp_name = "x_plus" if _has(ds, "x_plus") else "x_minus"
    span0 = _node_span(_row(ds, "x_minus", first), _row(ds, xp_name, first))
    span1 = _node_span(_row(ds, "x_minus", last), _row(ds, xp_name, last))
    return "r" if span0 > 0.0 and span1 > AUTO_R_RATIO * span0 else "x"


def _positions(ds, k: int, coordinate: str):
    """(cell centres, node x_minus, node x_plus) of frame k in the coordinate."""
    if coordinate == "r":
        nodes = r_nodes(ds)
        return np.asarray(_values(ds, "r"), dtype=float).ravel(), nodes, nodes
    return (_row(ds, "x", k).astype(float), _row(ds, "x_minus", k).astype(float),
            _row(ds, "x_plus", k).astype(float))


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


# --------------------------------------------------------------------------------------
# profiles
# --------------------------------------------------------------------------------------


def _shade_vacuums(ax, xm, xp, vac, factor, span, fixed_width=None):
    """Hatch open vacuums; ones too narrow to see get a heavy grey line.

    ``fixed_width`` (axis units): draw every vacuum as a band of that width centred on
    its node (the r coordinate, where a vacuum has no extent), with a grey centre line.
    """
    drawn = False
    for i in np.flatnonzero(np.asarray(vac) != 0):
        a, b = xm[i] / factor, xp[i] / factor
        if not (np.isfinite(a) and np.isfinite(b)) or b < a:
            continue
        if fixed_width is not None:
            mid = 0.5 * (a + b)
            ax.axvspan(mid - 0.5 * fixed_width, mid + 0.5 * fixed_width, zorder=0.5,
                       **_VACUUM_R_PATCH)
            ax.axvline(mid, zorder=0.6, **_VACUUM_R_LINE)
        elif b - a < 2e-3 * span:
            ax.axvline(0.5 * (a + b), color="0.55", lw=2.2, alpha=0.7, zorder=0.5)
        else:
            ax.axvspan(a, b, zorder=0.5, **_VACUUM_PATCH)
        drawn = True
    return drawn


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
             coordinate="x", xlim=None):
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
    it). Returns the Figure.
    """
    coordinate = _check_coordinate(coordinate)
    lim = _check_xlim(xlim)
    k = _frame_index(ds, frame, time)
    t = float(_times(ds)[k])
    phase = np.asarray(_values(ds, "phase"))
    names = ["rho", "u", "p"]
    if np.any(phase == SOLID) and _has(ds, "tau"):
        names.append("tau")
    cells = {name: _row(ds, name, k).astype(float) for name in names}
    pos, xm, xp = _positions(ds, k, coordinate)
    vac = _row(ds, "vacuum", k) if _has(ds, "vacuum") else np.zeros(xm.size, np.int8)
    interfaces = _interface_nodes(_values(ds, "layer"))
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
            fig.suptitle(f"{heading}\n{text}" if heading else text)
        else:
            axes[0].set_title(f"{text}; {note}" if note else text)
    return fig


def exact_from_solution(solution, t: float, x0: float = 0.0, extent_left=None,
                           extent_right=None, *, r0=None, rho_ref=None) -> dict:
    """The ``exact`` mapping of :func:`profiles` from a RiemannSolution at time t.

    With ``r0`` (the mass coordinate of the left end of the sampled material, m) and
    ``rho_ref`` (kg/m³) the mapping also has ``r``: ``r0 + (1 / rho_ref) * integral of rho
    dx`` along the samples (trapezoids; a jump is two samples at one x and adds nothing, a
    vacuum row adds nothing), for profiles against the mass coordinate.
    """
    x, rho, u, p = solution.eulerian(t, x0=x0, extent_left=extent_left,
                                     extent_right=extent_right)
    out = {"x": np.asarray(x), "rho": np.asarray(rho), "u": np.asarray(u),
           "p": np.asarray(p)}
    if r0 is not None and rho_ref is not None and out["x"].size:
        xs, rs = np.asarray(out["x"], dtype=float), np.asarray(out["rho"], dtype=float)
        ok = np.isfinite(rs[1:]) & np.isfinite(rs[:-1])
        dm = np.where(ok, 0.5 * (np.where(ok, rs[1:], 0.0) + np.where(ok, rs[:-1], 0.0))
                      * np.diff(xs), 0.0)
        out["r"] = float(r0) + np.concatenate([[0.0], np.cumsum(dm)]) / float(rho_ref)
    return out


def exact_riemann_profiles(solution, t: float, path, *, title: str = "", x0: float = 0.0,
                           extent_left=None, extent_right=None) -> Path:
    """Draw an exact Riemann solution (rho, u, p against x at t) into the PNG ``path``.

    Used by ``emuscl riemann --plot FILE.png --time T``. An open vacuum (the NaN row of
    ``eulerian``) is hatched between its two borders; otherwise the contact
    (x0 + u* t) is a dotted line.
    """
    ex = exact_from_solution(solution, t, x0, extent_left, extent_right)
    names = ("rho", "u", "p")
    with plot_style() as plt:
        fig, axes = _new_figure(plt, 3, 0.7 + PANEL_HEIGHT * 3)
        try:
            xf, xunit = _scale(ex["x"], "m")
            gap = np.flatnonzero(~np.isfinite(ex["p"]))
            for a, name in zip(axes, names):
                _, unit, prefixed = _VAR_INFO[name]
                vf, vunit = _scale(ex[name], unit, prefixed)
                a.plot(ex["x"] / xf, ex[name] / vf, color="black", lw=1.2, label="exact")
                for i in gap:
                    if 0 < i < ex["x"].size - 1:
                        a.axvspan(ex["x"][i - 1] / xf, ex["x"][i + 1] / xf, zorder=0.5,
                                  **_VACUUM_PATCH)
                if not gap.size and getattr(solution, "u_star", None) is not None:
                    a.axvline((x0 + t * solution.u_star) / xf, **_INTERFACE_LINE)  # contact
                a.set_ylabel(_label(name, vunit))
            axes[-1].set_xlabel(_label("x", xunit))
            text = f"exact solution, t = {_fmt_time(t)}"
            fig.suptitle(f"{title}\n{text}" if title else text)
            save(fig, path)
        finally:
            plt.close(fig)
    return Path(path)


# --------------------------------------------------------------------------------------
# x-t diagram
# --------------------------------------------------------------------------------------


def _frame_arrays(src, variable: str):
    """times (nt), x_minus/x_plus/vacuum (nt, n+1), values (nt, n) of a frame source."""
    times = np.asarray(_values(src, "time"), dtype=float).ravel()
    xm = np.asarray(_values(src, "x_minus"), dtype=float)
    xp = np.asarray(_values(src, "x_plus"), dtype=float) if _has(src, "x_plus") else xm
    vac = (np.asarray(_values(src, "vacuum")) if _has(src, "vacuum")
           else np.zeros(xm.shape, dtype=np.int8))
    vals = np.asarray(_values(src, variable), dtype=float)
    if xm.ndim != 2 or vals.ndim != 2 or xm.shape[0] != times.size \
            or vals.shape != (times.size, xm.shape[1] - 1):
        raise ValueError(f"history: expected time (nt), x_minus (nt, n+1) and {variable} "
                         f"(nt, n); got {times.shape}, {xm.shape}, {vals.shape}")
    order = np.argsort(times, kind="stable")
    return times[order], xm[order], xp[order], vac[order], vals[order]


def xt_diagram(ds, variable: str = "p", *, history=None, title=None, coordinate="x",
               xlim=None):
    """A wave diagram: ``variable`` (p, rho, u, e or tau) coloured in the (x, t) plane.

    x runs horizontally and t upwards, as in the paper. The picture is built from the
    *frames only* (the step histories hold no profiles): frame k colours the band of
    time between the midpoints to its neighbouring frames, on a mesh whose cell edges
    (x_plus / x_minus of the nodes) move linearly in time between frames, so the mesh
    follows the material. With the run's default frames (t = 0 and t_end) the picture is
    two bands -- add frames to the deck (``run.frames``, e.g. 50-200 evenly spaced
    times) for a readable diagram, or pass ``history``: a denser sampling with the same
    frame variables (``time``, ``x_minus``, ``x_plus``, ``vacuum``, ``variable`` on
    (time, node) / (time, cell)), e.g. the Dataset of a rerun with more frames, or a
    mapping of numpy arrays. Material interfaces are black lines (node trajectories),
    open vacuums white with hatching.

    ``coordinate="r"``: the (r, t) plane instead, r the mass coordinate (see
    :func:`profiles`; the cells of ``ds``, fixed in r): the cells are columns, the
    material interfaces vertical lines at their node's r, and an open vacuum (no mass) a
    hatched white band of fixed width (:data:`VACUUM_R_WIDTH` of the axis) centred on its
    node for the frames it is open in. ``xlim=(a, b)`` (m of the coordinate) limits the
    horizontal range; the colour scale then fits the cells in it.
    """
    if variable not in ("p", "rho", "u", "e", "tau"):
        raise ValueError(f"variable must be one of p, rho, u, e, tau (got {variable!r})")
    coordinate = _check_coordinate(coordinate)
    lim = _check_xlim(xlim)
    src = ds if history is None else history
    times, xm, xp, vac, vals = _frame_arrays(src, variable)
    nt, nn = xm.shape
    if nt < 2:
        raise ValueError("an x-t diagram needs at least two frames (add run.frames)")
    n = nn - 1
    layer = np.asarray(_values(ds, "layer"))
    interfaces = _interface_nodes(layer) if layer.size == n else np.zeros(0, int)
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
        mesh = a.pcolormesh(X / xf, T / tf, np.ma.masked_invalid(C / vf), cmap="cividis",
                            shading="flat", rasterized=True,
                            vmin=(finite.min() / vf if finite.size else None),
                            vmax=(finite.max() / vf if finite.size else None))
        cbar = fig.colorbar(mesh, ax=a, pad=0.02, aspect=30)
        cbar.set_label(_label(variable, vunit))
        handles = []
        # vacuum quads (gap columns where the frame has the vacuum open)
        kk, ii = np.nonzero(vac != 0)
        if kk.size:
            if coordinate == "r":
                polys = []
                for k, i in zip(kk, ii):
                    c = X[k, 2 * i] / xf
                    polys.append(((c - 0.5 * band, tb[k] / tf), (c + 0.5 * band, tb[k] / tf),
                                  (c + 0.5 * band, tb[k + 1] / tf),
                                  (c - 0.5 * band, tb[k + 1] / tf)))
                label = "vacuum (open in the frame; at its node's r)"
            else:
                polys = [((X[k, 2 * i] / xf, tb[k] / tf), (X[k, 2 * i + 1] / xf, tb[k] / tf),
                          (X[k + 1, 2 * i + 1] / xf, tb[k + 1] / tf),
                          (X[k + 1, 2 * i] / xf, tb[k + 1] / tf)) for k, i in zip(kk, ii)]
                label = "vacuum (open in the frame)"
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
        text = f"{symbol} in the {plane} plane from {nt} frames" + (
            "" if nt >= 10 else " (coarse: add run.frames)")
        fig.suptitle(f"{heading}\n{text}" if heading else text)
    return fig


# --------------------------------------------------------------------------------------
# SCS(t)
# --------------------------------------------------------------------------------------


def scs(ds, *, title=None):
    """SCS(t): the sum of vacuum widths, total and split into spall (solid), cavitation
    (water) and layer interfaces, against t (the paper's Fig. 10d), with the first
    opening of each kind (from the event list, exact in time) marked on the t axis."""
    t = np.asarray(_values(ds, "t_step"), dtype=float) if _has(ds, "t_step") else np.zeros(0)
    series = [("scs", "total"), ("scs_solid", "spall (solid)"),
              ("scs_water", "cavitation (water)"), ("scs_interface", "layer interfaces")]
    data = {key: np.asarray(_values(ds, key), dtype=float) for key, _ in series
            if _has(ds, key)}
    first = _first_openings(ds)
    all_y = np.concatenate([v for v in data.values()] + [np.zeros(1)])
    yf, yunit = _scale(all_y, "m")
    t_ref = np.concatenate([t, np.asarray(list(first.values()), dtype=float), [_t_last(ds)]])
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
            a.set_xlim(0.0 if t[0] >= 0 else t[0] / tf, _t_last(ds) / tf)
        a.set_ylim(bottom=0.0)
        a.legend(loc="upper left")
        if not first:
            a.text(0.98, 0.9, "no vacuum opened", transform=a.transAxes, ha="right",
                   va="top", fontsize=8, color="0.3")
        heading = _title(ds) if title is None else title
        text = "SCS: sum of the vacuum widths"
        fig.suptitle(f"{heading}\n{text}" if heading else text)
    return fig


# --------------------------------------------------------------------------------------
# probes
# --------------------------------------------------------------------------------------


def probes(ds, *, title=None):
    """Probe histories u, p, x against t, one line style per probe (three panels)."""
    names = _probe_names(ds)
    if not names:
        raise ValueError("the run has no probes")
    t = np.asarray(_values(ds, "t_step"), dtype=float)
    hist = {name: {q: np.asarray(_values(ds, f"probe_{name}_{q}"), dtype=float)
                   for q in ("u", "p", "x")} for name in names}
    tf, tunit = _scale(t, "s")
    with plot_style() as plt:
        fig, axes = _new_figure(plt, 3, 0.7 + PANEL_HEIGHT * 3)
        for a, q in zip(axes, ("u", "p", "x")):
            _, unit, prefixed = _VAR_INFO[q]
            vf, vunit = _scale(np.concatenate([hist[n][q] for n in names]), unit, prefixed)
            for j, name in enumerate(names):
                color, ls, _ = SERIES[j % len(SERIES)]
                a.plot(t / tf, hist[name][q] / vf, color=color, ls=ls, lw=1.2, label=name)
            a.set_ylabel(_label(q, vunit))
        axes[-1].set_xlabel(_label("t", tunit))
        if t.size:
            axes[-1].set_xlim(min(t[0], 0.0) / tf, t[-1] / tf)
        axes[0].legend(loc="best", ncols=min(len(names), 3))
        heading = _title(ds) if title is None else title
        text = "probe histories"
        fig.suptitle(f"{heading}\n{text}" if heading else text)
    return fig


# --------------------------------------------------------------------------------------
# spall / cavitation zones
# --------------------------------------------------------------------------------------


#: Segment and marker styles of :func:`zones` per node kind: distinct in greyscale
#: (black / mid grey-blue / light grey, grey levels 0, 0.48, 0.7), by width and marker.
ZONE_STYLES = {SPALL: dict(color="black", marker="^", lw=1.8, mfc="black"),
               CAVITATION: dict(color="#5b7fb0", marker="o", lw=1.4, mfc="white"),
               INTERFACE: dict(color="0.7", marker="s", lw=2.4, mfc="0.7"),
               OTHER: dict(color="0.35", marker="x", lw=1.0, mfc="0.35"),
               BOUNDARY: dict(color="0.35", marker="x", lw=1.0, mfc="0.35")}

#: Markers at the openings in :func:`zones` only up to this many openings of a kind
#: (beyond, the markers merge into a smear over the stripes).
ZONE_MARKERS_MAX = 300


def zones(ds, *, title=None, coordinate="x", xlim=None):
    """The spall/cavitation map in the x-t (or r-t) plane (the paper's Fig. 10e).

    Every vacuum opening of the event list is drawn as a segment along its node's path
    from the opening time to the closing time (or the end of the run): x horizontal, t
    upwards, the node's position (x_minus) interpolated linearly between frames. With
    ``coordinate="r"`` (the mass coordinate, see :func:`profiles`) a node stays at its r,
    so every opening is a vertical segment and the zones read as stripes, as in the
    paper's figure. A marker sits at each opening (for kinds with at most
    :data:`ZONE_MARKERS_MAX` openings); spall (solid), cavitation (water) and
    layer-interface openings differ in grey level, line width and marker. Material
    interfaces are thin grey lines, the domain ends dashed. ``xlim=(a, b)`` (m of the
    coordinate) limits the horizontal range.
    """
    coordinate = _check_coordinate(coordinate)
    lim = _check_xlim(xlim)
    times = _times(ds)
    order = np.argsort(times, kind="stable")
    times = times[order]
    if coordinate == "r":
        nodes = r_nodes(ds)
        xm_all = np.broadcast_to(nodes, (times.size, nodes.size))
    else:
        xm_all = np.asarray(_values(ds, "x_minus"), dtype=float)[order]
    kinds = node_kinds(ds)
    intervals = vacuum_intervals(ds)
    interfaces = _interface_nodes(_values(ds, "layer"))
    t_end = _t_last(ds)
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
        for node, t0, t1, _still in intervals:
            inner = times[(times > t0) & (times < t1)] if coordinate == "x" else []
            tt = np.concatenate([[t0], inner, [t1]])
            seg = np.column_stack([x_at(node, tt) / xf, tt / tf])
            by_kind.setdefault(int(kinds[node]), []).append(seg)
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
            labels.append(f"{_KIND_NAMES[kind]}: {len(segs)} opening"
                          f"{'s' if len(segs) != 1 else ''}")
        if interfaces.size:
            handles.append(Line2D([], [], color="0.6", lw=0.8))
            labels.append("material interface")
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
        fig.suptitle(f"{heading}\n{text}" if heading else text)
    return fig


# --------------------------------------------------------------------------------------
# run_plots, the exact overlay
# --------------------------------------------------------------------------------------


def _time_tag(t: float) -> str:
    return f"{t:.3e}s"


def _exact_overlay(ds, problem):
    """A function t -> (exact mapping or None, note) for a Riemann deck, else None.

    The exact solution is drawn only when the frame at t = 0 holds the deck's two states
    (a run with overridden states is not the deck's Riemann problem), and only while no
    wave has reached a non-transmissive end of the domain.
    """
    if problem is None:
        return None
    try:
        from . import deck as deck_module

        if not deck_module.is_riemann_deck(problem):
            return None
        (mat_l, state_l), (mat_r, state_r) = deck_module.riemann_layers(problem)
        from .riemann import solution as solution_module
    except Exception as exc:  # the overlay is optional: report, never fail the plots
        warnings.warn(f"exact overlay skipped: {exc}", RuntimeWarning, stacklevel=3)
        return None
    times = _times(ds)
    layer = np.asarray(_values(ds, "layer"))
    k0 = int(np.argmin(np.abs(times)))
    if times.size == 0 or times[k0] != 0.0 or not np.any(layer == 0) or not np.any(layer == 1):
        return None
    # initial states of the run vs the deck
    for lay, state in ((0, state_l), (1, state_r)):
        sel = layer == lay
        for key in ("rho", "u", "p"):
            vals = _row(ds, key, k0)[sel]
            ref = float(state[key])
            scale = max(abs(float(state_l[key])), abs(float(state_r[key])))
            if key == "u":
                c = math.sqrt(max(abs(float(state_l["p"])) / float(state_l["rho"]),
                                  abs(float(state_r["p"])) / float(state_r["rho"]), 0.0))
                scale = max(scale, c)
            tol = 1e-3 * scale + 1e-300
            if np.any(np.abs(vals - ref) > tol):
                return None
    iface = _interface_nodes(layer)
    xm0 = _row(ds, "x_minus", k0).astype(float)
    xp0 = _row(ds, "x_plus", k0).astype(float)
    if iface.size != 1:
        return None
    x0 = float(xm0[iface[0]])
    ext_l = x0 - float(xp0[0])
    ext_r = float(xm0[-1]) - x0
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            sol = solution_module.solve((mat_l, state_l), (mat_r, state_r))
    except Exception as exc:
        warnings.warn(f"exact overlay skipped: the Riemann solver failed: {exc}",
                      RuntimeWarning, stacklevel=3)
        return None
    kinds = (problem.boundary_left.kind, problem.boundary_right.kind)
    rho_ref = _ref_density(ds)
    try:
        r0 = float(r_nodes(ds)[0]) if rho_ref is not None else None
    except ValueError:
        r0 = None

    def exact_at(t: float):
        if t <= 0.0:
            return None, ""
        try:
            need_l, need_r = sol.extents_for(t, margin=0.0)
            reached = [side for side, need, have, kind in
                       (("left", need_l, ext_l, kinds[0]), ("right", need_r, ext_r, kinds[1]))
                       if kind != "transmissive" and need > have]
            if reached:
                return None, f"exact omitted: waves reached the {' and '.join(reached)} end"
            return exact_from_solution(sol, t, x0, ext_l, ext_r, r0=r0, rho_ref=rho_ref), ""
        except Exception as exc:  # pragma: no cover - defensive
            return None, f"exact omitted: {' '.join(str(exc).split())}"

    return exact_at


def _ensure_dir(directory) -> Path:
    directory = Path(directory)
    try:
        directory.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"{directory}: cannot create the plot directory: "
                         f"{exc.strerror or exc}") from None
    return directory


def _write(fig, path: Path, files: list) -> None:
    plt = _pyplot()
    try:
        save(fig, path)
    finally:
        plt.close(fig)
    files.append(path)


def _applicable(ds) -> list[str]:
    kinds = ["profiles"]
    if _times(ds).size >= 2:
        kinds.append("xt")
    if _events(ds)[0].size:
        kinds += ["scs", "zones"]
    if _probe_names(ds):
        kinds.append("probes")
    return kinds


def _write_kinds(ds, problem, directory, kinds, coordinate=None) -> list[Path]:
    """Write ``kinds``; ``coordinate`` None picks it by :func:`auto_coordinate` and, when
    that gives r, adds the last frame's profiles against x (``..._x.png``)."""
    directory = _ensure_dir(directory)
    auto = coordinate is None
    coordinate = auto_coordinate(ds) if auto else _check_coordinate(coordinate)
    files: list[Path] = []
    if "profiles" in kinds:
        exact_at = _exact_overlay(ds, problem)
        times = _times(ds)
        tags = [_time_tag(float(t)) for t in times]
        duplicate = len(set(tags)) != len(tags)
        last = int(np.argmax(times)) if times.size else -1
        for k, t in enumerate(times):
            exact, note = (None, "") if exact_at is None else exact_at(float(t))
            heading = _title(ds)
            if note:
                heading = f"{heading}; {note}" if heading else note
            stem = f"profiles_t{tags[k]}" + (f"_{k:04d}" if duplicate else "")
            fig = profiles(ds, k, exact=exact, title=heading, coordinate=coordinate)
            _write(fig, directory / f"{stem}.png", files)
            if auto and coordinate == "r" and k == last:
                fig = profiles(ds, k, exact=exact, title=heading, coordinate="x")
                _write(fig, directory / f"{stem}_x.png", files)
    if "xt" in kinds:
        _write(xt_diagram(ds, coordinate=coordinate), directory / "xt.png", files)
    if "scs" in kinds:
        _write(scs(ds), directory / "scs.png", files)
    if "zones" in kinds:
        _write(zones(ds, coordinate=coordinate), directory / "zones.png", files)
    if "probes" in kinds:
        _write(probes(ds), directory / "probes.png", files)
    return files


def run_plots(ds, problem, directory, *, coordinate=None) -> list[Path]:
    """Write the standard plots of a run into ``directory``; returns the files written.

    ``profiles_t<time>s.png`` per frame (time in s, scientific, e.g.
    ``profiles_t5.070e-04s.png``; with the exact solution overlaid when ``problem`` is a
    Riemann deck), ``xt.png`` (pressure in the x-t plane; at least two frames),
    ``scs.png`` and ``zones.png`` if a vacuum ever opened, ``probes.png`` if the run has
    probes. ``ds`` is the run Dataset (or the path of a run file); ``problem`` the
    :class:`emuscl.deck.Problem` (or None: no exact overlay).

    The horizontal coordinate of the profiles, ``xt.png`` and ``zones.png``
    (``coordinate``: ``"x"``, ``"r"`` or None) is by default chosen automatically
    (:func:`auto_coordinate`): the mass coordinate r when the x span of the last frame
    (all nodes, vacuums included) exceeds 4 times the x span of the first frame --
    material expanding into a vacuum boundary, e.g. detonation products flying out tens
    of metres while the plate and water of interest stay within a few, would squeeze the
    interesting part against one edge -- and x otherwise. When r is chosen so, the last
    frame's profiles are *also* written against x, as ``profiles_t<time>s_x.png``. An
    explicit ``coordinate`` is used for every plot, without the extra file.
    """
    if isinstance(ds, (str, os.PathLike)):
        from .output import open_run

        with open_run(ds) as opened:
            return run_plots(opened, problem, directory, coordinate=coordinate)
    return _write_kinds(ds, problem, directory, _applicable(ds), coordinate)

