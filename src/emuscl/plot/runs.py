"""The standard plots of a run as PNG files (``emuscl run --plots DIR``), with the exact
solution overlaid on the profiles of a Riemann deck."""

from __future__ import annotations

import math
import os
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..analysis import (
    events, frame_times, frame_values, interface_nodes, probe_names, riemann_states, variable,
)
from ..errors import InputError
from ..output.schema import PLANAR, run_geometry
from .coordinates import _check_coordinate, _ref_density, auto_coordinate, r_nodes
from .histories import probes, scs
from .profiles import profiles
from .riemann import exact_from_solution
from .style import _pyplot, _title, save
from .xt import xt_diagram
from .zones import zones


#: Frames drawn as profiles by default: the first, the last and evenly chosen ones between,
#: this many in all.
DEFAULT_PROFILE_FRAMES = 6

#: The forms of ``--profiles`` (:func:`select_frames`).
PROFILES_HELP = ("which frames get a profile plot: all, every:N, a comma list of first, "
                 "last and frame indices (e.g. first,last or 0,5,-1), or default (the first, "
                 f"the last and evenly spaced ones between, {DEFAULT_PROFILE_FRAMES} in all)")


def parse_profiles(text) -> tuple:
    """``--profiles`` as a selection: ``("default",)``, ``("all",)``, ``("every", N)`` or
    ``("list", items)`` (items: ``"first"``, ``"last"`` or int); ValueError if malformed."""
    spec = "default" if text is None else str(text).strip().lower()
    if spec in ("default", "all"):
        return (spec,)
    if spec.startswith("every:"):
        try:
            n = int(spec[len("every:"):])
        except ValueError:
            n = 0
        if n < 1:
            raise ValueError(f"--profiles {text!r}: every:N needs a whole N >= 1")
        return ("every", n)
    items = []
    for part in spec.split(","):
        part = part.strip()
        if part in ("first", "last"):
            items.append(part)
            continue
        try:
            items.append(int(part))
        except ValueError:
            raise ValueError(f"--profiles {text!r}: expected all, every:N, or a comma list "
                             "of first, last and frame indices") from None
    return ("list", tuple(items))


def select_frames(selection, n_frames: int) -> list[int]:
    """The frame indices (sorted, distinct) of a :func:`parse_profiles` selection (or its
    text) among ``n_frames`` frames in time order; an index out of range is a ValueError."""
    if not isinstance(selection, tuple):
        selection = parse_profiles(selection)
    if n_frames <= 0:
        return []
    kind = selection[0]
    if kind == "all":
        return list(range(n_frames))
    if kind == "every":
        return sorted(set(range(0, n_frames, selection[1])) | {n_frames - 1})
    if kind == "default":
        count = min(n_frames, DEFAULT_PROFILE_FRAMES)
        return sorted({int(round(v)) for v in np.linspace(0, n_frames - 1, count)})
    chosen = set()
    for item in selection[1]:
        index = {"first": 0, "last": n_frames - 1}.get(item, item)
        if not -n_frames <= index < n_frames:
            raise ValueError(f"--profiles: frame {item} out of range (the run has "
                             f"{n_frames} frames, 0 to {n_frames - 1})")
        chosen.add(index % n_frames)
    return sorted(chosen)


def profile_name(k: int, n_frames: int) -> str:
    """``profile_007`` for frame 7: zero-padded so that the names sort in time order."""
    return f"profile_{k:0{max(3, len(str(max(n_frames - 1, 0))))}d}"


def exact_overlay(ds, problem):
    """A function t -> (exact mapping or None, note) for a Riemann deck, else None.

    The exact solution is drawn only when the frame at t = 0 holds the deck's two states
    (a run with overridden states is not the deck's Riemann problem), and only while no
    wave has reached a non-transmissive end of the domain. Off the planar case there is
    none to draw (the Riemann solution is planar): the note says so.
    """
    if problem is None:
        return None
    geometry = run_geometry(ds.attrs)
    if geometry != PLANAR:
        note = f"no exact overlay off planar (the Riemann solution is planar; {geometry} run)"
        return lambda t: (None, note)
    try:
        states = riemann_states(problem)
        if states is None:
            return None
        (mat_l, state_l), (mat_r, state_r) = states
        from ..riemann.solution import solve
    except Exception as exc:  # the overlay is optional: report, never fail the plots
        warnings.warn(f"exact overlay skipped: {exc}", RuntimeWarning, stacklevel=3)
        return None
    times = frame_times(ds)
    layer = np.asarray(variable(ds, "layer"))
    k0 = int(np.argmin(np.abs(times)))
    if times.size == 0 or times[k0] != 0.0 or not np.any(layer == 0) or not np.any(layer == 1):
        return None
    # initial states of the run vs the deck
    for lay, state in ((0, state_l), (1, state_r)):
        sel = layer == lay
        for key in ("rho", "u", "p"):
            vals = frame_values(ds, key, k0)[sel]
            ref = float(state[key])
            scale = max(abs(float(state_l[key])), abs(float(state_r[key])))
            if key == "u":
                c = math.sqrt(max(abs(float(state_l["p"])) / float(state_l["rho"]),
                                  abs(float(state_r["p"])) / float(state_r["rho"]), 0.0))
                scale = max(scale, c)
            tol = 1e-3 * scale + 1e-300
            if np.any(np.abs(vals - ref) > tol):
                return None
    iface = interface_nodes(layer)
    xm0 = frame_values(ds, "x_minus", k0).astype(float)
    xp0 = frame_values(ds, "x_plus", k0).astype(float)
    if iface.size != 1:
        return None
    x0 = float(xm0[iface[0]])
    ext_l = x0 - float(xp0[0])
    ext_r = float(xm0[-1]) - x0
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            sol = solve((mat_l, state_l), (mat_r, state_r))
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


