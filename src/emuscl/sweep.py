"""Parameter sweeps on Dask: one deck, many overrides, one ``sweep.nc``.

The sweep file (DESIGN.md, "Sweep file")::

    base = "plate.toml"          # the deck, relative to this file
    mode = "grid"                # grid: every combination; zip: the i-th values together
    metrics = ["spall_onset_time", "spall_depth", "peak_velocity:free_surface", "run_time"]
    probe = "free_surface"       # optional: the probe of probe metrics given without ":NAME"

    [[parameters]]
    name = "thickness"           # the result's dimension (grid) / variable (zip)
    path = "layers[1].x[1]"      # a deck path (emuscl.deck.parse_deck overrides), or "refine"
    values = [0.01, 0.02]        # or linspace = [a, b, n] / logspace = [a, b, n]

Everything is checked before any case runs (:func:`load_sweep`): the keys of the sweep
file, the metric names and their probes, the values, and every case's overrides through
the deck parser. Mistakes are :class:`~emuscl.errors.InputError` one-liners
(``sweep.toml: parameters[0].path: ...``), which the CLI turns into exit code 2.

One task, several executors (STYLE.md)
--------------------------------------
:func:`run_case` is the only task: it takes the deck *text*, the *contents* of the files
the deck names (CSV tables), the case's overrides and the metric names, runs the case in
the calling process and returns a small dict (status, error, metrics, optionally the run
file's bytes). Nothing in it refers to a path only the client can read, so it runs the same
on an embedded :class:`distributed.LocalCluster` (the default: one single-threaded worker
process per core), on a cluster reached through ``--scheduler ADDRESS`` (e.g. a Slurm
cluster started with dask-jobqueue), or in a plain loop. :func:`run_sweep` submits the
cases to a :class:`distributed.Client` -- whichever way it was made -- and collects them as
they finish.

Faults
------
* A case that raises (a :class:`~emuscl.errors.NumericalFailure`, or any exception) is
  caught inside :func:`run_case` and comes back as ``status = "failed"`` with the message;
  the other cases go on.
* A worker that dies is replaced by its nanny and its case is rescheduled: tasks are
  submitted with ``retries=2``, and the embedded cluster's scheduler allows a case 2 worker
  deaths (``distributed.scheduler.allowed-failures = 2``; an external scheduler uses its own
  setting) before the case is recorded as failed (``KilledWorker``).
* Every finished case is appended at once to ``DIR/manifest.jsonl`` (one JSON line: the
  case's key, index, overrides, status, metrics, error; flushed and fsynced). A re-run of
  the same sweep skips the cases the manifest already holds (matched by a hash of the deck
  text, the referenced files, the overrides and the metric list, not by position), so an
  interrupted sweep continues where it stopped and ends with the same ``sweep.nc`` as an
  uninterrupted one (``run_time`` aside). Lost-worker failures are not reused: they run
  again. An interrupted sweep (Ctrl-C) still writes ``sweep.nc``, the missing cases marked
  ``"skipped"``, and then re-raises :class:`KeyboardInterrupt` (exit code 130).

Metrics
-------
See :data:`METRICS` and docs/sweeps.md. Probe metrics take the probe as ``NAME:PROBE``
(``"peak_pressure:plate_top"``), else the sweep file's ``probe``, else the deck's only
probe; their result variables are named ``NAME_PROBE`` (``peak_pressure_plate_top``).

Results
-------
``DIR/sweep.nc`` (h5netcdf): grid mode has one dimension per parameter, named by it, with
the values as its coordinate; zip mode has a ``case`` dimension with the parameters as
variables. A float variable per metric (NaN where the case is not ``"ok"``), ``status``
(``"ok"``, ``"failed"``, ``"skipped"``), ``error`` (text), ``case_index`` (grid mode), and
the attributes ``sweep`` (the sweep file text), ``deck`` (the base deck text), ``mode``,
``metrics`` and ``parameters`` (JSON). ``--keep-runs DIR`` also keeps each case's full run
file as ``DIR/case_NNNN.nc`` (a failed case keeps the frames written before it failed).
"""

from __future__ import annotations

import contextlib
import difflib
import hashlib
import json
import math
import os
import re
import socket
import sys
import tempfile
import time
import tomllib
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable

import numpy as np

from .errors import InputError, InputWarning

__all__ = [
    "METRICS",
    "Case",
    "Metric",
    "Parameter",
    "Sweep",
    "compute_metrics",
    "load_sweep",
    "local_client",
    "parse_sweep",
    "plot_sweep",
    "run_case",
    "run_sweep",
    "sweep_cli",
]

#: name -> (units, long name, needs a probe)
METRICS: dict[str, tuple[str, str, bool]] = {
    "spall_onset_time": ("s", "time of the first vacuum opening inside a solid layer", False),
    "spall_depth": ("m", "depth of the first spall below the top (right) surface of its "
                    "layer, at onset", False),
    "first_cavitation_time": ("s", "time of the first vacuum opening inside a water layer",
                              False),
    "max_scs": ("m", "largest sum of vacuum widths (SCS)", False),
    "max_scs_solid": ("m", "largest sum of vacuum widths between solid cells (spall)", False),
    "max_scs_water": ("m", "largest sum of vacuum widths between water cells (cavitation)",
                      False),
    "peak_pressure": ("Pa", "largest pressure at the probe", True),
    "peak_velocity": ("m s-1", "velocity of largest magnitude at the probe (signed)", True),
    "free_surface_pullback": ("m s-1", "pull-back of the probe velocity: first maximum minus "
                              "the following minimum", True),
    "spall_strength": ("Pa", "acoustic spall strength 1/2 rho_a c_L (pull-back) of the "
                       "probe's solid", True),
    "run_time": ("s", "wall time of the run", False),
    "step_count": ("1", "number of time steps", False),
}

#: Fraction of the peak velocity a history must fall (rise) by for a maximum (minimum)
#: to count in :func:`velocity_pullback`; smaller wiggles are numerical noise.
PULLBACK_TOLERANCE = 0.02

#: Allowed worker deaths per case on the embedded cluster (and ``retries`` of a task).
RETRIES = 2

