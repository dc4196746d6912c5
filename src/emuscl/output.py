"""Run output: one NetCDF-4 file per run, written through h5netcdf, read through xarray.

Schema (DESIGN.md, "Output")
----------------------------
Dimensions: ``time`` (frames, unlimited), ``cell`` (fixed), ``node`` (= cell + 1, fixed),
``step`` (unlimited), ``event`` (unlimited).

* ``time(time)``: frame times, s (the coordinate of the ``time`` dimension).
* ``(time, cell)``: ``x``, ``rho``, ``u``, ``p``, ``e``, ``tau`` -- float64.
* ``(cell)``: ``r``, ``dr`` (float64), ``layer`` (int32), ``phase`` (int8). ``layer`` carries
  the attribute ``layer_materials``: the material names of the deck's layers, **joined by
  commas** (``"steel,water"``; use :func:`layer_materials` to split it). A string array
  does not round-trip through xarray: a one-element array comes back as a bare string and
  an empty one as a float array, so the comma-joined string was chosen; names containing
  a comma are refused.
* ``(time, node)``: ``x_minus``, ``x_plus``, ``damage`` (float64), ``vacuum``, ``cracked``
  (int8).
* ``(step)``: ``t_step``, ``dt``, ``scs``, ``scs_solid``, ``scs_water``, ``scs_interface``,
  ``mass``, ``momentum`` and ``probe_NAME_u``, ``probe_NAME_p``, ``probe_NAME_x`` per probe.
* ``(event)``: ``event_t`` (float64), ``event_node`` (int32), ``event_kind`` (int8, 1 open,
  0 close), ``event_cause`` (int8, 0 local Riemann problem / cavitation, 1 Tuler-Butcher).
* Groups (``failure``, ``checkpoint``, ...): :meth:`RunWriter.write_group`; every group has
  its own dimensions (``cell`` / ``node`` for arrays of those lengths, ``dim_N`` otherwise),
  arrays become variables, scalars and strings become group attributes.
* Global attributes: whatever the caller passes (``title``, ``deck``, ``emuscl_version``,
  ``order``, ``cfl``, material tables as JSON strings, ...) plus ``Conventions`` and
  ``emuscl_schema_version``.

Every variable has ``units`` and ``long_name``; no variable has a ``_FillValue``, so xarray
keeps int8 flags int8 and floats float64. Chunks: one frame per chunk along ``time`` (the
whole ``cell``/``node`` extent), 1024 rows per chunk along ``step`` and ``event``; data
written after creation goes straight to the h5py datasets (h5netcdf only lays out the
schema), which measured about 5x faster than writing through h5netcdf's variables.

Validity at every moment: flush strategy
-----------------------------------------
The file is created at ``path`` directly and kept open; every ``write_*`` call ends with
``h5py.File.flush()`` (``H5Fflush``). A process killed with SIGKILL after a call returned
leaves a file that plain ``xarray.open_dataset(path, engine="h5netcdf")`` reads with
everything written so far (``tests/test_output.py`` kills a writer subprocess and checks).
Note that ``h5netcdf.File.flush()`` alone does *not* flush the HDF5 file: a file killed
after it was unreadable ("bad object header version number") -- hence the h5py flush.

A kill that lands *inside* a write is different: HDF5 has no journal, and it writes the
superblock (which holds the end-of-allocation address, EOA) last in a flush, so the
blocks of the interrupted write can be on disk while the EOA still has its old value;
reading them then fails with "addr overflow". Measured: writer looping over
frame + 1000-step batch + event + checkpoint with no pause, 1000 cells, killed at a
random moment: 2 of 150 and 1 of 100 kills left a file plain xarray could not read
fully; the damage was always confined to the data of the interrupted call, and in the
second series :func:`open_run` read all 100 files and ``reopen`` repaired all 100 (in a
real run writes take a tiny share of the wall time, so the odds per kill are far lower).
Therefore:

* :func:`open_run` (read-only) checks the tail chunks of every variable along ``time``,
  ``step`` and ``event`` (allocated and readable) and shows only the intact rows, with a
  ``RuntimeWarning`` (a reader polling a live file sees the same while a write is in
  progress). It cannot get past a new *group* whose header lies beyond the old EOA; it
  then raises :class:`InputError` naming the repair.
* :func:`repair_run` (used by :meth:`RunWriter.reopen`) restores the EOA from the file
  size (version-0 superblock: one 8-byte field, no checksum), unlinks root members whose
  header is unreadable, and if rows or groups are still torn rewrites the file keeping
  the intact part. Simulated "everything but the superblock reached the disk" for
  frame / step / event / group writes at several sizes: every case repaired, the
  interrupted write included.
* Groups carry ``_emuscl_complete`` (0 while being written, 1 after; three flushes), so a
  checkpoint torn by a kill is reported as missing by :func:`read_group`, never returned
  half old, half new.

Alternatives measured (2-core machine, 11 frame variables + 8 step variables, per frame +
1000-row step batch, ms): n_cells = 1e3 / 1e4 / 1e5 -- keep open + flush 14 / 16 / 49,
flush + fsync 22 / 24 / 65, close + reopen in append mode 25 / 22 / 67 (all through
h5netcdf's variables). The direct h5py path used here: write_frame 4.3 / 14 / 61 ms,
1000-step batch 4.4 / 7 / 6 ms, constructor ~0.2-0.3 s, close with the canonical
rewrite 0.6 / 1.6 / 1.3-5 s for 10 / 44 / 384 MB files (fsync included). Close/reopen buys
no extra safety (the close is a flush: same hazard) and costs more; with HDF5 locking it
would also make the writer fail whenever a reader holds the file. SWMR is out: it needs
``libver="latest"``, readers must pass ``swmr=True`` (plain xarray does not), it forbids
creating groups and attributes once on, and a crashed SWMR writer leaves the superblock
marked "open for writing", which plain readers refuse.

Locking: the writer opens the file with ``locking=False`` (no HDF5 flock), so other
processes can read a running file with plain ``xarray.open_dataset(..., engine=
"h5netcdf")``; with HDF5's default lock they get "unable to lock file". Inside the *same*
process HDF5 refuses to open one file twice with different locking flags ("file locking
flag values don't match"): while a writer is open, read with :func:`open_run` /
:func:`read_group` (they open without locking, and fall back to the locking flags of an
already open plain-xarray handle), or start the process with
``HDF5_USE_FILE_LOCKING=FALSE``. A reader that opens the file while a write is in
progress may see it mid-update and fail; retrying after the write succeeds. Two writers
on one file are not prevented; never run :func:`repair_run` / ``reopen`` on a file whose
writer is still alive.

Canonical layout on close (bitwise-identical resume)
----------------------------------------------------
The byte layout of an HDF5 file depends on the history of writes (batch boundaries,
truncation, group overwrites). So that a run resumed from a checkpoint (``reopen`` +
``truncate_after`` + append) gives a file *bitwise identical* to an uninterrupted run,
:meth:`RunWriter.close` rewrites the file once in a canonical order -- headers first, then
the data of each variable in order, groups sorted by name -- into a temporary file next to
``path`` (``.NAME.XXXX.tmp``) and renames it over ``path`` (atomic: the file stays valid).
The result depends only on the content. ``close(canonical=False)`` skips this (the file
is valid either way). A kill during the rewrite can leave the temporary file behind.
"""

