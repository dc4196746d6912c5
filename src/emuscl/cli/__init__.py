"""The ``emuscl`` command.

::

    emuscl run DECK.toml [-o OUT.nc] [--order 1|2] [--refine K] [--cfl C] [--plots DIR]
               [--quiet] [--checkpoint-every N|Ns] [--resume]
               [--max-steps N] [--max-wall SECONDS] [--max-memory SIZE]
    emuscl riemann DECK.toml [--json] [--plot FILE.png --time T]
    emuscl plot OUT.nc [--kind profiles|xt|scs|probes|zones] [-o DIR]
    emuscl export RUN.nc --csv (--probe NAME | --frame T | --histories) [-o FILE|-]
    emuscl verify [--quick] [-o DIR]
    emuscl sweep SWEEP.toml [--workers N | --scheduler ADDRESS] [-o DIR] [--case-timeout S]
    emuscl materials
    emuscl deck --schema | --check DECK.toml [--max-steps N] [--max-memory SIZE]

Exit codes (:mod:`emuscl.errors`): 0 success; 2 bad input (one line on stderr naming the
file and the field, no traceback; also a deck beyond its resource limits); 3 numerical
failure, a run stopped at ``--max-steps``/``--max-wall``, or an I/O error writing the
output (one line naming the file and the errno); 130 interrupted (SIGINT or SIGTERM).

Each subcommand is a module of this package with ``add_parser(subparsers)`` and
``main(args) -> int``; it imports the library only inside ``main``, so building the
parser stays cheap, and a command line builds only its subcommand's parser. Before
``main`` runs, the library module the subcommand names (its ``LIBRARY``) is imported: a
build without it, or without the optional dependencies the subcommand names
(``EXTRA_MODULES``), is reported in one line. Every subcommand's output option is
``args.output``. A subcommand that runs no kernels but emuscl's sets
``ONLY_EMUSCL_KERNELS = True``: its cached kernels then load without Numba's CPU target
(:func:`emuscl.kernel_loading.load_cached_kernels_only`; with a Numba it does not know,
the target loads without SciPy's BLAS, :func:`emuscl.jit.load_target_without_blas`). A
subcommand with ``STOPS_ON_SIGNALS = True`` gets the SIGINT/SIGTERM handling of :mod:`.signals` before its library is
imported.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import os
import sys
import warnings

from .. import errors
from ..errors import (
    InputError, InputWarning, NumericalFailure, OutputError, RunLimitReached, package_version,
)
from .common import Parser
from .signals import InterruptOnSignals

#: The subcommands in the order of ``emuscl --help``; each is the module of its name here,
#: imported when its parser is built (only the named one's, for a command line that names
#: one).
COMMANDS = ("run", "riemann", "plot", "verify", "sweep", "spall", "compare", "export", "fit",
            "materials", "deck")


def __getattr__(name):
    if name in COMMANDS:
        return command_module(name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def command_module(name: str):
    """The module of subcommand ``name``."""
    return importlib.import_module(f"{__name__}.{name}")


def build_parser(only: str | None = None) -> Parser:
    """The parser of every subcommand, or (``only``) of that one alone: the same parse of a
    command line that starts with it."""
    parser = Parser(
        prog="emuscl",
        description=(
            "One-dimensional waves in layered solid-water-gas systems with spall and "
            "cavitation: the Lagrangian E-MUSCL scheme of Tang & Sotiropoulos (1999)."
        ),
    )
    parser.add_argument("--version", action=_VersionAction)
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name in COMMANDS if only is None else (only,):
        command_module(name).add_parser(subparsers)
    return parser


class _VersionAction(argparse.Action):
    """``--version``: the package version, looked up only when asked for (reading the
    package metadata costs more than building the whole parser)."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, default=argparse.SUPPRESS,
                 help="show program's version number and exit"):
        super().__init__(option_strings, dest, nargs=0, default=default, help=help)

    def __call__(self, parser, namespace, values, option_string=None):
        sys.stdout.write(f"emuscl {package_version()}\n")
        parser.exit()


class _Unavailable(Exception):
    pass


def _is_absent(exc: ModuleNotFoundError, module: str) -> bool:
    """True when ``exc`` says ``module`` itself (or an emuscl parent of it) is missing."""
    name = exc.name or ""
    return bool(name) and name != "emuscl" and (module == name or module.startswith(name + "."))