MODES = ("grid", "zip")
_TOP_KEYS = ("base", "mode", "metrics", "parameters", "probe", "title")
_PARAMETER_KEYS = ("name", "path", "values", "linspace", "logspace")
_RESERVED = ("case", "case_index", "status", "error")
_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
SOLID, WATER = 1, 2  # phase codes of the run file (emuscl.materials)


# --------------------------------------------------------------------------------------
# The sweep file
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Parameter:
    """A swept deck path and its values (``spacing``: "values", "linear" or "log")."""

    name: str
    path: str
    values: tuple
    spacing: str = "values"


@dataclass(frozen=True)
class Metric:
    """A requested metric: ``name`` as written, ``kind`` a key of :data:`METRICS`."""

    name: str
    kind: str
    probe: str | None
    variable: str

    @property
    def units(self) -> str:
        return METRICS[self.kind][0]

    @property
    def long_name(self) -> str:
        text = METRICS[self.kind][1]
        return f"{text} '{self.probe}'" if self.probe else text


@dataclass(frozen=True)
class Case:
    """One run of a sweep: its index (row-major over the parameters in grid mode), its
    position in the grid, its overrides (deck path -> value) and its manifest key."""

    index: int
    position: tuple[int, ...]
    overrides: dict
    labels: dict
    key: str

    def label(self) -> str:
        return ", ".join(f"{k}={_show(v)}" for k, v in self.labels.items())


@dataclass(frozen=True, eq=False)
class Sweep:
    """A validated sweep file (see :func:`load_sweep`)."""

    source: str
    text: str
    base: str
    deck_source: str
    deck_text: str
    base_dir: Path
    files: dict = field(repr=False)
    mode: str = "grid"
    parameters: tuple[Parameter, ...] = ()
    metrics: tuple[Metric, ...] = ()
    cases: tuple[Case, ...] = ()
    title: str = ""

    @property
    def shape(self) -> tuple[int, ...]:
        if self.mode == "grid":
            return tuple(len(p.values) for p in self.parameters)
        return (len(self.cases),)

    @property
    def metric_names(self) -> list[str]:
        return [m.name for m in self.metrics]


def load_sweep(path: str | os.PathLike) -> Sweep:
    """Read and validate the sweep file at ``path`` (see :func:`parse_sweep`)."""
    source = os.fspath(path)
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{source}: no such file" if not path.exists() else
                         f"{source}: not a file")
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{source}: cannot read: {exc}") from None
    return parse_sweep(text, source, path.resolve().parent)


def parse_sweep(text: str, source: str, base_dir: str | os.PathLike) -> Sweep:
    """Validate sweep ``text``; ``base`` is relative to ``base_dir``.

    Every case's overrides go through :func:`emuscl.deck.parse_deck` here, so a bad path
    or value stops the sweep before anything runs.
    """
    from .deck import parse_deck

    base_dir = Path(base_dir)
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{source}: TOML syntax error: {exc}") from None
    for key in raw:
        if key not in _TOP_KEYS:
            raise InputError(f"{source}: unknown key '{key}' at the top level"
                             f"{_suggest(key, _TOP_KEYS)}")

    base = raw.get("base")
    if not isinstance(base, str) or not base:
        raise InputError(f"{source}: base: " + ("required key is missing (the deck, relative "
                         "to this file)" if base is None else f"must be a file name (got "
                         f"{base!r})"))
    deck_path = Path(base) if Path(base).is_absolute() else base_dir / base
    deck_source = str(deck_path) if Path(base).is_absolute() else os.path.normpath(
        os.path.join(os.path.dirname(source), base))
    if not deck_path.is_file():
        raise InputError(f"{source}: base: no such file '{base}' (looked for {deck_path})")
    try:
        deck_text = deck_path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{source}: base: cannot read '{base}': {exc}") from None
    deck_dir = deck_path.resolve().parent

    mode = raw.get("mode", "grid")
    if mode not in MODES:
        raise InputError(f"{source}: mode: must be 'grid' or 'zip' (got {mode!r})"
                         f"{_suggest(str(mode), MODES)}")
    title = raw.get("title", "")
    if not isinstance(title, str):
        raise InputError(f"{source}: title: must be a string (got {title!r})")

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", InputWarning)
        problem = parse_deck(deck_text, deck_source, deck_dir)
    for message in dict.fromkeys(str(w.message) for w in caught):
        warnings.warn(message, InputWarning, stacklevel=3)

    parameters = _parse_parameters(raw.get("parameters"), source)
    if mode == "zip":
        lengths = {p.name: len(p.values) for p in parameters}
        if len(set(lengths.values())) > 1:
            shown = ", ".join(f"{k} has {v}" for k, v in lengths.items())
            raise InputError(f"{source}: parameters: zip mode needs the same number of values "
                             f"for every parameter ({shown})")
    metrics = _parse_metrics(raw.get("metrics"), raw.get("probe"), source, problem)
    taken = {m.variable for m in metrics}
    for i, p in enumerate(parameters):
        if p.name in taken:
            raise InputError(f"{source}: parameters[{i}].name: '{p.name}' is also the name "
                             "of a metric variable")

    # the files the deck (and string overrides) refer to, sent to the workers by content
    file_refs = set(_file_references(tomllib.loads(deck_text)).values())
    for p in parameters:
        if p.path.endswith((".table", ".file")):
            file_refs.update(v for v in p.values if isinstance(v, str))
    files = {}
    for ref in sorted(file_refs):
        ref_path = Path(ref) if Path(ref).is_absolute() else deck_dir / ref
        if ref_path.is_file():
            files[ref] = ref_path.read_bytes()

    # each path alone first, so a bad path is named once, by its parameter (the values
    # are checked together, case by case, below: zip sweeps may move layers together)
    from .deck.overrides import apply_override

    for i, p in enumerate(parameters):
        if p.path == "refine":
            break
        try:
            apply_override(tomllib.loads(deck_text), p.path, p.values[0], deck_source)
        except InputError as exc:
            raise InputError(f"{source}: parameters[{i}].path: {exc}") from None
    cases = _make_cases(mode, parameters, deck_text, files, metrics)
    for case in cases:
        problem_i = _check_overrides(parse_deck, deck_text, deck_source, deck_dir,
                                     case.overrides, f"{source}: case {case.index} "
                                     f"({case.label()})")
        names = {pr.name for pr in problem_i.probes}
        for m in metrics:
            if m.probe is not None and m.probe not in names:
                raise InputError(f"{source}: case {case.index} ({case.label()}): metric "
                                 f"'{m.name}': the deck has no probe '{m.probe}'")
    return Sweep(source=source, text=text, base=base, deck_source=deck_source,
                 deck_text=deck_text, base_dir=deck_dir, files=files, mode=mode,
                 parameters=tuple(parameters), metrics=tuple(metrics), cases=tuple(cases),
                 title=title or problem.title)