from __future__ import annotations

import json
import math
import os
import re
import struct
import tempfile
import warnings
from collections.abc import Mapping, Sequence

import h5netcdf
import h5py
import numpy as np

try:
    from emuscl.errors import InputError
except ImportError:  # pragma: no cover - fallback when errors.py is absent

    class InputError(ValueError):
        """Bad input (fallback; emuscl.errors provides the real one)."""


__all__ = [
    "RunWriter",
    "open_run",
    "read_group",
    "layer_materials",
    "repair_run",
    "CELL_VARS",
    "NODE_VARS",
    "STEP_VARS",
    "EVENT_VARS",
    "probe_variables",
]

SCHEMA_VERSION = 1
STEP_CHUNK = 1024
EVENT_CHUNK = 1024
TIME_CHUNK = 1024  # of the 1-D ``time`` coordinate
_COMPLETE = "_emuscl_complete"  # group attribute: 0 while a group is being written, 1 after
_COPY_BLOCK_BYTES = 64 * 2**20  # canonical rewrite copies at most this much at once

CELL_STATIC = ("r", "dr", "layer", "phase")
CELL_VARS = ("x", "rho", "u", "p", "e", "tau")
NODE_VARS = ("x_minus", "x_plus", "vacuum", "cracked", "damage")
STEP_VARS = (
    "t_step",
    "dt",
    "scs",
    "scs_solid",
    "scs_water",
    "scs_interface",
    "mass",
    "momentum",
)
EVENT_VARS = ("event_t", "event_node", "event_kind", "event_cause")

F8 = np.dtype("float64")
I1 = np.dtype("int8")
I4 = np.dtype("int32")

# name -> (dtype, units, long_name)
_META: dict[str, tuple[np.dtype, str, str]] = {
    "time": (F8, "s", "frame time"),
    "r": (F8, "m", "mass coordinate of the cell centre"),
    "dr": (F8, "m", "mass width of the cell"),
    "layer": (I4, "1", "0-based index of the deck layer"),
    "phase": (I1, "1", "phase code of the cell material"),
    "x": (F8, "m", "cell centre position"),
    "rho": (F8, "kg m-3", "density"),
    "u": (F8, "m s-1", "velocity"),
    "p": (F8, "Pa", "pressure"),
    "e": (F8, "J kg-1", "specific internal energy"),
    "tau": (F8, "Pa", "shear stress"),
    "x_minus": (F8, "m", "node position, left face"),
    "x_plus": (F8, "m", "node position, right face"),
    "vacuum": (I1, "1", "vacuum at node"),
    "cracked": (I1, "1", "node cracked (phi of eq. 2.11)"),
    "damage": (F8, "1", "Tuler-Butcher damage integral divided by K"),
    "t_step": (F8, "s", "time at the end of the step"),
    "dt": (F8, "s", "time step"),
    "scs": (F8, "m", "sum of vacuum widths (SCS)"),
    "scs_solid": (F8, "m", "sum of vacuum widths between solids (spall)"),
    "scs_water": (F8, "m", "sum of vacuum widths in water (cavitation)"),
    "scs_interface": (F8, "m", "sum of vacuum widths at layer interfaces"),
    "mass": (F8, "kg m-2", "total mass per unit area"),
    "momentum": (F8, "kg m-1 s-1", "total momentum per unit area"),
    "event_t": (F8, "s", "time of the vacuum event"),
    "event_node": (I4, "1", "node index of the vacuum event"),
    "event_kind": (I1, "1", "vacuum event kind"),
    "event_cause": (I1, "1", "vacuum event cause"),
}
_FLAGS: dict[str, tuple[list[int], str]] = {
    "vacuum": ([0, 1], "closed open"),
    "cracked": ([0, 1], "intact cracked"),
    "event_kind": ([0, 1], "close open"),
    "event_cause": ([0, 1], "local_riemann_problem_or_cavitation tuler_butcher_fracture"),
}
_PROBE_META = {
    "u": ("m s-1", "velocity"),
    "p": ("Pa", "pressure"),
    "x": ("m", "position"),
}


