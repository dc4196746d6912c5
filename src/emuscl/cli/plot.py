"""``emuscl plot RESULT.nc [--kind K] [--coordinate x|r] [-o DIR]``: plots of a result file.

The command looks at the file itself: a sweep result (a ``status`` variable, no ``time``
dimension) gets the sweep figures (``emuscl.sweep.plot_sweep``), a run file the run
figures of :mod:`emuscl.plot` -- every kind that applies, or the one ``--kind``, with the
exact solution overlaid when the deck stored in the file is a Riemann deck. The plots go
to DIR (default: ``OUT_plots`` next to the file); their names are printed, one a line.
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path

from ..errors import InputError

#: The library module the command runs (a build without it reports the command unavailable).
LIBRARY = "emuscl.plot"

KINDS = ("profiles", "xt", "scs", "probes", "zones")

#: The variables that make a file a run file.
RUN_VARIABLES = ("x", "rho", "u", "p", "x_minus", "x_plus", "layer", "phase")


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("plot", help="plot a run's output",
                              description="Plot profiles, x-t wave diagrams, SCS(t), probe "
                              "histories or spall/cavitation zones from a run's output.")
    p.add_argument("result", metavar="OUT.nc", help="output of 'emuscl run'")
    p.add_argument("--kind", choices=KINDS, help="one kind of plot (default: all)")
    p.add_argument("--coordinate", choices=("x", "r"), default=None,
                   help="horizontal coordinate of profiles, xt and zones: x, or r the "
                   "mass coordinate (default: automatic, r when the x span grows more "
                   "than 4-fold)")
    p.add_argument("-o", "--output", metavar="DIR", help="directory for the plots")


def main(args) -> int:
    """Write the plots of ``args.result``; a missing or unreadable file, or a kind the
    run has no data for (``probes`` without probes, ``xt`` with one frame), is an
    :class:`~emuscl.errors.InputError`."""
    path = os.fspath(args.result)
    directory = Path(args.output or Path(path).parent / (Path(path).stem + "_plots"))
    ds = _open_result(path)
    try:
        if "status" in ds.variables and "time" not in ds.dims:
            files = _sweep_plots(ds, directory)
        else:
            files = _run_plots(ds, path, directory, args.kind, args.coordinate)
    finally:
        ds.close()
    for f in files:
        print(f)
    return 0


def _run_plots(ds, path: str, directory: Path, kind: str | None, coordinate: str | None) -> list:
    from ..plot import _applicable, _write_kinds

    missing = [v for v in RUN_VARIABLES if v not in ds.variables]
    if missing or "time" not in ds.dims:
        raise InputError(f"{path}: not an emuscl run file (missing "
                         f"{', '.join(missing) or 'the time dimension'})")
    if ds.sizes["time"] == 0:
        raise InputError(f"{path}: the run has no frames")
    applicable = _applicable(ds)
    if kind is None:
        kinds = applicable
    else:
        if kind == "probes" and "probes" not in applicable:
            raise InputError(f"{path}: --kind probes: the run has no probes")
        if kind == "xt" and "xt" not in applicable:
            raise InputError(f"{path}: --kind xt: the run has only one frame")
        kinds = [kind]
    if coordinate == "r" and not ("r" in ds.variables and "dr" in ds.variables):
        raise InputError(f"{path}: --coordinate r: the file has no r and dr")
    problem = _problem_from_ds(ds, path) if "profiles" in kinds else None
    return _write_kinds(ds, problem, directory, kinds, coordinate)


def _problem_from_ds(ds, path):
    """The deck stored in the run file, resolved (None if it does not resolve)."""
    text = ds.attrs.get("deck", "")
    if not text:
        return None
    try:
        from ..deck import parse_deck

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return parse_deck(str(text), f"{path}: deck attribute", Path(path).resolve().parent)
    except Exception:
        return None


def _open_result(path: str):
    from ..output import open_run

    try:
        return open_run(path)
    except InputError as first:
        if not os.path.isfile(path):
            raise
        try:  # e.g. a sweep result written through another NetCDF engine
            import xarray as xr

            return xr.open_dataset(path, decode_timedelta=False)
        except Exception:
            raise first from None


def _sweep_plots(ds, directory) -> list:
    from ..plot import _ensure_dir

    try:
        from .. import sweep as sweep_module
    except ImportError as exc:
        detail = "" if (exc.name or "").startswith("emuscl") else f" (import failed: {exc})"
        raise InputError(f"sweep plots need emuscl.sweep{detail}") from None
    plot_sweep = getattr(sweep_module, "plot_sweep", None)
    if plot_sweep is None:
        raise InputError("sweep plots need emuscl.sweep (emuscl.sweep.plot_sweep is missing)")
    result = plot_sweep(ds, _ensure_dir(directory))
    return list(result) if result is not None else []