def _check_overrides(parse_deck, text, src, base_dir, overrides, where):
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", InputWarning)
            return parse_deck(text, src, base_dir, overrides)
    except InputError as exc:
        raise InputError(f"{where}: {exc}") from None


def _parse_parameters(entries, src) -> list[Parameter]:
    if entries is None:
        raise InputError(f"{src}: parameters: required: at least one [[parameters]] table")
    if not isinstance(entries, list) or not entries or not all(isinstance(e, dict)
                                                               for e in entries):
        raise InputError(f"{src}: parameters: must be a list of tables ([[parameters]])")
    out: list[Parameter] = []
    seen_names, seen_paths = set(), set()
    for i, entry in enumerate(entries):
        where = f"{src}: parameters[{i}]"
        for key in entry:
            if key not in _PARAMETER_KEYS:
                raise InputError(f"{where}: unknown key '{key}'{_suggest(key, _PARAMETER_KEYS)}")
        name = entry.get("name")
        if not isinstance(name, str) or not _NAME.match(name):
            raise InputError(f"{where}.name: " + ("required key is missing" if name is None
                             else f"must be an identifier (letters, digits, _; got {name!r})"))
        if name in _RESERVED:
            raise InputError(f"{where}.name: '{name}' is reserved ({', '.join(_RESERVED)})")
        if name in seen_names:
            raise InputError(f"{where}.name: '{name}' is used twice")
        seen_names.add(name)
        path = entry.get("path")
        if not isinstance(path, str) or not path:
            raise InputError(f"{where}.path: " + ("required key is missing (a deck path such "
                             "as layers[1].x[1], or refine)" if path is None else
                             f"must be a string (got {path!r})"))
        if path in seen_paths:
            raise InputError(f"{where}.path: '{path}' is swept twice")
        seen_paths.add(path)
        given = [k for k in ("values", "linspace", "logspace") if k in entry]
        if len(given) != 1:
            raise InputError(f"{where}: give exactly one of values, linspace = [a, b, n], "
                             f"logspace = [a, b, n]" + (f" (got {', '.join(given)})" if given
                                                        else ""))
        kind = given[0]
        if kind == "values":
            values = _check_values(entry["values"], f"{where}.values")
            spacing = "values"
        else:
            values = _spaced(entry[kind], kind, f"{where}.{kind}")
            spacing = "linear" if kind == "linspace" else "log"
        if path == "refine":
            ints = []
            for v in values:
                if isinstance(v, str) or not (float(v).is_integer() and v >= 1):
                    raise InputError(f"{where}.{kind}: refine values must be integers >= 1 "
                                     f"(got {_show(v)})")
                ints.append(int(v))
            values = tuple(ints)
        if len(set(values)) != len(values):
            dup = next(v for v in values if values.count(v) > 1)
            raise InputError(f"{where}.{kind}: the value {_show(dup)} is given twice")
        out.append(Parameter(name=name, path=path, values=values, spacing=spacing))
    return out


def _check_values(values, where) -> tuple:
    if not isinstance(values, list) or not values:
        raise InputError(f"{where}: must be a non-empty list")
    kinds = set()
    for v in values:
        if isinstance(v, bool) or not isinstance(v, (int, float, str)):
            raise InputError(f"{where}: values must be numbers or strings (got {v!r})")
        if isinstance(v, float) and not math.isfinite(v):
            raise InputError(f"{where}: values must be finite (got {v!r})")
        kinds.add(str if isinstance(v, str) else float if isinstance(v, float) else int)
    if str in kinds and len(kinds) > 1:
        raise InputError(f"{where}: mixes numbers and strings")
    if kinds == {int, float}:
        return tuple(float(v) for v in values)
    return tuple(values)


def _spaced(spec, kind, where) -> tuple:
    ok = (isinstance(spec, list) and len(spec) == 3
          and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in spec)
          and all(math.isfinite(v) for v in spec[:2]))
    n = spec[2] if ok else None
    if not ok or not isinstance(n, int) or n < 1:
        raise InputError(f"{where}: must be [a, b, n] with finite numbers a, b and an integer "
                         f"n >= 1 (got {spec!r})")
    a, b = float(spec[0]), float(spec[1])
    if kind == "logspace":
        if not (a > 0 and b > 0):
            raise InputError(f"{where}: logspace = [a, b, n] takes the end values (not "
                             f"exponents), which must be > 0 (got {spec!r})")
        values = np.geomspace(a, b, n)
    else:
        values = np.linspace(a, b, n)
    return tuple(float(v) for v in values)


