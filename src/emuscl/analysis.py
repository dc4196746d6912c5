"""What a run file says, beyond its arrays: node kinds, vacuum intervals, first openings,
the metrics of a sweep (the readings of a velocity trace are :mod:`emuscl.velocimetry`).

Used by the plots, the sweeps, the verification and the tests. The functions read the
run file of :mod:`emuscl.output` (an :class:`xarray.Dataset`, or a mapping of arrays with
the same variables). Node and cell conventions: node ``i`` sits between cells ``i - 1``
and ``i``; an open vacuum at node ``i`` spans ``[x_minus[i], x_plus[i]]``; an event of
kind ``EVENT_OPEN`` (:mod:`emuscl.scheme.grid`) opens the vacuum at its node, any other kind closes it.
"""

from __future__ import annotations

import math
import re
from typing import Callable, Iterable

import numpy as np

from .deck.messages import suggest
from .errors import InputError
from .scheme.grid import EVENT_OPEN
from .scheme.nodekinds import BOUNDARY, CAVITATION, INTERFACE, OTHER, SPALL, classify_nodes
from .velocimetry import PULLBACK_TOLERANCE, material_speeds, read_spall, velocity_pullback

__all__ = [
    "BOUNDARY", "SPALL", "CAVITATION", "INTERFACE", "OTHER", "METRICS",
    "PULLBACK_TOLERANCE", "variable", "has_variable", "frame_times", "frame_values",
    "events", "last_time", "interface_nodes", "probe_names", "node_kinds", "event_node_kinds",
    "vacuum_intervals", "first_opening", "first_openings", "velocity_pullback",
    "probe_solid", "probe_spall_readings", "riemann_states", "compute_metrics",
]

#: Sweep metrics: name -> (units, long name, needs a probe)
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
    "spall_strength": ("Pa", "Kanel's elastic-plastic spall strength rho0 c_l c_b / (c_l + "
                       "c_b) (pull-back + delta) at the probe (as emuscl spall)", True),
    "spall_strength_acoustic": ("Pa", "acoustic spall strength 1/2 rho0 c_b (pull-back) at "
                                "the probe (as emuscl spall)", True),
    "run_time": ("s", "wall time of the run", False),
    "step_count": ("1", "number of time steps", False),
}


# --------------------------------------------------------------------------------------
# reading a run file (a Dataset or a mapping of arrays)
# --------------------------------------------------------------------------------------


def variable(ds, name: str) -> np.ndarray:
    """The values of variable ``name``."""
    return np.asarray(ds[name].values if hasattr(ds[name], "values") else ds[name])


def has_variable(ds, name: str) -> bool:
    """Whether ``ds`` holds a variable ``name``."""
    try:
        return name in ds.variables if hasattr(ds, "variables") else name in ds
    except TypeError:
        return False


def frame_times(ds) -> np.ndarray:
    """The times of the frames (s)."""
    return np.asarray(variable(ds, "time"), dtype=float).ravel()


def frame_values(ds, name: str, k: int) -> np.ndarray:
    """Variable ``name`` (on the time dimension) at frame ``k``."""
    var = ds[name]
    if hasattr(var, "isel"):
        return np.asarray(var.isel(time=k).values)
    return np.asarray(var)[k]


def _event_columns(ds):
    """``(t, node, kind)`` arrays of the event list (empty without one)."""
    if not has_variable(ds, "event_t"):
        z = np.zeros(0)
        return z, z.astype(int), z.astype(int)
    return (np.asarray(variable(ds, "event_t"), dtype=float),
            np.asarray(variable(ds, "event_node"), dtype=int),
            np.asarray(variable(ds, "event_kind"), dtype=int))


def events(ds):
    """``(t, node, kind, cause)`` arrays of the event list (empty without one)."""
    t, node, kind = _event_columns(ds)
    cause = (np.asarray(variable(ds, "event_cause"), dtype=int) if has_variable(ds, "event_t")
             else kind.copy())
    return t, node, kind, cause


def last_time(ds) -> float:
    """The run's last time: its last frame or its last step, whichever is later."""
    times = frame_times(ds)
    t = float(times[-1]) if times.size else 0.0
    if has_variable(ds, "t_step"):
        ts = np.asarray(variable(ds, "t_step"), dtype=float)
        if ts.size:
            t = max(t, float(ts[-1]))
    return t


def interface_nodes(layer) -> np.ndarray:
    """Nodes (1..n-1) whose two cells belong to different layers."""
    layer = np.asarray(layer)
    return np.flatnonzero(layer[1:] != layer[:-1]) + 1


def probe_names(ds) -> list[str]:
    """Names of the probes whose u, p and x histories the run holds, in file order."""
    names = []
    variables = ds.variables if hasattr(ds, "variables") else ds
    for key in variables:
        m = re.fullmatch(r"probe_(.+)_u", str(key))
        if m and has_variable(ds, f"probe_{m.group(1)}_p") and \
                has_variable(ds, f"probe_{m.group(1)}_x"):
            names.append(m.group(1))
    return names


