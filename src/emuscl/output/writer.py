"""The writer of a run file: one NetCDF-4 file per run, kept valid at every moment.

The file is created through h5netcdf (which lays out the netCDF schema) and kept open;
the hot path writes straight to the h5py datasets underneath, and every ``write_*`` call
ends with an HDF5 flush, so a process killed after a call returned leaves a file that
plain xarray reads with everything written so far. ``docs/output.md`` describes the
format, why the file is opened without HDF5 locking and why it is flushed, not closed,
the lock that keeps a second writer out (:mod:`.lock`) and what a failed write does
(:mod:`.io_errors`: an :class:`~emuscl.errors.OutputError`, the handle closed once, the
frames written before kept).
"""

from __future__ import annotations

import math
import os
import re
import warnings
from collections.abc import Mapping, Sequence
from contextlib import contextmanager

import h5netcdf
import numpy as np

from ..errors import InputError, OutputError, one_line, package_version
from . import lock
from .dimensions import size_by_scale
from .groups import create_group, file_layout, group_content, write_in_place
from .io_errors import (
    IO_ERRORS, abandon, errno_of, handle_identity, io_failure, path_identity, replaced,
)
from .reader import check_exists
from .repair import canonical_rewrite, patch_eoa, repair_run
from .schema import (
    CELL_STATIC,
    CELL_VARS,
    CONVENTIONS,
    CYLINDRICAL_CELL_VARS,
    DIMS,
    EVENT_CHUNK,
    EVENT_VARS,
    F8,
    GEOMETRY_ATTR,
    I1,
    I4,
    MATERIAL_SEPARATOR,
    META,
    NODE_VARS,
    PROBE_META,
    PROBE_QUANTITIES,
    ROOT_VARS,
    SCHEMA_VERSION,
    STEP_CHUNK,
    STEP_DIM,
    STEP_DIM_V1,
    STEP_VARS,
    TIME_CHUNK,
    as_array,
    attr_value,
    cell_vars_for,
    check_keys,
    check_name,
    layer_materials,
    probe_variables,
    set_phase_flags,
    set_var_attrs,
)