def _parse_metrics(entries, default_probe, src, problem) -> list[Metric]:
    if entries is None:
        raise InputError(f"{src}: metrics: required key is missing (a list of metric names: "
                         f"{', '.join(METRICS)})")
    if not isinstance(entries, list) or not entries or not all(isinstance(e, str)
                                                               for e in entries):
        raise InputError(f"{src}: metrics: must be a non-empty list of metric names")
    if default_probe is not None and not isinstance(default_probe, str):
        raise InputError(f"{src}: probe: must be a probe name (got {default_probe!r})")
    probes = [p.name for p in problem.probes]
    if default_probe is not None and default_probe not in probes:
        raise InputError(f"{src}: probe: the deck has no probe '{default_probe}'"
                         f"{_suggest(default_probe, probes)}"
                         f" (probes: {', '.join(probes) or 'none'})")
    out: list[Metric] = []
    for i, entry in enumerate(entries):
        where = f"{src}: metrics[{i}]"
        kind, _, probe = entry.partition(":")
        if kind not in METRICS:
            raise InputError(f"{where}: unknown metric '{kind}'{_suggest(kind, METRICS)} "
                             f"(metrics: {', '.join(METRICS)})")
        needs_probe = METRICS[kind][2]
        if probe and not needs_probe:
            raise InputError(f"{where}: '{kind}' takes no probe (got '{entry}')")
        if needs_probe:
            if not probe:
                probe = default_probe or (probes[0] if len(probes) == 1 else "")
            if not probe:
                raise InputError(f"{where}: '{kind}' needs a probe: write '{kind}:NAME' or "
                                 f"set probe = \"NAME\" (probes: {', '.join(probes) or 'none'})")
            if probe not in probes:
                raise InputError(f"{where}: the deck has no probe '{probe}'"
                                 f"{_suggest(probe, probes)} (probes: "
                                 f"{', '.join(probes) or 'none'})")
            if kind == "spall_strength":
                _probe_solid(problem, probe, where)
        name = f"{kind}:{probe}" if needs_probe else kind
        variable = f"{kind}_{probe}" if needs_probe else kind
        if any(m.name == name for m in out):
            raise InputError(f"{where}: '{entry}' is asked for twice")
        out.append(Metric(name=name, kind=kind, probe=probe or None, variable=variable))
    return out


def _probe_solid(problem, probe_name, where):
    """The (layer index, material) of a probe whose layer is a solid; else InputError."""
    from .deck import layer_x_extents

    probe = next(p for p in problem.probes if p.name == probe_name)
    layer = probe.layer
    if layer is None:
        extents = layer_x_extents(problem)
        for i, ext in enumerate(extents):
            if ext is not None and ext[0] <= probe.x <= ext[1]:
                layer = i
                break
    if layer is None:
        raise InputError(f"{where}: cannot tell which layer probe '{probe_name}' is in")
    material = problem.material_of(layer)
    if material.model != "solid":
        raise InputError(f"{where}: spall_strength needs a probe on a solid; probe "
                         f"'{probe_name}' is on layer {layer} ({material.model})")
    return layer, material


def _file_references(raw: dict) -> dict[str, str]:
    """{deck path: file name} of the files a raw deck names (boundary tables, table
    profiles)."""
    refs = {}
    boundary = raw.get("boundary")
    if isinstance(boundary, dict):
        for side in ("left", "right"):
            spec = boundary.get(side)
            if isinstance(spec, dict) and isinstance(spec.get("table"), str):
                refs[f"boundary.{side}.table"] = spec["table"]
    for i, layer in enumerate(raw.get("layers") or []):
        prof = layer.get("profile") if isinstance(layer, dict) else None
        if isinstance(prof, dict) and isinstance(prof.get("file"), str):
            refs[f"layers[{i}].profile.file"] = prof["file"]
    return refs


def _make_cases(mode, parameters, deck_text, files, metrics) -> list[Case]:
    if mode == "grid":
        shape = tuple(len(p.values) for p in parameters)
        positions = list(np.ndindex(*shape))
    else:
        positions = [(i,) for i in range(len(parameters[0].values))]
    digest_files = {k: hashlib.sha256(v).hexdigest() for k, v in files.items()}
    cases = []
    for index, pos in enumerate(positions):
        picks = [p.values[pos[k] if mode == "grid" else pos[0]] for k, p in enumerate(parameters)]
        overrides = {p.path: v for p, v in zip(parameters, picks)}
        labels = {p.name: v for p, v in zip(parameters, picks)}
        key = case_key(deck_text, digest_files, overrides, [m.name for m in metrics])
        cases.append(Case(index=index, position=tuple(int(i) for i in pos),
                          overrides=overrides, labels=labels, key=key))
    return cases


def case_key(deck_text: str, file_digests: dict, overrides: dict, metrics: list) -> str:
    """The manifest key of a case: a hash of everything its result depends on."""
    blob = json.dumps({"deck": deck_text, "files": file_digests,
                       "overrides": [[k, v] for k, v in overrides.items()],
                       "metrics": list(metrics)}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:32]


# --------------------------------------------------------------------------------------
# The task
# --------------------------------------------------------------------------------------


def run_case(deck_text: str, files: dict | str | os.PathLike, overrides: dict,
             metrics: Iterable[str], *, source: str = "deck.toml",
             keep_run: bool = False) -> dict:
    """Run one case in this process and measure it: the single task of a sweep.

    ``files`` is either ``{name as written in the deck: bytes}`` (the contents of the
    tables the deck names; written to a private temporary directory, so the case needs no
    shared file system) or a directory the deck's relative names resolve against.
    ``metrics`` are metric names (``"peak_pressure:plate_top"``: each probe metric with its
    probe). Returns ``{"status": "ok" | "failed", "error": str, "metrics": {name: float},
    "run_file": bytes | None, "host": str, "pid": int, "task_time": float}`` (``task_time``:
    the wall time of this call, s); every exception of the case is
    caught and reported as ``"failed"`` (the metrics are then NaN); ``run_file`` holds the
    run's NetCDF bytes with ``keep_run`` (also the partial file of a failed run).
    """
    from .deck import parse_deck
    from .simulation import Simulation

    start = time.perf_counter()
    metrics = list(metrics)
    result = {"status": "ok", "error": "", "metrics": {}, "run_file": None,
              "host": socket.gethostname(), "pid": os.getpid(), "task_time": math.nan}
    with tempfile.TemporaryDirectory(prefix="emuscl-case-") as tmp:
        tmp = Path(tmp)
        output = tmp / "run.nc"
        try:
            overrides = dict(overrides)
            if isinstance(files, dict):
                base_dir, moved = _materialize(files, tmp / "files")
                if moved:
                    overrides = _redirect(deck_text, overrides, moved)
            else:
                base_dir = Path(files)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", InputWarning)
                problem = parse_deck(deck_text, source, base_dir, overrides)
            sim = Simulation(problem)
            wall = time.perf_counter()
            ds = sim.run(output, progress=False)
            run_time = time.perf_counter() - wall
            try:
                result["metrics"] = compute_metrics(ds, problem, metrics, run_time=run_time)
            finally:
                ds.close()
        except Exception as exc:  # noqa: BLE001 - every failure of a case is data
            result["status"] = "failed"
            result["error"] = _one_line(exc)
            result["metrics"] = {name: math.nan for name in metrics}
        if keep_run and output.is_file():
            result["run_file"] = output.read_bytes()
    result["task_time"] = time.perf_counter() - start
    return result