# --------------------------------------------------------------------------------------
# node kinds, vacuums, openings
# --------------------------------------------------------------------------------------


def node_kinds(ds) -> np.ndarray:
    """Kind of every node (int8): BOUNDARY, SPALL, CAVITATION, INTERFACE or OTHER, by
    :func:`emuscl.scheme.nodekinds.classify_nodes` (the split of ``scs_solid`` /
    ``scs_water`` / ``scs_interface``)."""
    layer = np.ascontiguousarray(variable(ds, "layer"))
    phase = np.ascontiguousarray(variable(ds, "phase"))
    kinds = np.full(layer.size + 1, BOUNDARY, dtype=np.int8)
    classify_nodes(phase, layer, kinds)
    return kinds


def vacuum_intervals(ds) -> list[tuple[int, float, float, bool]]:
    """Open intervals of every vacuum from the event list: ``(node, t_open, t_close,
    still_open)``; a vacuum still open at the end closes at the run's last time. A vacuum
    open in the first frame (a gap between layers) opens at that frame's time."""
    t, node, kind = _event_columns(ds)
    t_end = last_time(ds)
    opened: dict[int, float] = {}
    times = frame_times(ds) if has_variable(ds, "time") else np.zeros(0)
    if has_variable(ds, "vacuum") and times.size > 0:
        for ni in np.flatnonzero(frame_values(ds, "vacuum", 0) != 0):
            opened[int(ni)] = float(times[0])
    out: list[tuple[int, float, float, bool]] = []
    for ti, ni, ki in zip(t, node, kind):
        ni = int(ni)
        if ki == EVENT_OPEN:
            opened.setdefault(ni, float(ti))
        elif ni in opened:
            out.append((ni, opened.pop(ni), float(ti), False))
    for ni, t0 in opened.items():
        out.append((ni, t0, max(t_end, t0), True))
    out.sort(key=lambda r: (r[1], r[0]))
    return out


def event_node_kinds(ds) -> np.ndarray:
    """The kind (:func:`node_kinds`) of every event's node, in event order; BOUNDARY for a
    node outside the grid."""
    _, node, _ = _event_columns(ds)
    if node.size == 0:
        return node
    kinds = node_kinds(ds)
    inside = (node >= 0) & (node < kinds.size)
    return np.where(inside, kinds[np.clip(node, 0, kinds.size - 1)], BOUNDARY).astype(int)


def _opening_kinds(ds):
    """(t, node, node kind) of the openings at nodes of the grid, in event order."""
    t, node, kind = _event_columns(ds)
    if t.size == 0:
        return t, node, node
    n_nodes = np.asarray(variable(ds, "layer")).size + 1
    opening = (kind == EVENT_OPEN) & (node >= 0) & (node < n_nodes)
    return t[opening], node[opening], event_node_kinds(ds)[opening]


def first_openings(ds) -> dict[int, float]:
    """First opening time per node kind (SPALL, CAVITATION, INTERFACE, ...)."""
    first: dict[int, float] = {}
    for ti, ki in zip(*_opening_kinds(ds)[::2]):
        first.setdefault(int(ki), float(ti))
    return first


def first_opening(ds, kind: int) -> tuple[float, np.ndarray]:
    """(time of the first opening at a node of ``kind``, the nodes of that kind opening at
    that time); ``(nan, [])`` if none opened."""
    t, node, kinds = _opening_kinds(ds)
    hit = kinds == kind
    if not hit.any():
        return math.nan, np.zeros(0, dtype=int)
    first = int(np.argmax(hit))
    return float(t[first]), node[hit & (t == t[first])]


# --------------------------------------------------------------------------------------
# the deck's side of an analysis
# --------------------------------------------------------------------------------------


def probe_solid(problem, probe_name: str, where: str):
    """The (layer index, material) of a probe whose layer is a solid; else InputError."""
    from .problem import layer_x_extents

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
    try:
        material_speeds(material)
    except ValueError as exc:
        raise InputError(f"{where}: spall readings need a probe on a solid; probe "
                         f"'{probe_name}' is on layer {layer} ({exc})") from None
    return layer, material


def probe_spall_readings(ds, problem, probe_name: str, where: str):
    """:func:`emuscl.velocimetry.read_spall` of the velocity history of probe
    ``probe_name`` of run ``ds``, with the sound speeds of the probe's solid (``problem``:
    the run's resolved deck); InputError for a probe the run lacks or not on a solid."""
    u = _probe_series(ds, probe_name, "u")
    t = np.asarray(variable(ds, "t_step"), dtype=float)
    _, material = probe_solid(problem, probe_name, where)
    return read_spall(t, u, material_speeds(material), window=probe_window(problem, probe_name))


