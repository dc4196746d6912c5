"""The ``emuscl`` command.

::

    emuscl run DECK.toml [-o OUT.nc] [--order 1|2] [--refine K] [--cfl C] [--plots DIR]
               [--quiet] [--checkpoint-every N] [--resume]
    emuscl riemann DECK.toml [--json] [--plot FILE.png --time T]
    emuscl plot OUT.nc [--kind profiles|xt|scs|probes|zones] [-o DIR]
    emuscl verify [--quick] [-o DIR]
    emuscl sweep SWEEP.toml [--workers N | --scheduler ADDRESS] [-o DIR]
    emuscl materials
    emuscl deck --schema | --check DECK.toml

Exit codes (:mod:`emuscl.errors`): 0 success; 2 bad input (one line on stderr naming the
file and the field, no traceback); 3 numerical failure; 130 interrupted.

``materials`` and ``deck`` are implemented here; the other subcommands call
``run_cli(args)``-style functions of their modules (imported only when used), which
return an exit code. Every subcommand's output option is ``args.output``.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import json
import math
import sys
import warnings

from . import errors
from .errors import InputError, InputWarning, NumericalFailure

#: subcommand -> (module, function(args) -> int)
DISPATCH = {
    "run": ("emuscl.simulation", "run_cli"),
    "riemann": ("emuscl.riemann.solution", "riemann_cli"),
    "plot": ("emuscl.plot", "plot_cli"),
    "verify": ("emuscl.verify", "verify_cli"),
    "sweep": ("emuscl.sweep", "sweep_cli"),
}

PLOT_KINDS = ("profiles", "xt", "scs", "probes", "zones")

SWEEP_EXTRA_MESSAGE = "emuscl sweep needs the 'sweep' extra: pip install 'emuscl[sweep]'"


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (exit code 2)."""

    def error(self, message: str):  # noqa: D401 - argparse API
        self.exit(errors.BAD_INPUT, f"{self.prog}: error: {message} (see '{self.prog} "
                  "--help')\n")


def _version() -> str:
    try:
        from importlib.metadata import version

        return version("emuscl")
    except Exception:  # pragma: no cover - not installed
        return "unknown"


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1 (got {text!r})") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1 (got {text!r})")
    return value