def _materialize(files: dict, root: Path) -> tuple[Path, dict]:
    """Write ``files`` under ``root``: (the deck's directory there, {absolute name: new}).

    Relative names keep their layout (``../data/p.csv`` included: the deck directory is
    placed deep enough); absolute names are written under ``root/abs`` and returned with
    their new location, for the caller to redirect the deck paths that name them.
    """
    relative = {k: v for k, v in files.items() if not Path(k).is_absolute()}
    depth = 0
    for name in relative:
        parts = Path(os.path.normpath(name)).parts
        depth = max(depth, next((i for i, p in enumerate(parts) if p != ".."), len(parts)))
    base_dir = root.joinpath(*(["d"] * depth)) if depth else root
    base_dir.mkdir(parents=True, exist_ok=True)
    for name, data in relative.items():
        target = Path(os.path.normpath(base_dir / name))
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_bytes(data)
    moved = {}
    absolute = sorted(k for k in files if k not in relative)
    for k, name in enumerate(absolute):
        target = root / "abs" / str(k) / Path(name).name
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_bytes(files[name])
        moved[name] = str(target)
    return base_dir, moved


def _redirect(deck_text: str, overrides: dict, moved: dict) -> dict:
    """``overrides`` with the deck's absolute file names replaced by their copies."""
    out = dict(overrides)
    for path, name in _file_references(tomllib.loads(deck_text)).items():
        if name in moved and path not in out:
            out[path] = moved[name]
    for path, value in out.items():
        if isinstance(value, str) and value in moved:
            out[path] = moved[value]
    return out


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split())
    name = type(exc).__name__
    return f"{name}: {text}" if text else name


# --------------------------------------------------------------------------------------
# Metrics
# --------------------------------------------------------------------------------------


def compute_metrics(ds, problem, metrics: Iterable[str], *, run_time: float = math.nan
                    ) -> dict[str, float]:
    """The named metrics of one run (``ds``: its output, ``problem``: its resolved deck).

    ``run_time`` is the run's wall time (s), reported by the metric of that name.
    ``spall_depth`` re-runs ``problem`` up to the spall's onset step (a deterministic
    prefix of the same run) to read the node positions at that moment.
    """
    out = {}
    for name in metrics:
        kind, _, probe = name.partition(":")
        if kind not in METRICS:
            raise InputError(f"unknown metric '{kind}'{_suggest(kind, METRICS)}")
        value = _METRIC_FUNCTIONS[kind](ds, problem, probe or None, run_time)
        out[name] = float(value)
    return out


def _node_kind_masks(ds):
    """(spall, cavitation) boolean masks over the nodes: inside one layer, both cells
    solid (spall) or both water (cavitation); the ends are neither."""
    layer = np.asarray(ds["layer"].values)
    phase = np.asarray(ds["phase"].values)
    n = layer.size
    spall = np.zeros(n + 1, dtype=bool)
    cav = np.zeros(n + 1, dtype=bool)
    if n >= 2:
        same = layer[:-1] == layer[1:]
        spall[1:n] = same & (phase[:-1] == SOLID) & (phase[1:] == SOLID)
        cav[1:n] = same & (phase[:-1] == WATER) & (phase[1:] == WATER)
    return spall, cav


def _first_opening(ds, mask) -> tuple[float, np.ndarray]:
    """(time of the first opening at a node in mask, nodes opening at that time)."""
    if "event_t" not in ds or ds.sizes.get("event", 0) == 0:
        return math.nan, np.zeros(0, dtype=int)
    t = np.asarray(ds["event_t"].values, dtype=float)
    node = np.asarray(ds["event_node"].values, dtype=int)
    kind = np.asarray(ds["event_kind"].values)
    hit = (kind == 1) & mask[np.clip(node, 0, mask.size - 1)]
    if not hit.any():
        return math.nan, np.zeros(0, dtype=int)
    first = int(np.argmax(hit))
    same = hit & (t == t[first])
    return float(t[first]), node[same]


def _m_spall_onset_time(ds, problem, probe, run_time):
    return _first_opening(ds, _node_kind_masks(ds)[0])[0]


def _m_first_cavitation_time(ds, problem, probe, run_time):
    return _first_opening(ds, _node_kind_masks(ds)[1])[0]


def _m_spall_depth(ds, problem, probe, run_time):
    t_onset, nodes = _first_opening(ds, _node_kind_masks(ds)[0])
    if not math.isfinite(t_onset):
        return math.nan
    from .simulation import Simulation

    t_step = np.asarray(ds["t_step"].values)
    steps = int(np.searchsorted(t_step, t_onset)) + 1  # the onset step, counted from 1
    layer = np.asarray(ds["layer"].values)
    spalled = layer[nodes[0]]  # node i sits between cells i - 1 and i (same layer here)
    nodes = nodes[layer[nodes] == spalled]
    top = int(np.flatnonzero(layer == spalled)[-1]) + 1  # the layer's right end node
    prefix = Simulation(problem).run(None, progress=False, max_steps=steps)
    try:
        xm = np.asarray(prefix["x_minus"].values[-1])
        xp = np.asarray(prefix["x_plus"].values[-1])
    finally:
        prefix.close()
    centre = 0.5 * (xm[nodes] + xp[nodes])
    return float(np.mean(xm[top] - centre))


def _step_max(name):
    def metric(ds, problem, probe, run_time):
        if name not in ds or ds.sizes.get("step", 0) == 0:
            return 0.0
        return float(np.nanmax(ds[name].values))
    return metric


def _probe_series(ds, probe, var):
    name = f"probe_{probe}_{var}"
    if name not in ds:
        raise InputError(f"the run has no probe '{probe}' (no variable {name})")
    return np.asarray(ds[name].values, dtype=float)


def _m_peak_pressure(ds, problem, probe, run_time):
    p = _probe_series(ds, probe, "p")
    return float(np.nanmax(p)) if np.isfinite(p).any() else math.nan