def probe_window(problem, probe_name: str) -> str | None:
    """The material of the layer across the interface a ``{layer, side}`` probe sits on
    (its window), None at a domain end (a free surface) or for a probe given by ``x``."""
    from .problem import ProbeSide

    probe = next(p for p in problem.probes if p.name == probe_name)
    if probe.layer is None:
        return None
    other = probe.layer + (1 if probe.side == ProbeSide.RIGHT else -1)
    if not 0 <= other < len(problem.layers):
        return None
    return problem.layers[other].material


def riemann_states(problem):
    """``((left material, left state), (right material, right state))`` of a Riemann deck
    (two layers with uniform states), None for any other deck."""
    from .problem import is_riemann_deck, riemann_layers

    if not is_riemann_deck(problem):
        return None
    return riemann_layers(problem)


# --------------------------------------------------------------------------------------
# sweep metrics
# --------------------------------------------------------------------------------------


def compute_metrics(ds, problem, metrics: Iterable[str], *, run_time: float = math.nan
                    ) -> dict[str, float]:
    """The named metrics of one run (``ds``: its output, ``problem``: its resolved deck).

    Probe metrics are named ``KIND:PROBE``. ``run_time`` is the run's wall time (s),
    reported by the metric of that name. ``spall_depth`` re-runs ``problem`` up to the
    spall's onset step (a deterministic prefix of the same run) to read the node
    positions at that moment.
    """
    out = {}
    for name in metrics:
        kind, _, probe = name.partition(":")
        if kind not in METRICS:
            raise InputError(f"unknown metric '{kind}'{suggest(kind, METRICS)}")
        value = _METRIC_FUNCTIONS[kind](ds, problem, probe or None, run_time)
        out[name] = float(value)
    return out


def _m_spall_onset_time(ds, problem, probe, run_time):
    return first_opening(ds, SPALL)[0]


def _m_first_cavitation_time(ds, problem, probe, run_time):
    return first_opening(ds, CAVITATION)[0]


def _m_spall_depth(ds, problem, probe, run_time):
    t_onset, nodes = first_opening(ds, SPALL)
    if not math.isfinite(t_onset):
        return math.nan
    from .simulation import Simulation

    t_step = np.asarray(ds["t_step"].values)
    steps = int(np.searchsorted(t_step, t_onset)) + 1  # the onset step, counted from 1
    layer = np.asarray(ds["layer"].values)
    spalled = layer[nodes[0]]  # node i sits between cells i - 1 and i (same layer here)
    nodes = nodes[layer[nodes] == spalled]
    top = int(np.flatnonzero(layer == spalled)[-1]) + 1  # the layer's right end node
    xm, xp = _node_positions_after(Simulation(problem), steps)
    centre = 0.5 * (xm[nodes] + xp[nodes])
    return float(np.mean(xm[top] - centre))


def _node_positions_after(sim, steps: int) -> tuple[np.ndarray, np.ndarray]:
    """(x_minus, x_plus) of the nodes after the first ``steps`` steps of ``sim``'s run,
    stepped in memory: the steps of :meth:`~emuscl.simulation.Simulation.run` (the grid
    steps towards t_end whatever its chunks and frames), without its file."""
    from .scheme.driver import advance_until
    from .scheme.grid import N_XM, N_XP, STEP_OK

    grid, work, t, taken = sim.grid, sim.workspace, sim.t, 0
    t_end = sim.problem.t_end
    while taken < steps and t < t_end:
        chunk = advance_until(grid, work, t, t_end, sim.settings, max_steps=steps - taken)
        if chunk.status != STEP_OK:
            raise sim._failure(chunk.status, chunk.t, work.failure, work.faces, None)
        t, taken = chunk.t, taken + chunk.steps
    return grid.node_f[N_XM].copy(), grid.node_f[N_XP].copy()


def _step_max(name):
    def metric(ds, problem, probe, run_time):
        if name not in ds or ds.sizes.get("t_step", 0) == 0:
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


def _m_free_surface_pullback(ds, problem, probe, run_time):
    return velocity_pullback(_probe_series(ds, probe, "u"))


def _spall_reading(name):
    def metric(ds, problem, probe, run_time):
        value = getattr(probe_spall_readings(ds, problem, probe, f"{name}:{probe}"), name)
        return math.nan if value is None else value
    return metric


def _m_run_time(ds, problem, probe, run_time):
    return run_time


def _m_step_count(ds, problem, probe, run_time):
    return float(ds.sizes.get("t_step", 0))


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
    "spall_strength": _spall_reading("spall_strength"),
    "spall_strength_acoustic": _spall_reading("spall_strength_acoustic"),
    "run_time": _m_run_time,
    "step_count": _m_step_count,
}
assert set(_METRIC_FUNCTIONS) == set(METRICS)