@dataclass(frozen=True)
class PlotOptions:
    """The choices of ``emuscl plot`` / ``emuscl run --plots`` beyond the kinds:
    ``profiles`` (:func:`select_frames`), ``variable`` of the x-t diagram (default p),
    ``xlim`` (m of the coordinate: profiles, x-t, zones), ``ylim`` (SI units of
    ``variable``: the value axis of its profile and probe panels, the colour range of
    the x-t diagram), ``probes`` (names; default all), ``format`` (png, pdf or svg) and
    ``dpi`` (default :data:`emuscl.plot.style.DPI`)."""

    profiles: object = None
    variable: str | None = None
    xlim: tuple | None = None
    ylim: tuple | None = None
    probes: tuple | None = None
    format: str = "png"
    dpi: float | None = None


def _write(fig, path: Path, files: list, dpi=None) -> None:
    plt = _pyplot()
    try:
        save(fig, path, dpi=dpi)
    finally:
        plt.close(fig)
    files.append(path)


def _applicable(ds) -> list[str]:
    kinds = ["profiles"]
    if frame_times(ds).size >= 2:
        kinds.append("xt")
    if events(ds)[0].size:
        kinds += ["scs", "zones"]
    if probe_names(ds):
        kinds.append("probes")
    return kinds


def _write_kinds(ds, problem, directory, kinds, coordinate=None, options=None) -> list[Path]:
    """Write ``kinds``; ``coordinate`` None picks it by :func:`auto_coordinate` and, when
    that gives r, adds the last frame's profiles against x (``..._x.png``). ``options``:
    a :class:`PlotOptions` (default: all defaults)."""
    options = PlotOptions() if options is None else options
    directory = _ensure_dir(directory)
    auto = coordinate is None
    coordinate = auto_coordinate(ds) if auto else _check_coordinate(coordinate)
    files: list[Path] = []
    ext = options.format
    dpi = options.dpi
    var = options.variable
    prof_var = var if var in ("rho", "u", "p", "e", "tau") else None
    probe_var = var if var in ("u", "p", "x") else None
    if "profiles" in kinds:
        exact_at = exact_overlay(ds, problem)
        times = frame_times(ds)
        order = np.argsort(times, kind="stable")  # frame indices are in time order
        chosen = select_frames(options.profiles, times.size)
        last = int(order[-1]) if times.size else -1
        for j in chosen:
            k = int(order[j])
            t = float(times[k])
            exact, note = (None, "") if exact_at is None else exact_at(t)
            heading = _title(ds)
            if note:
                heading = f"{heading}; {note}" if heading else note
            stem = profile_name(j, times.size)
            fig = profiles(ds, k, exact=exact, title=heading, coordinate=coordinate,
                           xlim=options.xlim, variable=prof_var,
                           ylim=options.ylim if prof_var else None)
            _write(fig, directory / f"{stem}.{ext}", files, dpi)
            if auto and coordinate == "r" and k == last:
                fig = profiles(ds, k, exact=exact, title=heading, coordinate="x",
                               variable=prof_var, ylim=options.ylim if prof_var else None)
                _write(fig, directory / f"{stem}_x.{ext}", files, dpi)
    if "xt" in kinds:
        xt_var = prof_var or "p"
        fig = xt_diagram(ds, xt_var, coordinate=coordinate, xlim=options.xlim,
                         clim=options.ylim if prof_var else None)
        _write(fig, directory / f"xt.{ext}", files, dpi)
    if "scs" in kinds:
        _write(scs(ds), directory / f"scs.{ext}", files, dpi)
    if "zones" in kinds:
        _write(zones(ds, coordinate=coordinate, xlim=options.xlim),
               directory / f"zones.{ext}", files, dpi)
    if "probes" in kinds:
        _write(probes(ds, names=options.probes,
                      quantities=(probe_var,) if probe_var else None,
                      ylim=options.ylim if probe_var else None),
               directory / f"probes.{ext}", files, dpi)
    return files


def run_plots(ds, problem, directory, *, coordinate=None, profiles_spec=None) -> list[Path]:
    """Write the standard plots of a run into ``directory``; returns the files written.

    ``profile_NNN.png`` for the frames ``profiles_spec`` chooses (:func:`select_frames`;
    default: the first, the last and evenly spaced ones between, 6 in all; NNN the frame
    index in time order, zero-padded so that the names sort in time; the time is in the
    title; with the exact solution overlaid when ``problem`` is a Riemann deck), ``xt.png`` (pressure in the x-t plane; at least two frames),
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
    frame's profiles are *also* written against x, as ``profile_NNN_x.png``. An
    explicit ``coordinate`` is used for every plot, without the extra file.
    """
    if isinstance(ds, (str, os.PathLike)):
        from ..output import open_run

        with open_run(ds) as opened:
            return run_plots(opened, problem, directory, coordinate=coordinate,
                             profiles_spec=profiles_spec)
    return _write_kinds(ds, problem, directory, _applicable(ds), coordinate,
                        PlotOptions(profiles=profiles_spec))