def _m_peak_velocity(ds, problem, probe, run_time):
    u = _probe_series(ds, probe, "u")
    if not np.isfinite(u).any():
        return math.nan
    return float(u[np.nanargmax(np.abs(u))])


def velocity_pullback(u, tolerance: float = PULLBACK_TOLERANCE) -> float:
    """Pull-back Δu of a velocity history: its first maximum minus the following minimum.

    The history is taken in the direction of its largest excursion (a free surface moving
    left is mirrored). Starting where it first reaches half its peak, the first maximum is
    the running maximum up to the first fall by more than ``tolerance`` times the peak; the
    following minimum is the running minimum from there up to the first rise by more than
    that (or to the end of the record). NaN without a fall after the maximum (no pull-back).
    """
    u = np.asarray(u, dtype=float)
    u = u[np.isfinite(u)]
    if u.size < 3:
        return math.nan
    v = u * (1.0 if u[np.argmax(np.abs(u))] >= 0 else -1.0)
    peak = float(v.max())
    if not peak > 0:
        return math.nan
    tol = tolerance * peak
    i = int(np.argmax(v >= 0.5 * peak))
    high = v[i]
    while i < v.size and v[i] >= high - tol:
        high = max(high, v[i])
        i += 1
    if i == v.size:
        return math.nan
    low = v[i]
    while i < v.size and v[i] <= low + tol:
        low = min(low, v[i])
        i += 1
    return float(high - low)


def _m_free_surface_pullback(ds, problem, probe, run_time):
    return velocity_pullback(_probe_series(ds, probe, "u"))


def _m_spall_strength(ds, problem, probe, run_time):
    _, material = _probe_solid(problem, probe, f"spall_strength:{probe}")
    c_l = math.sqrt((material.m + 4.0 * material.G / 3.0) / material.rho_a)
    return 0.5 * material.rho_a * c_l * _m_free_surface_pullback(ds, problem, probe, run_time)


def _m_run_time(ds, problem, probe, run_time):
    return run_time


def _m_step_count(ds, problem, probe, run_time):
    return float(ds.sizes.get("step", 0))


_METRIC_FUNCTIONS: dict[str, Callable] = {
    "spall_onset_time": _m_spall_onset_time,
    "spall_depth": _m_spall_depth,
    "first_cavitation_time": _m_first_cavitation_time,
    "max_scs": _step_max("scs"),
    "max_scs_solid": _step_max("scs_solid"),
    "max_scs_water": _step_max("scs_water"),
    "peak_pressure": _m_peak_pressure,
    "peak_velocity": _m_peak_velocity,
    "free_surface_pullback": _m_free_surface_pullback,
    "spall_strength": _m_spall_strength,
    "run_time": _m_run_time,
    "step_count": _m_step_count,
}
assert set(_METRIC_FUNCTIONS) == set(METRICS)


# --------------------------------------------------------------------------------------
# The manifest
# --------------------------------------------------------------------------------------


class Manifest:
    """``DIR/manifest.jsonl``: one JSON line per finished case, appended as it finishes.

    A record: ``key``, ``index``, ``overrides`` (as ``[[path, value], ...]``), ``status``,
    ``error``, ``metrics`` (name -> float, NaN as the JSON token ``NaN``) and ``transient``
    (true when the case was lost with its worker: not reused on a re-run). A line cut off
    by a killed client is dropped on reading (and the file cut back to its last newline
    before new lines are appended).
    """

    def __init__(self, path: Path):
        self.path = Path(path)
        self.records: dict[str, dict] = {}
        if self.path.is_file():
            data = self.path.read_bytes()
            end = data.rfind(b"\n") + 1
            if end < len(data):  # a half-written last line
                with open(self.path, "r+b") as fh:
                    fh.truncate(end)
                data = data[:end]
            for line in data.decode("utf-8", errors="replace").splitlines():
                try:
                    record = json.loads(line)
                except ValueError:
                    continue
                if isinstance(record, dict) and isinstance(record.get("key"), str):
                    self.records[record["key"]] = record
        self._fh = None

    def done(self, case: Case) -> dict | None:
        record = self.records.get(case.key)
        if record is None or record.get("transient"):
            return None
        return record

    def append(self, record: dict) -> None:
        if self._fh is None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._fh = open(self.path, "a", encoding="utf-8")
        self._fh.write(json.dumps(record, allow_nan=True) + "\n")
        self._fh.flush()
        os.fsync(self._fh.fileno())
        self.records[record["key"]] = record

    def close(self) -> None:
        if self._fh is not None:
            self._fh.close()
            self._fh = None


# --------------------------------------------------------------------------------------
# Running a sweep
# --------------------------------------------------------------------------------------


@contextlib.contextmanager
def local_client(workers: int | None = None, **cluster_options):
    """A :class:`distributed.Client` on an embedded :class:`distributed.LocalCluster`.

    One worker process per core by default (``workers``), one thread each, nannies that
    restart killed workers, the HTTP server on a free port (no fixed 8787: several
    clusters may run at once); its scheduler allows each task
    :data:`RETRIES` worker deaths. ``cluster_options`` go to ``LocalCluster``.
    """
    import logging

    import dask
    from distributed import Client, LocalCluster

    n = workers or _cores()
    options = dict(n_workers=n, threads_per_worker=1, processes=True,
                   dashboard_address=":0", silence_logs=logging.ERROR)
    options.update(cluster_options)
    with dask.config.set({"distributed.scheduler.allowed-failures": RETRIES}):
        cluster = LocalCluster(**options)
    try:
        with Client(cluster) as client:
            yield client
    finally:
        cluster.close()