def _extra_available(names) -> bool:
    return all(importlib.util.find_spec(name) is not None for name in names)


def _import_library(command: str, module) -> None:
    """Import the library module of ``command``; a missing one is a one-line error."""
    extra = getattr(module, "EXTRA_MODULES", ())
    if extra and not _extra_available(extra):
        raise InputError(module.EXTRA_MESSAGE)
    library = module.LIBRARY
    try:
        importlib.import_module(library)
    except ModuleNotFoundError as exc:
        if _is_absent(exc, library):
            raise _Unavailable(f"emuscl: '{command}' is not available in this build "
                               f"({library} is missing)") from None
        if (exc.name or "").split(".")[0] in extra:
            raise InputError(module.EXTRA_MESSAGE) from None
        raise


def _dispatch(command: str, args) -> int:
    module = command_module(command)
    if getattr(module, "ONLY_EMUSCL_KERNELS", False):
        from .. import jit, kernel_loading

        if not kernel_loading.load_cached_kernels_only():
            jit.load_target_without_blas()
    _import_library(command, module)
    code = module.main(args)
    return errors.OK if code is None else int(code)


def _show_warning(message, category, filename, lineno, file=None, line=None,
                  _original=warnings.showwarning):
    if issubclass(category, InputWarning):
        print(f"emuscl: warning: {message}", file=sys.stderr)
    else:
        _original(message, category, filename, lineno, file, line)


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``emuscl`` and ``python -m emuscl``; returns the exit code.

    Called without ``argv`` (the command line of the process), a subcommand with
    ``ONLY_EMUSCL_KERNELS`` ends the process when it is done (:func:`_end_process`).
    """
    words = sys.argv[1:] if argv is None else list(argv)
    command = words[0] if words and words[0] in COMMANDS else None
    code = _main(words, command)
    if argv is None and command is not None and getattr(command_module(command),
                                                        "ONLY_EMUSCL_KERNELS", False):
        _end_process(code)
    return code


def _end_process(code: int) -> None:
    """Run the exit handlers, flush stdout and stderr, and end the process with ``code``
    without the interpreter's teardown of every imported module (Numba and LLVM's
    included), which costs about a sixth of ``emuscl riemann``. Only after a command
    that starts no Python threads and has closed its files."""
    import atexit

    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):  # a closed pipe: nothing more can be written
            pass
    os._exit(code)


def _main(argv: list[str], command: str | None) -> int:
    parser = build_parser(command)
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse: --help, --version, usage errors
        return exc.code if isinstance(exc.code, int) else errors.BAD_INPUT
    stops = getattr(command_module(args.command), "STOPS_ON_SIGNALS", False)
    with InterruptOnSignals(stops) as signals, warnings.catch_warnings():
        warnings.showwarning = _show_warning
        warnings.simplefilter("always", InputWarning)
        try:
            return _dispatch(args.command, args)
        except InputError as exc:
            print(str(exc), file=sys.stderr)
            return errors.BAD_INPUT
        except _Unavailable as exc:
            print(str(exc), file=sys.stderr)
            return errors.BAD_INPUT
        except RunLimitReached as exc:
            print(f"emuscl: {exc}", file=sys.stderr)
            return errors.NUMERICAL
        except NumericalFailure as exc:
            print(f"emuscl: numerical failure: {exc}", file=sys.stderr)
            for key, value in exc.details.items():
                if key != "riemann_deck":  # written to a replay file instead
                    print(f"  {key}: {value}", file=sys.stderr)
            return errors.NUMERICAL
        except OutputError as exc:
            print(f"emuscl: {exc}", file=sys.stderr)
            return errors.IO_FAILURE
        except KeyboardInterrupt as exc:
            print(f"emuscl: {exc}" if str(exc) else "emuscl: interrupted", file=sys.stderr)
            return errors.INTERRUPTED
        except BrokenPipeError:  # e.g. `emuscl deck --schema | head`
            try:
                sys.stdout = open(os.devnull, "w")
            except OSError:  # pragma: no cover
                pass
            return errors.OK
        except Exception:
            # the interrupt raised inside an extension module's import comes out as that
            # module's ImportError (numpy's, for a SIGTERM while it loads)
            if signals.received is None:
                raise
            print(f"emuscl: interrupted ({signals.received})", file=sys.stderr)
            return errors.INTERRUPTED