class RunWriter:
    """Append-only writer of one run file (the format: ``docs/output.md``).

    Use as a context manager or call :meth:`close`. Every ``write_*`` call flushes, so a
    process killed at any moment after a call returned leaves a readable file holding
    everything written so far.
    """

    def __init__(
        self,
        path,
        *,
        n_cells: int,
        cell_static: dict[str, np.ndarray],
        attrs: dict,
        probe_names: Sequence[str] = (),
        layer_materials: Sequence[str] = (),
    ):
        path = os.fspath(path)
        # Validate everything before the file system is touched.
        if isinstance(n_cells, bool) or not isinstance(n_cells, (int, np.integer)) or n_cells < 1:
            raise ValueError(f"n_cells must be a positive integer, got {n_cells!r}")
        n_cells = int(n_cells)
        if not isinstance(cell_static, Mapping):
            raise TypeError("cell_static must be a mapping of arrays")
        check_keys("cell_static", cell_static, CELL_STATIC)
        static = {
            k: as_array(f"cell_static[{k!r}]", cell_static[k], META[k][0], n_cells)
            for k in CELL_STATIC
        }
        probe_names = [check_name("probe name", p) for p in probe_names]
        if len(set(probe_names)) != len(probe_names):
            raise ValueError(f"probe names must be unique, got {probe_names}")
        layer_materials = [str(m) for m in layer_materials]
        for m in layer_materials:
            if MATERIAL_SEPARATOR in m or not m:
                raise ValueError(f"layer material name {m!r}: must be non-empty without ','")
        if layer_materials and static["layer"].size:
            lo, hi = int(static["layer"].min()), int(static["layer"].max())
            if lo < 0 or hi >= len(layer_materials):
                raise ValueError(
                    f"cell_static['layer'] spans {lo}..{hi} but {len(layer_materials)} "
                    "layer materials were given"
                )
        if not isinstance(attrs, Mapping):
            raise TypeError("attrs must be a mapping")
        global_attrs = {str(k): attr_value(str(k), v) for k, v in attrs.items()}
        global_attrs.setdefault("emuscl_version", package_version())
        global_attrs.setdefault("Conventions", CONVENTIONS)
        global_attrs["emuscl_schema_version"] = np.int32(SCHEMA_VERSION)

        self._closed = True
        self.path = path
        self.n_cells = n_cells
        self.cell_vars = cell_vars_for(str(global_attrs.get(GEOMETRY_ATTR, "planar")))
        self.probe_names = list(probe_names)
        self.step_vars = list(STEP_VARS) + [v for p in probe_names for v in probe_variables(p)]
        self.layer_materials = layer_materials

        self._lock = lock.acquire(path)
        try:
            nc = h5netcdf.File(path, "w", locking=False)
        except Exception as exc:
            self._release_lock()
            raise InputError(f"{path}: cannot create output file: {one_line(exc)}") from exc
        try:
            self._create_schema(nc, static, global_attrs)
            self._attach(nc)
            self._flush()
        except BaseException as exc:
            abandon(nc)
            try:
                os.remove(path)
            except OSError:
                pass
            self._closed = True
            self._release_lock()
            if isinstance(exc, IO_ERRORS) and errno_of(exc) is not None:
                raise io_failure(path, exc, "creating the file", "no file was left") from exc
            raise

    # -- construction ----------------------------------------------------------------

    def _create_schema(self, nc, static, global_attrs) -> None:
        n = self.n_cells
        geometry = str(global_attrs.get(GEOMETRY_ATTR, "planar"))
        root_attrs = nc.attrs  # each ``.attrs`` looks the HDF5 object up again
        for k, v in global_attrs.items():
            root_attrs[k] = v
        nc.dimensions = {"time": None, "cell": n, "node": n + 1, STEP_DIM: None, "event": None}
        size_by_scale(nc)
        t = nc.create_variable("time", ("time",), F8, chunks=(TIME_CHUNK,))
        set_var_attrs(t, "time")
        for name in CELL_STATIC:
            var = nc.create_variable(name, ("cell",), META[name][0])
            set_var_attrs(var, name, geometry)
            if name == "layer":
                var.attrs["layer_materials"] = MATERIAL_SEPARATOR.join(self.layer_materials)
            if name == "phase":
                set_phase_flags(var)
            var[:] = static[name]
        for name in self.cell_vars:
            var = nc.create_variable(name, ("time", "cell"), F8, chunks=(1, n))
            set_var_attrs(var, name)
        for name in NODE_VARS:
            var = nc.create_variable(name, ("time", "node"), META[name][0], chunks=(1, n + 1))
            set_var_attrs(var, name)
        for name in STEP_VARS:  # ``t_step`` first: the coordinate of its dimension
            var = nc.create_variable(name, (STEP_DIM,), F8, chunks=(STEP_CHUNK,))
            set_var_attrs(var, name, geometry)
        for p in self.probe_names:
            for var_name, q in zip(probe_variables(p), PROBE_QUANTITIES, strict=True):
                var = nc.create_variable(var_name, (STEP_DIM,), F8, chunks=(STEP_CHUNK,))
                units, what = PROBE_META[q]
                attrs = var.attrs
                attrs["units"] = units
                attrs["long_name"] = f"probe {p}: {what}"
        for name in EVENT_VARS:
            var = nc.create_variable(name, ("event",), META[name][0], chunks=(EVENT_CHUNK,))
            set_var_attrs(var, name)
        nc.flush()

    def _attach(self, nc) -> None:
        """Bind the open h5netcdf file and the h5py datasets of the hot path."""
        self._nc = nc
        self._h5 = nc._h5file
        h5 = self._h5
        self.cell_vars = CELL_VARS + tuple(v for v in CYLINDRICAL_CELL_VARS if v in h5)
        names = ("time", "event", *self.cell_vars, *NODE_VARS, *self.step_vars, *EVENT_VARS)
        self._ds = ds = {k: h5[k] for k in names}  # looked up once: h5py lookups are slow
        self._time_ds = [ds["time"]] + [ds[v] for v in self.cell_vars + NODE_VARS]
        self._step_ds = [ds[v] for v in self.step_vars]  # t_step is the dimension's scale
        self._event_ds = [ds["event"]] + [ds[v] for v in EVENT_VARS]
        self.n_frames = int(h5["time"].shape[0])
        self.n_steps = int(h5["t_step"].shape[0])
        self.n_events = int(h5["event_t"].shape[0])
        self._last_time = float(h5["time"][-1]) if self.n_frames else -math.inf
        self._last_t_step = float(h5["t_step"][-1]) if self.n_steps else -math.inf
        self._last_event_t = float(h5["event_t"][-1]) if self.n_events else -math.inf
        self._identity = handle_identity(h5)
        self._closed = False

    @classmethod
    def reopen(cls, path) -> RunWriter:
        """Continue writing an existing run file (checkpoint/resume)."""
        path = os.fspath(path)
        check_exists(path)
        key = lock.acquire(path)
        try:
            report = repair_run(path)
            if report["repaired"]:
                warnings.warn(f"{path}: {report['message']}", RuntimeWarning, stacklevel=2)
            nc = h5netcdf.File(path, "r+", locking=False)
        except Exception as exc:
            lock.release(key)
            if isinstance(exc, (InputError, OutputError)):
                raise
            raise InputError(f"{path}: cannot open output file: {one_line(exc)}") from exc
        self = cls.__new__(cls)
        self._closed = True
        self._lock = key
        try:
            dims = nc.dimensions
            if STEP_DIM_V1 in dims and STEP_DIM not in dims:
                raise InputError(f"{path}: written with emuscl's run file schema 1 (histories "
                                 f"on a '{STEP_DIM_V1}' dimension); this emuscl continues only "
                                 f"schema {SCHEMA_VERSION} files: rerun the deck")
            missing = [d for d in DIMS if d not in dims]
            missing += [v for v in ROOT_VARS if v not in nc.variables]
            if missing:
                raise InputError(f"{path}: not an emuscl run file (missing {', '.join(missing)})")
            self.path = path
            self.n_cells = int(dims["cell"].size)
            names = []
            for v in nc.variables:
                m = re.fullmatch(r"probe_(.+)_u", v)
                if m and all(pv in nc.variables for pv in probe_variables(m.group(1))):
                    names.append(m.group(1))
            self.probe_names = names
            self.step_vars = list(STEP_VARS) + [v for p in names for v in probe_variables(p)]
            self.layer_materials = layer_materials(
                nc.variables["layer"].attrs.get("layer_materials", "")
            )
            self._attach(nc)
        except BaseException:
            nc.close()
            self._release_lock()
            raise
        return self

    # -- writing ---------------------------------------------------------------------

    def _check_open(self) -> None:
        if self._closed:
            raise ValueError(f"{self.path}: writer is closed")

    @contextmanager
    def _io(self, doing: str = "writing the output"):
        """A failed HDF5/OS write becomes an :class:`OutputError`; the handle is closed."""
        try:
            yield
        except IO_ERRORS as exc:
            self._abandon()
            raise io_failure(self.path, exc, doing) from exc

    def _forget(self) -> None:
        self._closed = True
        self._h5 = self._ds = None
        self._time_ds = self._step_ds = self._event_ds = None

    def _release_lock(self) -> None:
        key, self._lock = getattr(self, "_lock", None), None
        if key is not None:
            lock.release(key)

    def _abandon(self) -> None:
        """Close the handle once after a failed write (:func:`.io_errors.abandon`) and
        make what reached the disk readable (:func:`.repair.patch_eoa`)."""
        if self._closed:
            return
        abandon(self._nc)  # first: the datasets collected after it write nothing
        self._forget()
        if self._identity is not None and path_identity(self.path) == self._identity:
            try:
                patch_eoa(self.path)
            except OSError:
                pass
        self._release_lock()

    def _flush(self) -> None:
        """``H5Fflush``: ``h5netcdf.File.flush`` alone leaves the HDF5 file unflushed."""
        self._h5.flush()

    @staticmethod
    def _resize(datasets, new_len: int) -> None:
        for ds in datasets:
            ds.resize(new_len, axis=0)

    def write_frame(
        self, t: float, cells: dict[str, np.ndarray], nodes: dict[str, np.ndarray]
    ) -> None:
        """Append one frame at time ``t`` (s) and flush."""
        self._check_open()
        t = float(t)
        if not math.isfinite(t):
            raise ValueError(f"frame time must be finite, got {t}")
        if t < self._last_time:
            raise ValueError(f"frame time {t} precedes the last frame ({self._last_time})")
        n = self.n_cells
        check_keys("cells", {k: v for k, v in cells.items() if k in self.cell_vars
                             or k not in CYLINDRICAL_CELL_VARS}, self.cell_vars)
        check_keys("nodes", nodes, NODE_VARS)
        c = {k: as_array(f"cells[{k!r}]", cells[k], F8, n) for k in self.cell_vars}
        d = {k: as_array(f"nodes[{k!r}]", nodes[k], META[k][0], n + 1) for k in NODE_VARS}
        i = self.n_frames
        with self._io("writing a frame"):
            self._resize(self._time_ds, i + 1)
            ds = self._ds
            ds["time"][i] = t
            for k in self.cell_vars:
                ds[k][i, :] = c[k]
            for k in NODE_VARS:
                ds[k][i, :] = d[k]
            self._flush()
        self.n_frames = i + 1
        self._last_time = t

    def write_steps(self, columns: dict[str, np.ndarray]) -> None:
        """Append a batch of step rows (all columns of equal length) and flush."""
        self._check_open()
        check_keys("step columns", columns, self.step_vars)
        k = len(np.atleast_1d(columns["t_step"]))
        cols = {
            name: as_array(f"step column {name!r}", columns[name], F8, k)
            for name in self.step_vars
        }
        if k == 0:
            return
        ts = cols["t_step"]
        if not (ts[0] > self._last_t_step and np.all(ts[1:] > ts[:-1])):
            raise ValueError(
                "t_step must increase strictly (within the batch and after the last row): "
                "it is the coordinate of the time axis of the histories"
            )
        i = self.n_steps
        with self._io("writing the step histories"):
            self._resize(self._step_ds, i + k)
            for name in self.step_vars:
                self._ds[name][i : i + k] = cols[name]
            self._flush()
        self.n_steps = i + k
        self._last_t_step = float(ts[-1])

    def write_events(
        self, t: np.ndarray, node: np.ndarray, kind: np.ndarray, cause: np.ndarray
    ) -> None:
        """Append vacuum open/close events and flush."""
        self._check_open()
        k = len(np.atleast_1d(t))
        ev = {
            "event_t": as_array("event t", np.atleast_1d(t), F8, k),
            "event_node": as_array("event node", np.atleast_1d(node), I4, k),
            "event_kind": as_array("event kind", np.atleast_1d(kind), I1, k),
            "event_cause": as_array("event cause", np.atleast_1d(cause), I1, k),
        }
        if k == 0:
            return
        if np.any((ev["event_node"] < 0) | (ev["event_node"] > self.n_cells)):
            raise ValueError(f"event node out of range 0..{self.n_cells}")
        for name in ("event_kind", "event_cause"):
            if np.any((ev[name] != 0) & (ev[name] != 1)):
                raise ValueError(f"{name} must be 0 or 1")
        et = ev["event_t"]
        if not (et[0] >= self._last_event_t and np.all(et[1:] >= et[:-1])):
            raise ValueError("event times must be non-decreasing")
        i = self.n_events
        with self._io("writing the events"):
            self._resize(self._event_ds, i + k)
            for name in EVENT_VARS:
                self._ds[name][i : i + k] = ev[name]
            self._flush()
        self.n_events = i + k
        self._last_event_t = float(et[-1])

    # -- groups ----------------------------------------------------------------------

    def write_group(
        self,
        name: str,
        data: dict[str, np.ndarray | float | str],
        *,
        units: Mapping[str, str] | None = None,
        dims: Mapping[str, tuple[str, ...]] | None = None,
    ) -> None:
        """Write (or overwrite) the netCDF group ``name`` and flush.

        Arrays (ndim >= 1) become variables on the group's own dimensions (``cell`` or
        ``node`` for those lengths, ``dim_N`` otherwise); bool arrays are stored as int8.
        Scalars (int, float, bool -> int8, 0-d arrays) and strings become group
        attributes. ``units`` optionally gives a ``units`` attribute per variable, ``dims``
        the dimension names of a variable (one per axis, e.g. ``("xt_record", "node")``)
        instead of the automatic ones. Overwriting a group with the same variables (names,
        shapes, dtypes) and attribute names rewrites it in place; otherwise the group is
        deleted and recreated.
        """
        self._check_open()
        check_name("group name", name)
        if name in self._h5 and name not in self._nc.groups:
            raise ValueError(f"group name {name!r} is taken by a variable or dimension")
        content = group_content(name, data, units, self.n_cells, dims)
        with self._io(f"writing the group {name!r}"):
            if name in self._nc.groups:
                group = self._nc.groups[name]
                if file_layout(group) == content.layout():
                    write_in_place(group, self._h5[name], content, self._flush)
                    return
                self._delete_group(name)
            create_group(self._nc, name, content, self._flush)

    def remove_group(self, name: str) -> None:
        """Delete the group ``name`` if the file has one (a stale checkpoint) and flush."""
        self._check_open()
        if name in self._nc.groups:
            with self._io(f"removing the group {name!r}"):
                self._delete_group(name)

    def _delete_group(self, name: str) -> None:
        """Delete a group; h5netcdf cannot, so delete with h5py and reopen h5netcdf."""
        del self._h5[name]
        self._flush()
        self._nc.close()
        nc = h5netcdf.File(self.path, "r+", locking=False)
        if handle_identity(nc._h5file) != self._identity:
            nc.close()
            self._forget()
            self._release_lock()
            raise replaced(self.path)
        self._attach(nc)

    # -- truncation ------------------------------------------------------------------

    @property
    def counts(self) -> dict[str, int]:
        """Rows written so far: ``{"time": frames, "step": steps, "event": events}``."""
        return {"time": self.n_frames, "step": self.n_steps, "event": self.n_events}

    def truncate(
        self,
        *,
        n_frames: int | None = None,
        n_steps: int | None = None,
        n_events: int | None = None,
    ) -> None:
        """Keep only the first ``n_frames`` frames, ``n_steps`` steps, ``n_events`` events."""
        self._check_open()
        for what, n, have in (
            ("n_frames", n_frames, self.n_frames),
            ("n_steps", n_steps, self.n_steps),
            ("n_events", n_events, self.n_events),
        ):
            if n is not None and not (0 <= n <= have):
                raise ValueError(f"{what}={n} outside 0..{have}")
        h5 = self._h5
        with self._io("truncating the file"):
            if n_frames is not None and n_frames < self.n_frames:
                self._resize(self._time_ds, n_frames)
                self.n_frames = n_frames
                self._last_time = float(h5["time"][n_frames - 1]) if n_frames else -math.inf
            if n_steps is not None and n_steps < self.n_steps:
                self._resize(self._step_ds, n_steps)
                self.n_steps = n_steps
                self._last_t_step = float(h5["t_step"][n_steps - 1]) if n_steps else -math.inf
            if n_events is not None and n_events < self.n_events:
                self._resize(self._event_ds, n_events)
                self.n_events = n_events
                self._last_event_t = (float(h5["event_t"][n_events - 1]) if n_events
                                      else -math.inf)
            self._flush()

    def truncate_after(self, t: float) -> dict[str, int]:
        """Drop frames, steps and events later than ``t`` (rows at exactly ``t`` stay).

        Returns the new :attr:`counts`.
        """
        self._check_open()
        t = float(t)

        def keep(arr: np.ndarray) -> int:
            later = np.flatnonzero(arr > t)
            return int(later[0]) if later.size else int(arr.size)

        h5 = self._h5
        self.truncate(
            n_frames=keep(h5["time"][:]),
            n_steps=keep(h5["t_step"][:]),
            n_events=keep(h5["event_t"][:]),
        )
        return self.counts

    # -- closing ---------------------------------------------------------------------

    def close(self, *, canonical: bool = True) -> None:
        """Close the file; by default rewrite it in canonical layout.

        The canonical rewrite (:func:`~emuscl.output.repair.canonical_rewrite`) makes the
        bytes depend only on the content, so a resumed run equals an uninterrupted one;
        ``canonical=False`` skips it (the file is valid either way). It copies the file
        this writer wrote: if another process replaced the path meanwhile, it raises
        :class:`OutputError` and leaves that file alone. A failed write raises
        :class:`OutputError` too; the handle is closed either way, and the lock released.
        """
        if getattr(self, "_closed", True):
            return
        try:
            with self._io("closing the file"):
                self._flush()
                self._nc.close()
            self._forget()
            if canonical:
                canonical_rewrite(self.path, identity=self._identity)
        finally:
            self._release_lock()

    def __enter__(self) -> RunWriter:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.close()
            return
        # An error is on its way out: the file is valid as it is; do not let a failing
        # canonical rewrite (the original stays in place then) mask that error.
        try:
            self.close()
        except Exception:
            pass

    def __repr__(self) -> str:
        state = "closed" if self._closed else "open"
        counts = f"{self.n_frames} frames, {self.n_steps} steps, {self.n_events} events"
        return f"<RunWriter {self.path!r} ({state}, {counts})>"