@contextlib.contextmanager
def remote_client(address: str, timeout: float = 10.0):
    """A :class:`distributed.Client` of the running scheduler at ``address``."""
    from distributed import Client

    try:
        client = Client(address, timeout=f"{timeout}s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise InputError(f"--scheduler {address}: cannot connect: {_one_line(exc)}") from None
    if not client.scheduler_info().get("workers"):
        print(f"emuscl sweep: the scheduler at {address} has no workers yet; the cases wait "
              "for them", file=sys.stderr)
    try:
        yield client
    finally:
        client.close()


def _cores() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def run_sweep(sweep: Sweep | str | os.PathLike, output: str | os.PathLike, *, client=None,
              workers: int | None = None, scheduler: str | None = None,
              keep_runs: str | os.PathLike | None = None, progress: bool | None = None,
              on_result: Callable[[Case, dict], None] | None = None):
    """Run ``sweep`` on Dask and write ``output/sweep.nc``; returns it as a Dataset.

    The client is ``client`` if given, else one for ``scheduler`` (an address), else an
    embedded LocalCluster with ``workers`` processes (:func:`local_client`). Cases the
    manifest ``output/manifest.jsonl`` holds are not run again. ``keep_runs``: a directory
    for each case's run file. ``progress``: a tqdm bar over the cases on stderr (default:
    when stderr is a terminal). ``on_result(case, result)`` is called in this process as
    each case finishes (after its manifest line is written). On KeyboardInterrupt the
    remaining cases are cancelled, ``sweep.nc`` is written with them ``"skipped"``, and the
    interrupt is re-raised.
    """
    if not isinstance(sweep, Sweep):
        sweep = load_sweep(sweep)
    output = Path(output)
    keep = Path(keep_runs) if keep_runs is not None else None
    for folder, what in ((output, "-o"), (keep, "--keep-runs")):
        if folder is not None:
            try:
                folder.mkdir(parents=True, exist_ok=True)
            except OSError as exc:
                raise InputError(f"{folder}: {what}: cannot create the directory: "
                                 f"{exc.strerror or exc}") from None
    manifest = Manifest(output / "manifest.jsonl")
    records: dict[int, dict] = {}
    todo: list[Case] = []
    for case in sweep.cases:
        record = manifest.done(case)
        if record is not None and (keep is None or _kept_path(keep, sweep, case).is_file()):
            records[case.index] = record
        else:
            todo.append(case)
    with contextlib.ExitStack() as stack:
        stack.callback(manifest.close)
        if todo:
            if client is None:
                client = stack.enter_context(remote_client(scheduler) if scheduler else
                                             local_client(workers))
            try:
                _execute(client, sweep, todo, records, manifest, keep, progress, on_result)
            except BaseException:  # interrupted (or the cluster went away): keep what is done
                write_results(results_dataset(sweep, records), output / "sweep.nc")
                raise
    ds = results_dataset(sweep, records)
    write_results(ds, output / "sweep.nc")
    return ds


def _execute(client, sweep, todo, records, manifest, keep, progress, on_result):
    """Submit ``todo`` to ``client`` and record the results as they arrive."""
    from distributed import as_completed

    if progress is None:
        progress = sys.stderr.isatty()
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(sweep.cases), initial=len(sweep.cases) - len(todo),
                   unit="case", desc="emuscl sweep", file=sys.stderr)
    names = sweep.metric_names
    futures = {}
    pending = set()
    try:
        for case in todo:
            future = client.submit(run_case, sweep.deck_text, sweep.files, case.overrides,
                                   names, source=sweep.deck_source, keep_run=keep is not None,
                                   pure=False, retries=RETRIES)
            futures[future] = case
            pending.add(future)
        for future in as_completed(list(futures)):
            case = futures[future]
            pending.discard(future)
            transient = False
            try:
                result = future.result()
            except Exception as exc:  # KilledWorker, a lost scheduler, ...
                result = {"status": "failed", "error": _one_line(exc),
                          "metrics": {n: math.nan for n in names}, "run_file": None}
                transient = True
            future.release()
            run_file = result.pop("run_file", None)
            if keep is not None and run_file is not None:
                _write_atomic(_kept_path(keep, sweep, case), run_file)
            record = {"key": case.key, "index": case.index,
                      "overrides": [[k, v] for k, v in case.overrides.items()],
                      "status": result["status"], "error": result["error"],
                      "metrics": {n: result["metrics"].get(n, math.nan) for n in names},
                      "transient": transient}
            manifest.append(record)
            records[case.index] = record
            if bar is not None:
                bar.update(1)
                bar.set_postfix(failed=sum(r["status"] != "ok" for r in records.values()))
            if on_result is not None:
                on_result(case, result)
    finally:
        if pending:
            client.cancel(list(pending))
        if bar is not None:
            bar.close()


def _kept_path(keep: Path, sweep: Sweep, case: Case) -> Path:
    width = max(4, len(str(len(sweep.cases) - 1)))
    return keep / f"case_{case.index:0{width}d}.nc"


def _write_atomic(path: Path, data: bytes) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_bytes(data)
    os.replace(tmp, path)


def results_dataset(sweep: Sweep, records: dict[int, dict]):
    """The sweep result (``sweep.nc``) from the manifest records, by case index."""
    import xarray as xr

    shape = sweep.shape
    n = len(sweep.cases)
    status = np.full(n, "skipped", dtype=object)
    error = np.full(n, "", dtype=object)
    values = {m.name: np.full(n, np.nan) for m in sweep.metrics}
    for index, record in records.items():
        status[index] = record["status"]
        error[index] = record.get("error", "")
        if record["status"] == "ok":
            for m in sweep.metrics:
                value = record["metrics"].get(m.name)
                values[m.name][index] = float("nan") if value is None else float(value)
    if sweep.mode == "grid":
        dims = tuple(p.name for p in sweep.parameters)
        coords = {p.name: (p.name, _coord(p.values), {"path": p.path, "spacing": p.spacing,
                                                      "units": parameter_units(p.path)})
                  for p in sweep.parameters}
        data = {"case_index": (dims, np.arange(n, dtype=np.int32).reshape(shape),
                               {"long_name": "index of the case (row-major over the "
                                "parameters)", "units": "1"})}
    else:
        dims = ("case",)
        coords = {"case": ("case", np.arange(n, dtype=np.int32), {"long_name": "case index"})}
        data = {p.name: (dims, _coord(p.values), {"path": p.path, "spacing": p.spacing,
                                                   "units": parameter_units(p.path),
                                                   "long_name": f"swept {p.path}"})
                for p in sweep.parameters}
    for m in sweep.metrics:
        attrs = {"units": m.units, "long_name": m.long_name, "metric": m.name}
        if m.probe:
            attrs["probe"] = m.probe
        data[m.variable] = (dims, values[m.name].reshape(shape), attrs)
    data["status"] = (dims, np.asarray(status.reshape(shape), dtype=str),
                      {"long_name": "case status: ok, failed or skipped"})
    data["error"] = (dims, np.asarray(error.reshape(shape), dtype=str),
                     {"long_name": "error message of a failed case"})
    attrs = {
        "title": sweep.title,
        "kind": "emuscl sweep",
        "sweep": sweep.text,
        "sweep_file": sweep.source,
        "base": sweep.base,
        "deck": sweep.deck_text,
        "mode": sweep.mode,
        "metrics": json.dumps(sweep.metric_names),
        "parameters": json.dumps([{"name": p.name, "path": p.path, "spacing": p.spacing}
                                  for p in sweep.parameters]),
        "emuscl_version": _version(),
    }
    return xr.Dataset(data, coords=coords, attrs=attrs)


