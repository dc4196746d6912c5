"""The exact solution of a Riemann problem: as the ``exact`` overlay of
:func:`emuscl.plot.profiles`, and as a figure of its own (``emuscl riemann --plot``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InputError
from .style import (
    _INTERFACE_LINE, _VACUUM_PATCH, _VAR_INFO, PANEL_HEIGHT, _fmt_time, _label, _new_figure,
    _scale, figure_title, plot_style, save,
)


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
            fig.suptitle(figure_title(fig, title, text))
            save(fig, path)
        finally:
            plt.close(fig)
    return Path(path)


def riemann_figure(solution, t: float, path, title: str, x0: float,
                   extent_left: float | None, extent_right: float | None) -> Path:
    """Draw rho, u, p of ``solution`` against x at time t into the PNG ``path``
    (``emuscl riemann --plot FILE.png --time T``); an unwritable path is an InputError."""
    try:
        return exact_riemann_profiles(solution, t, path, title=title, x0=x0,
                                      extent_left=extent_left, extent_right=extent_right)
    except OSError as exc:
        raise InputError(f"{path}: cannot write the plot: {exc.strerror or exc}") from None