def probe_variables(name: str) -> tuple[str, str, str]:
    """The step variables of probe ``name``: ``probe_NAME_u``, ``_p``, ``_x``."""
    return (f"probe_{name}_u", f"probe_{name}_p", f"probe_{name}_x")


def layer_materials(ds_or_attr) -> list[str]:
    """The material names of the layers from a run dataset (or the raw attribute)."""
    attr = ds_or_attr
    if hasattr(ds_or_attr, "variables"):
        attr = ds_or_attr["layer"].attrs.get("layer_materials", "")
    if not isinstance(attr, str):  # tolerate a string array written by someone else
        return [str(a) for a in np.atleast_1d(attr)]
    return attr.split(",") if attr else []


# --------------------------------------------------------------------------- helpers


def _attr_value(key: str, value):
    """Convert a Python/NumPy value into something h5netcdf stores and xarray returns."""
    if isinstance(value, str):
        return value
    if isinstance(value, (bool, np.bool_)):
        return np.int8(value)
    if isinstance(value, int):
        return np.int64(value)
    if isinstance(value, float):
        return np.float64(value)
    if isinstance(value, np.generic):
        if value.dtype.kind in "iuf":
            return value
        if value.dtype.kind in "US":
            return str(value)
    if isinstance(value, Mapping):
        return json.dumps(value)
    if isinstance(value, (list, tuple, np.ndarray)):
        arr = np.asarray(value)
        if arr.ndim == 1 and arr.size > 0 and arr.dtype.kind in "iuf":
            return arr
        if arr.ndim == 1 and arr.size > 0 and arr.dtype.kind == "b":
            return arr.astype(np.int8)
        return json.dumps(np.asarray(value).tolist() if isinstance(value, np.ndarray) else value)
    raise TypeError(f"attribute {key!r}: cannot store a value of type {type(value).__name__}")


def _attr_type(value, stored: bool = False) -> str:
    """Type code of a converted scalar attribute value (or of a stored attribute dtype)."""
    dtype = value if stored else (None if isinstance(value, str) else np.asarray(value).dtype)
    if dtype is None or h5py.check_string_dtype(dtype) is not None:
        return "str"
    return np.dtype(dtype).str


def _is_complete(attrs) -> bool:
    """A group is complete unless its ``_emuscl_complete`` attribute says 0."""
    flag = np.asarray(attrs.get(_COMPLETE, 1)).reshape(-1)
    return flag.size == 0 or int(flag[0]) == 1