def parameter_units(path: str) -> str:
    """The unit of the deck field at ``path`` (from the deck models' metadata), or ``""``."""
    import typing

    from pydantic import BaseModel

    from .deck import DeckModel

    if path == "refine":
        return "1"
    current: list = [DeckModel]
    unit = ""
    for token in re.findall(r"[A-Za-z_][A-Za-z0-9_-]*|\[\d+\]", path):
        index = token.startswith("[")
        found: list = []
        units: list = []
        stack = list(current)
        while stack:
            ann = stack.pop()
            origin, args = typing.get_origin(ann), typing.get_args(ann)
            if isinstance(ann, type) and issubclass(ann, BaseModel):
                info = None if index else ann.model_fields.get(token)
                if info is not None:
                    extra = info.json_schema_extra
                    units.append(extra.get("unit", "") if isinstance(extra, dict) else "")
                    found.append(info.annotation)
            elif origin in (list, tuple):
                if index:
                    found.extend(args[:1])
            elif origin is dict:
                if not index:
                    found.extend(args[1:2])
            elif args:  # Optional, Union, Annotated: look inside
                stack.extend(a for a in args if not isinstance(a, (str, int, float)))
        if not found:
            return ""
        current = found
        if not index:
            unit = next((u for u in units if u), "")
    return _unit_text(unit)


def _unit_text(unit: str) -> str:
    """Deck units ("kg/m^3", "m/s") in the CF-style spelling of the run files."""
    return {"kg/m^3": "kg m-3", "m/s": "m s-1", "m/s or Pa": ""}.get(unit, unit)


def _coord(values: tuple) -> np.ndarray:
    if all(isinstance(v, str) for v in values):
        return np.asarray(values, dtype=str)
    if all(isinstance(v, int) for v in values):
        return np.asarray(values, dtype=np.int64)
    return np.asarray(values, dtype=float)


def write_results(ds, path: Path) -> Path:
    """Write the sweep result through h5netcdf, atomically (temporary file + rename)."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp")
    encoding = {name: {"_FillValue": None} for name in list(ds.data_vars) + list(ds.coords)
                if ds[name].dtype.kind == "f"}
    ds.to_netcdf(tmp, engine="h5netcdf", encoding=encoding)
    os.replace(tmp, path)
    return path


def open_sweep(path: str | os.PathLike):
    """Read a ``sweep.nc`` (into memory) as an :class:`xarray.Dataset`."""
    import xarray as xr

    with xr.open_dataset(path, engine="h5netcdf") as ds:
        return ds.load()


def _version() -> str:
    try:
        from importlib.metadata import version

        return version("emuscl")
    except Exception:  # pragma: no cover
        return "0+unknown"


# --------------------------------------------------------------------------------------
# CLI and plots
# --------------------------------------------------------------------------------------


def sweep_cli(args) -> int:
    """``emuscl sweep SWEEP.toml [--workers N | --scheduler ADDRESS] [-o DIR]
    [--keep-runs DIR]``: run the sweep, print a summary; returns 0.

    ``DIR`` defaults to the sweep file's name without ``.toml`` in the current directory.
    Failed cases do not change the exit code (they are results: see ``status``/``error``);
    a bad sweep file is exit 2, an interrupt 130 (``sweep.nc`` is written either way).
    """
    source = args.sweep
    sweep = load_sweep(source)
    output = Path(args.output) if getattr(args, "output", None) else Path(Path(source).stem)
    keep = getattr(args, "keep_runs", None)
    workers = getattr(args, "workers", None)
    scheduler = getattr(args, "scheduler", None)
    wall = time.perf_counter()
    ds = run_sweep(sweep, output, workers=workers, scheduler=scheduler, keep_runs=keep)
    status = np.asarray(ds["status"].values).ravel()
    counts = {s: int(np.sum(status == s)) for s in ("ok", "failed", "skipped")}
    print(f"{output / 'sweep.nc'}: {status.size} cases ({counts['ok']} ok, "
          f"{counts['failed']} failed, {counts['skipped']} skipped) in "
          f"{time.perf_counter() - wall:.1f} s")
    if counts["failed"]:
        error = np.asarray(ds["error"].values).ravel()
        for case in sweep.cases:
            if status[case.index] == "failed":
                print(f"  case {case.index} ({case.label()}): {error[case.index]}",
                      file=sys.stderr)
    return 0


def plot_sweep(ds, directory) -> list[Path]:
    """Plot every metric of a sweep result against its parameters; returns the files.

    One PNG per metric in ``directory``: a line plot against one parameter, a heat map
    against two (further grid parameters are held at their first value). The drawing is in
    :mod:`emuscl.sweep_plot` (through :func:`emuscl.plot.plot_style`).
    """
    from .sweep_plot import plot_sweep as _plot

    return _plot(ds, directory)


# --------------------------------------------------------------------------------------
# small helpers
# --------------------------------------------------------------------------------------


def _show(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:g}"
    return repr(value) if isinstance(value, str) else str(value)


def _suggest(word: str, candidates) -> str:
    close = difflib.get_close_matches(str(word), [str(c) for c in candidates], n=1, cutoff=0.6)
    return f"; did you mean '{close[0]}'?" if close else ""