def _cfl(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number in (0, 1] (got {text!r})") from None
    if not 0.0 < value <= 1.0:
        raise argparse.ArgumentTypeError(f"must satisfy 0 < cfl <= 1 (got {text!r})")
    return value


def _nonnegative_time(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a time in s (got {text!r})") from None
    if not (math.isfinite(value) and value >= 0.0):
        raise argparse.ArgumentTypeError(f"must be a finite time >= 0 s (got {text!r})")
    return value


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="emuscl",
        description=(
            "One-dimensional waves in layered solid-water-gas systems with spall and "
            "cavitation: the Lagrangian E-MUSCL scheme of Tang & Sotiropoulos (1999)."
        ),
    )
    parser.add_argument("--version", action="version", version=f"emuscl {_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    p = sub.add_parser("run", help="run a deck and write a NetCDF file",
                       description="Run a deck; write the frames, histories and events "
                       "to a NetCDF file.")
    p.add_argument("deck", metavar="DECK.toml", help="the deck")
    p.add_argument("-o", "--output", metavar="OUT.nc",
                   help="output file (default: the deck's name with .nc, next to it)")
    p.add_argument("--order", type=int, choices=(1, 2),
                   help="2 = E-MUSCL, 1 = first-order Godunov (overrides run.order)")
    p.add_argument("--refine", type=_positive_int, default=1, metavar="K",
                   help="multiply every layer's cell count by K")
    p.add_argument("--cfl", type=_cfl, metavar="C", help="Courant number (overrides run.cfl)")
    p.add_argument("--plots", metavar="DIR", help="also write the standard plots to DIR")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    p.add_argument("--checkpoint-every", type=_positive_int, metavar="N",
                   help="write a restart checkpoint every N steps")
    p.add_argument("--resume", action="store_true",
                   help="continue from the last checkpoint of OUT.nc")

    p = sub.add_parser("riemann", help="exact solution of a two-layer deck",
                       description="Solve the Riemann problem of a deck with two touching "
                       "layers exactly (run, boundary and probes are ignored).")
    p.add_argument("deck", metavar="DECK.toml", help="a deck with two touching layers")
    p.add_argument("--json", action="store_true", help="print the solution as one JSON object")
    p.add_argument("--plot", metavar="FILE.png", help="plot the solution at --time")
    p.add_argument("--time", type=_nonnegative_time, metavar="T",
                   help="time of the plotted profiles, s")

    p = sub.add_parser("plot", help="plot a run's output",
                       description="Plot profiles, x-t wave diagrams, SCS(t), probe "
                       "histories or spall/cavitation zones from a run's output.")
    p.add_argument("result", metavar="OUT.nc", help="output of 'emuscl run'")
    p.add_argument("--kind", choices=PLOT_KINDS, help="one kind of plot (default: all)")
    p.add_argument("--coordinate", choices=("x", "r"), default=None,
                   help="horizontal coordinate of profiles, xt and zones: x, or r the "
                   "mass coordinate (default: automatic, r when the x span grows more "
                   "than 4-fold)")
    p.add_argument("-o", "--output", metavar="DIR", help="directory for the plots")

    p = sub.add_parser("verify", help="verification report against exact solutions",
                       description="Compare numerical and exact Riemann solutions: error "
                       "norms, observed orders, a report.")
    p.add_argument("--quick", action="store_true", help="coarser meshes, fewer cases")
    p.add_argument("-o", "--output", metavar="DIR", help="directory for the report")

    p = sub.add_parser("sweep", help="parameter sweep on Dask",
                       description="Run a deck over a grid (or zip) of parameter values "
                       "on Dask; write DIR/sweep.nc.")
    p.add_argument("sweep", metavar="SWEEP.toml", help="the sweep file")
    group = p.add_mutually_exclusive_group()
    group.add_argument("--workers", type=_positive_int, metavar="N",
                       help="local Dask workers (default: a LocalCluster's default)")
    group.add_argument("--scheduler", metavar="ADDRESS",
                       help="address of a running Dask scheduler")
    p.add_argument("-o", "--output", metavar="DIR", help="directory for the results")
    p.add_argument("--keep-runs", metavar="DIR",
                   help="also keep each case's run file in DIR (case_NNNN.nc)")

    sub.add_parser("materials", help="the built-in material library",
                   description="List the built-in materials with every parameter and its "
                   "source.")

    p = sub.add_parser("deck", help="deck schema / validation",
                       description="Print the deck's JSON Schema, or validate a deck "
                       "without running it.")
    group = p.add_mutually_exclusive_group(required=True)
    group.add_argument("--schema", action="store_true", help="print the deck's JSON Schema")
    group.add_argument("--check", metavar="DECK.toml", help="validate a deck")
    return parser


# --------------------------------------------------------------------------------------
# materials and deck
# --------------------------------------------------------------------------------------


from .materials import format_number as _number  # noqa: E402


def materials_text() -> str:
    """The built-in library as text (``emuscl materials``)."""
    from . import deck
    from . import materials as mats

    docs = {"solid": deck.SolidMaterialModel, "water": deck.WaterMaterialModel,
            "gas": deck.GasMaterialModel}
    lines = ["Built-in materials (SI units); use them by name in a deck, or derive from "
             "them with [materials.NAME] base = \"...\".", ""]
    for name, mat in mats.LIBRARY.items():
        model = docs[mat.model]
        lines.append(f"{name} ({mat.model})")
        rows = []
        for field in mats.settable_fields(mat.model):
            if field == "source":
                continue
            info = model.model_fields[field]
            extra = info.json_schema_extra if isinstance(info.json_schema_extra, dict) else {}
            rows.append((field, _number(getattr(mat, field)), extra.get("unit", "-"),
                         info.description or ""))
        w0 = max(len(r[0]) for r in rows)
        w1 = max(len(r[1]) for r in rows)
        w2 = max(len(r[2]) for r in rows)
        for key, value, unit, desc in rows:
            lines.append(f"  {key:<{w0}}  {value:>{w1}}  {unit:<{w2}}  {desc}")
        lines.append(f"  source: {mat.source}")
        lines.append("")
    return "\n".join(lines).rstrip("\n") + "\n"


def _cmd_materials(args) -> int:
    sys.stdout.write(materials_text())
    return errors.OK


def _cmd_deck(args) -> int:
    from . import deck

    if args.schema:
        sys.stdout.write(json.dumps(deck.deck_json_schema(), indent=2) + "\n")
        return errors.OK
    problem = deck.load_deck(args.check)
    n = len(problem.layers)
    print(f"{args.check}: ok ({n} layer{'s' if n != 1 else ''}, {problem.total_cells} cells)")
    return errors.OK


# --------------------------------------------------------------------------------------
# Dispatch
# --------------------------------------------------------------------------------------


class _Unavailable(Exception):
    pass


def _is_absent(exc: ModuleNotFoundError, module: str) -> bool:
    """True when ``exc`` says ``module`` itself (or an emuscl parent of it) is missing."""
    name = exc.name or ""
    return bool(name) and name != "emuscl" and (module == name or module.startswith(name + "."))


def _dask_available() -> bool:
    return all(importlib.util.find_spec(name) is not None for name in ("dask", "distributed"))


def _dispatch(command: str, args) -> int:
    module_name, function_name = DISPATCH[command]
    if command == "sweep" and not _dask_available():
        raise InputError(SWEEP_EXTRA_MESSAGE)
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        if _is_absent(exc, module_name):
            raise _Unavailable(f"emuscl: '{command}' is not available in this build "
                               f"({module_name} is missing)") from None
        if command == "sweep" and (exc.name or "").split(".")[0] in ("dask", "distributed"):
            raise InputError(SWEEP_EXTRA_MESSAGE) from None
        raise
    function = getattr(module, function_name, None)
    if function is None:
        raise _Unavailable(f"emuscl: '{command}' is not available in this build "
                           f"({module_name}.{function_name} is missing)")
    code = function(args)
    return errors.OK if code is None else int(code)


def _show_warning(message, category, filename, lineno, file=None, line=None,
                  _original=warnings.showwarning):
    if issubclass(category, InputWarning):
        print(f"emuscl: warning: {message}", file=sys.stderr)
    else:
        _original(message, category, filename, lineno, file, line)


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``emuscl`` and ``python -m emuscl``; returns the exit code."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse: --help, --version, usage errors
        return exc.code if isinstance(exc.code, int) else errors.BAD_INPUT
    with warnings.catch_warnings():
        warnings.showwarning = _show_warning
        warnings.simplefilter("always", InputWarning)
        try:
            if args.command == "materials":
                return _cmd_materials(args)
            if args.command == "deck":
                return _cmd_deck(args)
            return _dispatch(args.command, args)
        except InputError as exc:
            print(str(exc), file=sys.stderr)
            return errors.BAD_INPUT
        except _Unavailable as exc:
            print(str(exc), file=sys.stderr)
            return errors.BAD_INPUT
        except NumericalFailure as exc:
            print(f"emuscl: numerical failure: {exc}", file=sys.stderr)
            for key, value in exc.details.items():
                if key != "riemann_deck":  # written to a replay file instead
                    print(f"  {key}: {value}", file=sys.stderr)
            return errors.NUMERICAL
        except KeyboardInterrupt as exc:
            print(f"emuscl: {exc}" if str(exc) else "emuscl: interrupted", file=sys.stderr)
            return errors.INTERRUPTED
        except BrokenPipeError:  # e.g. `emuscl deck --schema | head`
            try:
                sys.stdout = open(_devnull(), "w")
            except OSError:  # pragma: no cover
                pass
            return errors.OK


def _devnull() -> str:
    import os

    return os.devnull


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