def _py(value):
    """Attribute value as read back -> plain Python where that is exact."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, bytes):
        return value.decode()
    return value


_NAME_RE = re.compile(r"^[A-Za-z_][A-Za-z0-9_.+-]*$")


def _check_name(what: str, name) -> str:
    if not isinstance(name, str) or not _NAME_RE.match(name):
        raise ValueError(
            f"{what} {name!r}: must start with a letter or '_' and contain only letters, "
            "digits and _ . + -"
        )
    return name


def _as_array(what: str, value, dtype: np.dtype, length: int) -> np.ndarray:
    arr = np.asarray(value)
    if arr.shape != (length,):
        raise ValueError(f"{what}: expected shape ({length},), got {arr.shape}")
    kinds = "biu" if dtype.kind in "iu" else "biuf"
    if arr.dtype.kind not in kinds:
        raise TypeError(f"{what}: expected {dtype} values, got dtype {arr.dtype}")
    if dtype.kind in "iu" and arr.dtype != dtype and arr.size:
        info = np.iinfo(dtype)
        if arr.min() < info.min or arr.max() > info.max:
            raise ValueError(f"{what}: values out of range for {dtype}")
    return np.ascontiguousarray(arr, dtype=dtype)


def _check_keys(what: str, given: Mapping, expected: Sequence[str]) -> None:
    missing = [k for k in expected if k not in given]
    extra = [k for k in given if k not in expected]
    if missing or extra:
        parts = []
        if missing:
            parts.append(f"missing {', '.join(missing)}")
        if extra:
            parts.append(f"unknown {', '.join(map(str, extra))}")
        raise ValueError(f"{what}: {'; '.join(parts)}")


def _one_line(exc: BaseException) -> str:
    text = str(exc) or type(exc).__name__
    return " ".join(text.split())


def _default_version() -> str:
    try:
        from importlib.metadata import version

        return version("emuscl")
    except Exception:  # pragma: no cover - not installed
        return "unknown"


def _set_var_attrs(var, name: str) -> None:
    _, units, long_name = _META[name]
    var.attrs["units"] = units
    var.attrs["long_name"] = long_name
    if name in _FLAGS:
        values, meanings = _FLAGS[name]
        var.attrs["flag_values"] = np.array(values, dtype=_META[name][0])
        var.attrs["flag_meanings"] = meanings


# --------------------------------------------------------------------------- writer


class RunWriter:
    """Append-only writer of one run file (see the module docstring for the schema).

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
        _check_keys("cell_static", cell_static, CELL_STATIC)
        static = {
            k: _as_array(f"cell_static[{k!r}]", cell_static[k], _META[k][0], n_cells)
            for k in CELL_STATIC
        }
        probe_names = [_check_name("probe name", p) for p in probe_names]
        if len(set(probe_names)) != len(probe_names):
            raise ValueError(f"probe names must be unique, got {probe_names}")
        layer_materials = [str(m) for m in layer_materials]
        for m in layer_materials:
            if "," in m or not m:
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
        global_attrs = {str(k): _attr_value(str(k), v) for k, v in attrs.items()}
        global_attrs.setdefault("emuscl_version", _default_version())
        global_attrs.setdefault("Conventions", "CF-1.8")
        global_attrs["emuscl_schema_version"] = np.int32(SCHEMA_VERSION)

        self._closed = True
        self.path = path
        self.n_cells = n_cells
        self.probe_names = list(probe_names)
        self.step_vars = list(STEP_VARS) + [v for p in probe_names for v in probe_variables(p)]
        self.layer_materials = layer_materials

        try:
            nc = h5netcdf.File(path, "w", locking=False)
        except Exception as exc:
            raise InputError(f"{path}: cannot create output file: {_one_line(exc)}") from exc
        try:
            self._create_schema(nc, static, global_attrs)
            self._attach(nc)
            self._flush()
        except BaseException:
            try:
                nc.close()
            except Exception:
                pass
            try:
                os.remove(path)
            except OSError:
                pass
            self._closed = True
            raise

    # -- construction ----------------------------------------------------------------

    def _create_schema(self, nc, static, global_attrs) -> None:
        n = self.n_cells
        for k, v in global_attrs.items():
            nc.attrs[k] = v
        nc.dimensions = {"time": None, "cell": n, "node": n + 1, "step": None, "event": None}
        t = nc.create_variable("time", ("time",), F8, chunks=(TIME_CHUNK,))
        _set_var_attrs(t, "time")
        for name in CELL_STATIC:
            var = nc.create_variable(name, ("cell",), _META[name][0])
            _set_var_attrs(var, name)
            if name == "layer":
                var.attrs["layer_materials"] = ",".join(self.layer_materials)
            if name == "phase":
                try:
                    from emuscl.materials import PHASE_NAMES

                    codes = sorted(PHASE_NAMES)
                    var.attrs["flag_values"] = np.array(codes, dtype=I1)
                    var.attrs["flag_meanings"] = " ".join(PHASE_NAMES[c] for c in codes)
                except Exception:  # pragma: no cover - materials unavailable
                    pass
            var[:] = static[name]
        for name in CELL_VARS:
            var = nc.create_variable(name, ("time", "cell"), F8, chunks=(1, n))
            _set_var_attrs(var, name)
        for name in NODE_VARS:
            var = nc.create_variable(name, ("time", "node"), _META[name][0], chunks=(1, n + 1))
            _set_var_attrs(var, name)
        for name in STEP_VARS:
            var = nc.create_variable(name, ("step",), F8, chunks=(STEP_CHUNK,))
            _set_var_attrs(var, name)
        for p in self.probe_names:
            for var_name, q in zip(probe_variables(p), "upx", strict=True):
                var = nc.create_variable(var_name, ("step",), F8, chunks=(STEP_CHUNK,))
                units, what = _PROBE_META[q]
                var.attrs["units"] = units
                var.attrs["long_name"] = f"probe {p}: {what}"
        for name in EVENT_VARS:
            var = nc.create_variable(name, ("event",), _META[name][0], chunks=(EVENT_CHUNK,))
            _set_var_attrs(var, name)
        nc.flush()

    def _attach(self, nc) -> None:
        """Bind the open h5netcdf file and the h5py datasets of the hot path."""
        self._nc = nc
        self._h5 = nc._h5file
        h5 = self._h5
        names = ("time", "step", "event", *CELL_VARS, *NODE_VARS, *self.step_vars, *EVENT_VARS)
        self._ds = ds = {k: h5[k] for k in names}  # h5py lookups cost ~20 us each
        self._time_ds = [ds["time"]] + [ds[v] for v in CELL_VARS + NODE_VARS]
        self._step_ds = [ds["step"]] + [ds[v] for v in self.step_vars]
        self._event_ds = [ds["event"]] + [ds[v] for v in EVENT_VARS]
        self.n_frames = int(h5["time"].shape[0])
        self.n_steps = int(h5["t_step"].shape[0])
        self.n_events = int(h5["event_t"].shape[0])
        self._last_time = float(h5["time"][-1]) if self.n_frames else -math.inf
        self._last_t_step = float(h5["t_step"][-1]) if self.n_steps else -math.inf
        self._last_event_t = float(h5["event_t"][-1]) if self.n_events else -math.inf
        self._closed = False

    @classmethod
    def reopen(cls, path) -> RunWriter:
        """Continue writing an existing run file (checkpoint/resume)."""
        path = os.fspath(path)
        if not os.path.isfile(path):
            raise InputError(f"{path}: no such output file")
        report = repair_run(path)
        if report["repaired"]:
            warnings.warn(f"{path}: {report['message']}", RuntimeWarning, stacklevel=2)
        try:
            nc = h5netcdf.File(path, "r+", locking=False)
        except Exception as exc:
            raise InputError(f"{path}: cannot open output file: {_one_line(exc)}") from exc
        self = cls.__new__(cls)
        self._closed = True
        try:
            dims = nc.dimensions
            needed = ("time", "cell", "node", "step", "event")
            missing = [d for d in needed if d not in dims]
            missing += [
                v
                for v in ("time",) + CELL_STATIC + CELL_VARS + NODE_VARS + STEP_VARS + EVENT_VARS
                if v not in nc.variables
            ]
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
            raise
        return self

    # -- writing ---------------------------------------------------------------------

    def _check_open(self) -> None:
        if self._closed:
            raise ValueError(f"{self.path}: writer is closed")

    def _flush(self) -> None:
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
        _check_keys("cells", cells, CELL_VARS)
        _check_keys("nodes", nodes, NODE_VARS)
        c = {k: _as_array(f"cells[{k!r}]", cells[k], F8, n) for k in CELL_VARS}
        d = {k: _as_array(f"nodes[{k!r}]", nodes[k], _META[k][0], n + 1) for k in NODE_VARS}
        i = self.n_frames
        self._resize(self._time_ds, i + 1)
        ds = self._ds
        ds["time"][i] = t
        for k in CELL_VARS:
            ds[k][i, :] = c[k]
        for k in NODE_VARS:
            ds[k][i, :] = d[k]
        self._flush()
        self.n_frames = i + 1
        self._last_time = t

    def write_steps(self, columns: dict[str, np.ndarray]) -> None:
        """Append a batch of step rows (all columns of equal length) and flush."""
        self._check_open()
        _check_keys("step columns", columns, self.step_vars)
        k = len(np.atleast_1d(columns["t_step"]))
        cols = {
            name: _as_array(f"step column {name!r}", columns[name], F8, k)
            for name in self.step_vars
        }
        if k == 0:
            return
        ts = cols["t_step"]
        if not (ts[0] >= self._last_t_step and np.all(ts[1:] >= ts[:-1])):
            raise ValueError(
                "t_step must be non-decreasing (within the batch and after the last row)"
            )
        i = self.n_steps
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
            "event_t": _as_array("event t", np.atleast_1d(t), F8, k),
            "event_node": _as_array("event node", np.atleast_1d(node), I4, k),
            "event_kind": _as_array("event kind", np.atleast_1d(kind), I1, k),
            "event_cause": _as_array("event cause", np.atleast_1d(cause), I1, k),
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
        self._resize(self._event_ds, i + k)
        for name in EVENT_VARS:
            self._ds[name][i : i + k] = ev[name]
        self._flush()
        self.n_events = i + k
        self._last_event_t = float(et[-1])

    # -- groups ----------------------------------------------------------------------

    def _group_dim(self, size: int) -> str:
        if size == self.n_cells:
            return "cell"
        if size == self.n_cells + 1:
            return "node"
        return f"dim_{size}"

    def write_group(
        self,
        name: str,
        data: dict[str, np.ndarray | float | str],
        *,
        units: Mapping[str, str] | None = None,
    ) -> None:
        """Write (or overwrite) the netCDF group ``name`` and flush.

        Arrays (ndim >= 1) become variables on the group's own dimensions (``cell`` or
        ``node`` for those lengths, ``dim_N`` otherwise); bool arrays are stored as int8.
        Scalars (int, float, bool -> int8, 0-d arrays) and strings become group
        attributes. ``units`` optionally gives a ``units`` attribute per variable.
        Overwriting a group with the same variables (names, shapes, dtypes) and attribute
        names rewrites it in place; otherwise the group is deleted and recreated.
        """
        self._check_open()
        _check_name("group name", name)
        if name in self._h5 and name not in self._nc.groups:
            raise ValueError(f"group name {name!r} is taken by a variable or dimension")
        units = dict(units or {})
        arrays: dict[str, np.ndarray] = {}
        scalars: dict[str, object] = {}
        for key, value in data.items():
            _check_name(f"group {name!r} entry", key)
            if isinstance(value, np.ndarray) and value.ndim >= 1:
                arr = value
                if arr.dtype.kind == "b":
                    arr = arr.astype(np.int8)
                elif arr.dtype.kind in "SO":
                    arr = arr.astype(str)
                elif arr.dtype.kind not in "iufU":
                    raise TypeError(f"group {name!r} entry {key!r}: unsupported dtype {arr.dtype}")
                arrays[key] = np.ascontiguousarray(arr)
            else:
                if isinstance(value, np.ndarray):
                    value = value[()]
                if isinstance(value, (list, tuple)):
                    raise TypeError(f"group {name!r} entry {key!r}: pass sequences as numpy arrays")
                scalars[key] = _attr_value(key, value)
        unknown_units = [k for k in units if k not in arrays]
        if unknown_units:
            raise ValueError(f"units given for unknown group variables: {unknown_units}")
        dims: dict[str, int] = {}
        var_dims: dict[str, tuple[str, ...]] = {}
        for key, arr in arrays.items():
            dd: list[str] = []
            for s in arr.shape:  # a dimension name may appear only once per variable
                d = self._group_dim(s)
                dd.append(d if d not in dd else f"dim_{s}")
            dd = tuple(dd)
            var_dims[key] = dd
            for d, s in zip(dd, arr.shape, strict=True):
                dims[d] = s
        clash = sorted(set(dims) & set(arrays))
        if clash:
            raise ValueError(f"group {name!r}: entry names {clash} clash with dimension names")

        spec = self._group_spec_new(arrays, var_dims, scalars, units)
        if name in self._nc.groups:
            g = self._nc.groups[name]
            if self._group_spec_file(g) == spec:
                # Three flushes: "incomplete" is on disk before any data changes, and
                # "complete" only after all of it (a kill in between is detectable).
                # ``modify`` keeps attribute order (assignment would move the key last).
                h5g = self._h5[name]
                h5g.attrs.modify(_COMPLETE, np.int8(0))
                self._flush()
                for key, arr in arrays.items():
                    g.variables[key][...] = arr.astype(object) if arr.dtype.kind == "U" else arr
                for key, value in scalars.items():
                    h5g.attrs.modify(key, value)
                self._flush()
                h5g.attrs.modify(_COMPLETE, np.int8(1))
                self._flush()
                return
            self._delete_group(name)

        g = self._nc.create_group(name)
        g.attrs[_COMPLETE] = np.int8(0)
        g.dimensions = dims
        for key, value in scalars.items():
            g.attrs[key] = value
        for key, arr in arrays.items():
            dtype = h5py.string_dtype() if arr.dtype.kind == "U" else arr.dtype
            var = g.create_variable(key, var_dims[key], dtype)
            if key in units:
                var.attrs["units"] = str(units[key])
            var[...] = arr.astype(object) if arr.dtype.kind == "U" else arr
        self._nc.flush()
        self._flush()
        self._h5[name].attrs.modify(_COMPLETE, np.int8(1))
        self._flush()

    @staticmethod
    def _group_spec_new(arrays, var_dims, scalars, units):
        variables = tuple(
            (
                k,
                arr.shape,
                "str" if arr.dtype.kind == "U" else arr.dtype.str,
                var_dims[k],
                units.get(k),
            )
            for k, arr in arrays.items()
        )
        return variables, tuple((k, _attr_type(v)) for k, v in scalars.items())

    @staticmethod
    def _group_spec_file(g):
        variables = tuple(
            (
                k,
                var.shape,
                "str" if var.dtype is str else np.dtype(var.dtype).str,
                tuple(var.dimensions),
                var.attrs.get("units"),
            )
            for k, var in g.variables.items()
        )
        h5attrs = g._h5group.attrs
        attrs = tuple(
            (k, _attr_type(h5attrs.get_id(k).dtype, stored=True)) for k in g.attrs if k != _COMPLETE
        )
        return variables, attrs

    def _delete_group(self, name: str) -> None:
        """Delete a group; h5netcdf cannot, so delete with h5py and reopen h5netcdf."""
        del self._h5[name]
        self._flush()
        self._nc.close()
        self._attach(h5netcdf.File(self.path, "r+", locking=False))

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
            self._last_event_t = float(h5["event_t"][n_events - 1]) if n_events else -math.inf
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
        """Close the file; by default rewrite it in canonical layout (module docstring)."""
        if getattr(self, "_closed", True):
            return
        self._closed = True
        try:
            self._flush()
        finally:
            self._nc.close()
            self._h5 = self._ds = None
            self._time_ds = self._step_ds = self._event_ds = None
        if canonical:
            _canonical_rewrite(self.path)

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


