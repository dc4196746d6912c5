"""The run file's schema: dimensions, variable names, dtypes, units, flags and chunking.

The layout is described in ``docs/output.md``. This module also holds the checks every
writer call shares (names, array shapes and dtypes, key sets) and the conversion of
Python values into attributes that h5netcdf stores and xarray returns unchanged.
"""

from __future__ import annotations

import json
import re
from collections.abc import Mapping, Sequence

import h5py
import numpy as np

from ..materials import MATERIAL_SEPARATOR, PHASE_NAMES

SCHEMA_VERSION = 2
#: Version 1 kept the histories on a ``step`` dimension without a coordinate;
#: :func:`~emuscl.output.reader.open_run` still reads such files.
STEP_DIM_V1 = "step"
CONVENTIONS = "CF-1.8"

# Rows per HDF5 chunk along the unlimited dimensions (frames are one per chunk).
STEP_CHUNK = 1024
EVENT_CHUNK = 1024
TIME_CHUNK = 1024  # of the 1-D ``time`` coordinate

# Global attribute: the run's symmetry, "planar", "cylindrical" or "spherical" (deck
# run.geometry; files without it are planar). Off planar x is the radius and the mass
# coordinate r = m/rho_ref is in m^(n+1), m the mass per unit area (n = 0), per radian
# and metre (n = 1) or per steradian (n = 2); so are ``mass`` and ``momentum``.
GEOMETRY_ATTR = "geometry"
PLANAR = "planar"


def run_geometry(attrs) -> str:
    """The geometry of a run from its global attributes (a Dataset's ``attrs``)."""
    value = attrs.get(GEOMETRY_ATTR, PLANAR)
    return str(value) if value else PLANAR


# Group attribute: 0 while a group is being written, 1 after (a torn group is detectable).
COMPLETE_ATTR = "_emuscl_complete"

# The first eight bytes of every HDF5 file.
HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"

# ``time``, ``t_step`` and ``event`` are unlimited; ``node`` has one more entry than ``cell``.
# ``t_step`` is the coordinate of its dimension: the histories are on a time axis.
STEP_DIM = "t_step"
DIMS = ("time", "cell", "node", STEP_DIM, "event")
CELL_STATIC = ("r", "dr", "layer", "phase")
CELL_VARS = ("x", "rho", "u", "p", "e", "tau")
#: Per-frame cell variables of cylindrical run files only: the hoop-axial shear
#: (P_zz - P_tt)/2 of a solid in plane strain (0 for fluids; identically 0 in spherical
#: symmetry and absent from planar physics, so those files do not hold it).
CYLINDRICAL_CELL_VARS = ("tau_tz",)


def cell_vars_for(geometry: str) -> tuple[str, ...]:
    """The per-frame cell variables of a run file of ``geometry``."""
    return CELL_VARS + (CYLINDRICAL_CELL_VARS if geometry == "cylindrical" else ())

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
ROOT_VARS = ("time",) + CELL_STATIC + CELL_VARS + NODE_VARS + STEP_VARS + EVENT_VARS
# Every fixed root member of a run file (probe variables come on top: ``probe_*``).
ROOT_NAMES = frozenset(DIMS + ROOT_VARS + CYLINDRICAL_CELL_VARS)
PROBE_PREFIX = "probe_"

F8 = np.dtype("float64")
I1 = np.dtype("int8")
I4 = np.dtype("int32")

