"""``emuscl run DECK.toml``: run a deck, write the NetCDF file, optionally the plots.

On a numerical failure at a node the two states are written as a two-layer deck next to
the output (``OUT.failure.toml``) for ``emuscl riemann`` to replay.

Before any work the output path is checked (:func:`emuscl.output.target.check_output_path`)
and locked (:mod:`emuscl.output.lock`) for the whole command: a second run on the same
output is refused in one line, and an existing file is removed only under the lock, once
the setup has succeeded.
"""

from __future__ import annotations

from pathlib import Path

import argparse
import math

from .common import add_limit_arguments, courant_number, positive_int

#: The library module the command runs (a build without it reports the command unavailable).
LIBRARY = "emuscl.simulation"

#: Runs no kernels but emuscl's: Numba's target loads without SciPy (:mod:`emuscl.cli`).
ONLY_EMUSCL_KERNELS = True

#: SIGTERM interrupts like SIGINT from the parsed command line on (:mod:`.signals`).
STOPS_ON_SIGNALS = True


def checkpoint_interval(text: str) -> str:
    """``--checkpoint-every``: ``N`` steps (an integer >= 1) or ``Ns`` seconds of wall time
    (> 0, e.g. ``60s``); returned as given, for :meth:`CheckpointSchedule.parse`."""
    value = str(text).strip().lower()
    try:
        ok = (float(value[:-1]) > 0.0 and math.isfinite(float(value[:-1]))
              if value.endswith("s") else int(value) >= 1)
    except ValueError:
        ok = False
    if not ok:
        raise argparse.ArgumentTypeError(f"must be a step count (e.g. 1000) or wall seconds "
                                         f"(e.g. 60s), got {text!r}")
    return text


def default_output(deck) -> Path:
    """The deck's name with ``.nc``, in the deck's directory."""
    deck = Path(deck)
    return deck.with_name(deck.stem + ".nc")


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("run", help="run a deck and write a NetCDF file",
                              description="Run a deck; write the frames, histories and "
                              "events to a NetCDF file.")
    p.add_argument("deck", metavar="DECK.toml", help="the deck")
    p.add_argument("-o", "--output", metavar="OUT.nc",
                   help="output file (default: the deck's name with .nc, next to it)")
    p.add_argument("--order", type=int, choices=(1, 2),
                   help="2 = E-MUSCL, 1 = first-order Godunov (overrides run.order)")
    p.add_argument("--refine", type=positive_int, default=1, metavar="K",
                   help="multiply every layer's cell count by K")
    p.add_argument("--cfl", type=courant_number, metavar="C",
                   help="Courant number (overrides run.cfl)")
    p.add_argument("--step-rule", choices=("paper", "godunov"),
                   help="the wave-speed bound of the step: paper = (5.10), dt <= cfl dr / "
                   "(2 max W); godunov = dt <= cfl dr / max W (overrides run.step_rule)")
    p.add_argument("--limiter", choices=("paper", "adaptive"),
                   help="the slope limiter: paper = van Leer's (5.8); adaptive = (5.8) with "
                   "its bounds set by a gas cell's compression (overrides run.limiter)")
    p.add_argument("--geometry", choices=("planar", "cylindrical", "spherical"),
                   help="planar, cylindrical or spherical symmetry; x is the radius off "
                   "planar (overrides run.geometry)")
    p.add_argument("--plots", metavar="DIR", help="also write the standard plots to DIR")
    p.add_argument("--profiles", metavar="SEL", default=None,
                   help="with --plots: the frames with a profile plot: default (first, last "
                   "and evenly spaced ones, 6 in all), all, every:N, or a list such as "
                   "first,last or 0,5,-1")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    p.add_argument("--checkpoint-every", type=checkpoint_interval, metavar="N|Ns",
                   help="write a restart checkpoint every N steps, or every N seconds of "
                   "wall time with Ns (e.g. 60s)")
    p.add_argument("--resume", action="store_true",
                   help="continue from the last checkpoint of OUT.nc")
    add_limit_arguments(p, wall=True)


def main(args) -> int:
    """Run ``args.deck`` to its t_end; print a summary line unless ``--quiet``."""
    from ..output.lock import hold_output
    from ..output.target import check_output_path

    selection = _profile_selection(args)
    output = Path(args.output) if args.output else default_output(args.deck)
    check_output_path(output, inputs=[args.deck], fresh=not args.resume)
    output.parent.mkdir(parents=True, exist_ok=True)
    with hold_output(output):
        return _run(args, output, selection)


def _profile_selection(args):
    """``--profiles`` checked before the run (a bad selection is exit 2, nothing run);
    None without ``--plots`` (the plot modules are not imported then)."""
    from ..errors import InputError

    text = getattr(args, "profiles", None)
    if not args.plots:
        if text is not None:
            raise InputError("emuscl run: --profiles: only meaningful with --plots DIR")
        return None
    from ..plot.runs import parse_profiles

    try:
        return parse_profiles(text)
    except ValueError as exc:
        raise InputError(f"emuscl run: {exc}") from None


def _run(args, output: Path, selection=None) -> int:
    from ..deck import load_deck
    from ..budget import Limits
    from ..errors import NumericalFailure
    from ..simulation import CheckpointSchedule, Simulation

    geometry = getattr(args, "geometry", None)
    problem = load_deck(args.deck, {"run.geometry": geometry} if geometry else None)
    if args.refine:
        problem = problem.with_refine(args.refine)
    problem = problem.with_run(order=args.order, cfl=args.cfl,
                               step_rule=getattr(args, "step_rule", None),
                               limiter=getattr(args, "limiter", None))
    schedule = None
    if args.checkpoint_every:
        schedule = CheckpointSchedule.parse(args.checkpoint_every)
    limits = Limits.for_problem(problem, max_steps=args.max_steps, max_wall=args.max_wall,
                                max_memory=args.max_memory)
    sim = Simulation(problem, limits=limits)  # refuses a deck beyond its limits
    if output.exists() and not args.resume:
        output.unlink()
    try:
        ds = sim.run(output, progress=None if not args.quiet else False,
                     checkpoint_every=schedule, resume=args.resume, handle_signals=True,
                     dataset=bool(args.plots))
    except NumericalFailure as failure:
        replay = failure.details.get("riemann_deck") if failure.details else None
        if replay:
            path = output.with_suffix(".failure.toml")
            try:
                path.write_text(replay)
            except OSError as exc:
                raise NumericalFailure(f"{failure}; the replay deck {path} could not be "
                                       f"written ({exc.strerror})", failure.details) from None
            raise NumericalFailure(f"{failure}; replay the node problem with: emuscl riemann "
                                   f"{path}", failure.details) from None
        raise
    if not args.quiet:
        print(f"{output}: {sim.steps} steps to t = {sim.t:.6e} s; {sim.timing_summary()}")
    if args.plots:
        from ..plot import run_plots

        files = run_plots(ds, problem, args.plots, profiles_spec=selection)
        if not args.quiet:
            for f in files:
                print(f"  wrote {f}")
        ds.close()
    return 0