# --------------------------------------------------------------------------- canonical copy


def _copy_group(src, dst, limits: Mapping[str, int] | None = None) -> None:
    """Copy a netCDF group (dims, variables, attributes, subgroups) in canonical order.

    The schema goes through h5netcdf (so the copy is a proper netCDF-4 file); sizes and
    data go through the h5py datasets underneath (h5netcdf's ``shape`` is slow).
    """
    for k, v in src.attrs.items():
        dst.attrs[k] = v
    limits = dict(limits or {})
    # netCDF dimension ids give the original order (h5netcdf lists HDF5 creation order,
    # which moves a dimension behind the others once its coordinate variable exists)
    dims = sorted(src.dimensions.items(), key=lambda item: int(item[1]._dimid))
    sizes = {name: d.size for name, d in dims}
    unlimited = {name for name, d in dims if d.isunlimited()}
    for name, limit in limits.items():
        if name in unlimited:
            sizes[name] = min(sizes[name], int(limit))
    dst.dimensions = {name: (None if name in unlimited else sizes[name]) for name in sizes}
    pairs = []
    for name, var in src.variables.items():
        sds = var._h5ds
        attrs = dict(var.attrs)
        fill = attrs.pop("_FillValue", None)
        kwargs = {}
        if sds.chunks is not None:
            kwargs["chunks"] = sds.chunks
        if fill is not None:
            kwargs["fillvalue"] = fill
        dtype = h5py.string_dtype() if h5py.check_string_dtype(sds.dtype) else sds.dtype
        dvar = dst.create_variable(name, var.dimensions, dtype, **kwargs)
        for k, v in attrs.items():
            dvar.attrs[k] = v
        shape = tuple(
            min(n, sizes[d]) if d in unlimited and d in limits else n
            for n, d in zip(sds.shape, var.dimensions, strict=True)
        )
        pairs.append((sds, dvar._h5ds, shape))
    dst_h5 = dst._h5group
    for name in unlimited:
        if name not in src.variables and sizes[name]:
            dst_h5[name].resize((sizes[name],))
    for sds, dds, shape in pairs:
        if dds.shape != shape:
            dds.resize(shape)
        if 0 in shape:
            continue
        if len(shape) == 0:
            dds[()] = sds[()]
            continue
        row = max(1, int(np.prod(shape[1:], dtype=np.int64)) * max(sds.dtype.itemsize, 1))
        block = max(1, _COPY_BLOCK_BYTES // row)
        if sds.chunks is not None:  # whole chunks per block
            c0 = sds.chunks[0]
            block = max(c0, block // c0 * c0)
        for i in range(0, shape[0], block):
            j = min(i + block, shape[0])
            dds[i:j] = sds[i:j]
    for name in sorted(src.groups):
        group = src.groups[name]
        if not _is_complete(group.attrs):
            continue  # torn by a kill while it was written: useless, dropped
        _copy_group(group, dst.create_group(name))


def _canonical_rewrite(path: str, limits: Mapping[str, int] | None = None) -> None:
    directory = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix=f".{os.path.basename(path)}.", suffix=".tmp", dir=directory)
    os.close(fd)
    try:
        with (
            h5netcdf.File(path, "r", locking=False) as src,
            h5netcdf.File(tmp, "w", locking=False) as dst,
        ):
            _copy_group(src, dst, limits)
        with open(tmp, "rb") as fh:
            os.fsync(fh.fileno())
        os.chmod(tmp, os.stat(path).st_mode & 0o7777)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.remove(tmp)
        except OSError:
            pass
        raise


# --------------------------------------------------------------------------- salvage

_ROOT_NAMES = frozenset(
    ("time", "cell", "node", "step", "event")
    + CELL_STATIC
    + CELL_VARS
    + NODE_VARS
    + STEP_VARS
    + EVENT_VARS
)


def _unlimited_members(h5) -> dict[str, list[str]]:
    """Names of the root datasets along each unlimited dimension (schema knowledge)."""
    probes = [k for k in h5 if k.startswith("probe_")]
    members = {
        "time": ["time", *CELL_VARS, *NODE_VARS],
        "step": [*STEP_VARS, *probes],
        "event": list(EVENT_VARS),
    }
    return {dim: [k for k in names if k in h5] for dim, names in members.items()}


def _intact_length(ds) -> int:
    """Rows of ``ds`` (along axis 0) whose chunks are allocated and readable.

    Only the tail is examined, chunk by chunk backwards, until one chunk passes: a kill
    inside a flush can only damage what the interrupted call was writing.
    """
    n = int(ds.shape[0])
    if n == 0 or ds.chunks is None:
        return n
    c = int(ds.chunks[0])
    start = (n - 1) // c * c
    while start >= 0:
        stop = min(n, start + c)
        try:
            info = ds.id.get_chunk_info_by_coord((start,) + (0,) * (ds.ndim - 1))
            ok = info.byte_offset is not None
            if ok:
                ds[start:stop]
        except Exception:
            ok = False
        if ok:
            return stop
        start -= c
    return 0


def _intact_lengths(h5) -> dict[str, tuple[int, int]]:
    """``{dim: (length, intact length)}`` for the unlimited dimensions of a run file.

    The length is what a reader sees (the longest member); the intact length is the
    number of rows present and readable in *every* member.
    """
    out = {}
    for dim, names in _unlimited_members(h5).items():
        if not names:
            continue
        length = max(int(h5[k].shape[0]) for k in names)
        intact = min(_intact_length(h5[k]) for k in names)
        out[dim] = (length, intact)
    return out


_HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"


def _superblock_eoa(fh) -> int | None:
    """End-of-allocation address of a version-0 superblock at offset 0 (else None)."""
    fh.seek(0)
    head = fh.read(48)
    if len(head) < 48 or head[:8] != _HDF5_SIGNATURE or head[8] != 0 or head[13] != 8:
        return None
    base, eoa = struct.unpack_from("<Q", head, 24)[0], struct.unpack_from("<Q", head, 40)[0]
    return eoa if base == 0 else None


def _patch_eoa(path: str) -> bool:
    """Raise a stale end-of-allocation address in the superblock to the file size.

    HDF5 writes the superblock last when it flushes, so a kill inside a flush leaves
    every other block of that flush on disk but the old EOA in the superblock; reads of
    the new blocks then fail with "addr overflow". Version-0 superblocks (what h5netcdf
    writes with the default ``libver``) carry no checksum, so the fix is one 8-byte write.
    """
    with open(path, "r+b") as fh:
        eoa = _superblock_eoa(fh)
        eof = os.fstat(fh.fileno()).st_size
        if eoa is None or eof <= eoa:
            return False
        fh.seek(40)
        fh.write(struct.pack("<Q", eof))
        fh.flush()
        os.fsync(fh.fileno())
    return True


def repair_run(path) -> dict:
    """Repair a run file whose writer was killed inside a write (used by ``reopen``).

    Steps: (1) a stale superblock EOA is raised to the file size; (2) root members whose
    object header cannot be read (a group being created) are unlinked; (3) if a
    dimension's tail is still not intact in every variable, or a group is marked
    incomplete, the file is rewritten (canonical layout) keeping only the intact rows and
    the complete groups. Never call it on a file a live writer still has open.

    Returns ``{"repaired": bool, "message": str, "eoa_patched": bool,
    "dropped_groups": [...], "trimmed": {dim: (length, kept)}}``.
    """
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise InputError(f"{path}: no such output file")
    report = {
        "repaired": False,
        "message": "",
        "eoa_patched": False,
        "dropped_groups": [],
        "trimmed": {},
    }
    try:
        report["eoa_patched"] = _patch_eoa(path)
        with h5py.File(path, "r+", locking=False) as h5:
            for name in list(h5):
                try:
                    obj = h5[name]
                except Exception:  # object header not on disk (a group being created)
                    if name in _ROOT_NAMES or name.startswith("probe_"):
                        raise
                    del h5[name]
                    report["dropped_groups"].append(name)
                    continue
                if isinstance(obj, h5py.Group) and not _is_complete(obj.attrs):
                    report["dropped_groups"].append(name)
            damage = {d: li for d, li in _intact_lengths(h5).items() if li[1] < li[0]}
        report["trimmed"] = damage
        if damage or report["dropped_groups"]:
            _canonical_rewrite(path, limits={d: li[1] for d, li in damage.items()})
    except InputError:
        raise
    except Exception as exc:
        raise _open_error(path, exc) from exc
    parts = []
    if report["eoa_patched"]:
        parts.append("end-of-file address restored")
    if report["dropped_groups"]:
        parts.append(f"dropped incomplete groups {report['dropped_groups']}")
    if damage:
        parts.append(
            "kept the intact rows ("
            + ", ".join(f"{d} {k} of {n}" for d, (n, k) in damage.items())
            + ")"
        )
    report["repaired"] = bool(parts)
    report["message"] = "the last write was interrupted; " + "; ".join(parts) if parts else "intact"
    return report


# --------------------------------------------------------------------------- reading


def _open_error(path: str, exc: BaseException) -> InputError:
    if isinstance(exc, FileNotFoundError) or not os.path.exists(path):
        return InputError(f"{path}: no such output file")
    hint = ""
    try:
        with open(path, "rb") as fh:
            if fh.read(8) == _HDF5_SIGNATURE:
                hint = (
                    " (if its writer was killed, RunWriter.reopen or"
                    " emuscl.output.repair_run repairs it)"
                )
    except OSError:
        pass
    return InputError(f"{path}: not a readable emuscl/NetCDF-4 file: {_one_line(exc)}{hint}")


def _open_for_reading(opener, path):
    """``opener(path, locking=False)``; if this process already holds the file open
    *with* HDF5 locking (a plain ``xarray.open_dataset``), HDF5 refuses a second open
    with other locking flags -- then open it the way it is already open."""
    try:
        return opener(path, locking=False)
    except OSError as exc:
        if "locking flag" not in str(exc):
            raise
        return opener(path)


def open_run(path):
    """Open a run file as an :class:`xarray.Dataset` (lazy; close it when done).

    Works while a :class:`RunWriter` of this process still has the file open (both open
    it without HDF5 file locking). Raises :class:`InputError` with a one-line message if
    the file is missing or unreadable.
    """
    import xarray as xr

    path = os.fspath(path)
    if not os.path.isfile(path):
        raise InputError(f"{path}: no such output file")
    try:
        with _open_for_reading(h5py.File, path) as h5:
            damage = {d: li for d, li in _intact_lengths(h5).items() if li[1] < li[0]}
            time_attrs = dict(h5["time"].attrs) if "time" in damage else {}
            time_values = h5["time"][: damage["time"][1]] if "time" in damage else None
        # A damaged ``time`` chunk would break xarray's eager index: read it ourselves.
        drop = ["time"] if "time" in damage else None
        ds = _open_for_reading(
            lambda p, **kw: xr.open_dataset(
                p, engine="h5netcdf", driver_kwds=kw, decode_timedelta=False, drop_variables=drop
            ),
            path,
        )
    except Exception as exc:
        raise _open_error(path, exc) from exc
    if damage:
        what = ", ".join(f"{d} {k} of {n}" for d, (n, k) in damage.items())
        warnings.warn(
            f"{path}: the last write is incomplete (still in progress, or its writer was "
            f"killed); showing the intact rows ({what}); "
            "if it was killed, RunWriter.reopen or repair_run repairs the file",
            RuntimeWarning,
            stacklevel=2,
        )
        ds = ds.isel({d: slice(0, k) for d, (n, k) in damage.items()})
        if time_values is not None:
            keep = ("units", "long_name")
            attrs = {
                k: (v.decode() if isinstance(v, bytes) else v)
                for k, v in time_attrs.items()
                if k in keep
            }
            ds = ds.assign_coords(time=("time", time_values, attrs))
    return ds


def read_group(path, name: str) -> dict | None:
    """The contents of group ``name`` as written by :meth:`RunWriter.write_group`.

    Variables come back as numpy arrays (string arrays as ``str`` arrays), attributes as
    Python scalars / strings (bools as 0/1 ints). ``None`` if the group does not exist.
    """
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise InputError(f"{path}: no such output file")
    try:
        f = _open_for_reading(h5netcdf.File, path)
    except Exception as exc:
        raise _open_error(path, exc) from exc
    with f:
        if name not in f.groups:
            return None
        g = f.groups[name]
        if not _is_complete(g.attrs):
            warnings.warn(
                f"{path}: group {name!r} is incomplete (its writer was killed while writing "
                "it); ignoring it",
                RuntimeWarning,
                stacklevel=2,
            )
            return None
        out: dict = {}
        for k, v in g.attrs.items():
            if k != _COMPLETE:
                out[k] = _py(v)
        for k, var in g.variables.items():
            arr = np.asarray(var[...])
            if arr.dtype.kind in "OS":
                arr = np.array(
                    [a.decode() if isinstance(a, bytes) else str(a) for a in arr.ravel()], dtype=str
                ).reshape(arr.shape)
            out[k] = arr
        return out