# name -> (dtype, units, long_name)
META: dict[str, tuple[np.dtype, str, str]] = {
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
    "tau_tz": (F8, "Pa", "hoop-axial shear (P_zz - P_tt)/2 (cylindrical solids)"),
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
# (name, geometry) -> (units, long_name) off planar, where the mass coordinate is the mass
# per radian and metre of length (cylindrical, kg m-1 rad-1) or per steradian (spherical,
# kg sr-1): r = m / rho_ref is then in m2 rad-1 or m3 sr-1. ``momentum`` is the sum of
# u dm, the radial momentum of the cells; off planar the hoop force changes it, so it is
# not conserved (docs/output.md).
GEOMETRY_META: dict[tuple[str, str], tuple[str, str]] = {
    ("r", "cylindrical"): ("m2 rad-1", "mass coordinate of the cell centre (mass per radian "
                           "and metre over ref_density)"),
    ("r", "spherical"): ("m3 sr-1", "mass coordinate of the cell centre (mass per steradian "
                         "over ref_density)"),
    ("dr", "cylindrical"): ("m2 rad-1", "mass width of the cell"),
    ("dr", "spherical"): ("m3 sr-1", "mass width of the cell"),
    ("mass", "cylindrical"): ("kg m-1 rad-1", "total mass per radian and metre of length"),
    ("mass", "spherical"): ("kg sr-1", "total mass per steradian"),
    ("momentum", "cylindrical"): ("kg s-1 rad-1", "sum of u dm per radian and metre of "
                                  "length (radial momentum: not conserved, the hoop force "
                                  "acts on it)"),
    ("momentum", "spherical"): ("kg m s-1 sr-1", "sum of u dm per steradian (radial "
                                "momentum: not conserved, the hoop force acts on it)"),
}

# name -> CF attributes of a time coordinate (on top of units and long_name)
TIME_AXIS_ATTRS: dict[str, dict[str, str]] = {
    "t_step": {"standard_name": "time", "axis": "T"},
}
# name -> (flag_values, flag_meanings) of the CF flag variables
FLAGS: dict[str, tuple[list[int], str]] = {
    "vacuum": ([0, 1], "closed open"),
    "cracked": ([0, 1], "intact cracked"),
    "event_kind": ([0, 1], "close open"),
    "event_cause": ([0, 1], "local_riemann_problem_or_cavitation tuler_butcher_fracture"),
}
# probe quantity -> (units, long_name)
PROBE_META = {
    "u": ("m s-1", "velocity"),
    "p": ("Pa", "pressure"),
    "x": ("m", "position"),
}
PROBE_QUANTITIES = "upx"

# Names of probes, groups and group entries.
_NAME_RE = re.compile(r"^[A-Za-z_][A-Za-z0-9_.+-]*$")
# ``layer_materials`` is one string joined with MATERIAL_SEPARATOR (of emuscl.materials):
# a string array attribute does not round-trip.


def probe_variables(name: str) -> tuple[str, str, str]:
    """The step variables of probe ``name``: ``probe_NAME_u``, ``_p``, ``_x``."""
    return tuple(f"{PROBE_PREFIX}{name}_{q}" for q in PROBE_QUANTITIES)


def layer_materials(ds_or_attr) -> list[str]:
    """The material names of the layers from a run dataset (or the raw attribute)."""
    attr = ds_or_attr
    if hasattr(ds_or_attr, "variables"):
        attr = ds_or_attr["layer"].attrs.get("layer_materials", "")
    if not isinstance(attr, str):  # tolerate a string array written by someone else
        return [str(a) for a in np.atleast_1d(attr)]
    return attr.split(MATERIAL_SEPARATOR) if attr else []


def unlimited_members(h5) -> dict[str, list[str]]:
    """Names of the root datasets of an open file along each unlimited dimension."""
    probes = [k for k in h5 if k.startswith(PROBE_PREFIX)]
    members = {
        "time": ["time", *CELL_VARS, *CYLINDRICAL_CELL_VARS, *NODE_VARS],
        STEP_DIM: [*STEP_VARS, *probes],
        "event": list(EVENT_VARS),
    }
    return {dim: [k for k in names if k in h5] for dim, names in members.items()}


def set_var_attrs(var, name: str, geometry: str = "planar") -> None:
    """``units``, ``long_name`` (those of ``geometry`` where they differ,
    :data:`GEOMETRY_META`) and, for flags, ``flag_values``/``flag_meanings``."""
    dtype, units, long_name = META[name]
    units, long_name = GEOMETRY_META.get((name, geometry), (units, long_name))
    attrs = var.attrs  # each ``var.attrs`` opens the dataset again
    attrs["units"] = units
    attrs["long_name"] = long_name
    for key, value in TIME_AXIS_ATTRS.get(name, {}).items():
        attrs[key] = value
    if name in FLAGS:
        values, meanings = FLAGS[name]
        attrs["flag_values"] = np.array(values, dtype=dtype)
        attrs["flag_meanings"] = meanings


def set_phase_flags(var) -> None:
    """The phase codes of :mod:`emuscl.materials` as CF flags of the ``phase`` variable."""
    codes = sorted(PHASE_NAMES)
    attrs = var.attrs
    attrs["flag_values"] = np.array(codes, dtype=I1)
    attrs["flag_meanings"] = " ".join(PHASE_NAMES[c] for c in codes)


# --------------------------------------------------------------------------- attributes


def attr_value(key: str, value):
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


def attr_type(value, stored: bool = False) -> str:
    """Type code of a converted scalar attribute value (or of a stored attribute dtype)."""
    dtype = value if stored else (None if isinstance(value, str) else np.asarray(value).dtype)
    if dtype is None or h5py.check_string_dtype(dtype) is not None:
        return "str"
    return np.dtype(dtype).str


def python_value(value):
    """Attribute value as read back -> plain Python where that is exact."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, bytes):
        return value.decode()
    return value


def is_complete(attrs) -> bool:
    """A group is complete unless its ``_emuscl_complete`` attribute says 0."""
    flag = np.asarray(attrs.get(COMPLETE_ATTR, 1)).reshape(-1)
    return flag.size == 0 or int(flag[0]) == 1


# --------------------------------------------------------------------------- checks


def check_name(what: str, name) -> str:
    """``name`` if it is a valid probe, group or entry name; else ``ValueError``."""
    if not isinstance(name, str) or not _NAME_RE.match(name):
        raise ValueError(
            f"{what} {name!r}: must start with a letter or '_' and contain only letters, "
            "digits and _ . + -"
        )
    return name


def as_array(what: str, value, dtype: np.dtype, length: int) -> np.ndarray:
    """``value`` as a contiguous 1-D array of ``dtype`` and ``length``; checks range."""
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


def check_keys(what: str, given: Mapping, expected: Sequence[str]) -> None:
    """``ValueError`` naming the missing and unknown keys of ``given``."""
    missing = [k for k in expected if k not in given]
    extra = [k for k in given if k not in expected]
    if missing or extra:
        parts = []
        if missing:
            parts.append(f"missing {', '.join(missing)}")
        if extra:
            parts.append(f"unknown {', '.join(map(str, extra))}")
        raise ValueError(f"{what}: {'; '.join(parts)}")
