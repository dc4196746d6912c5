"""Named groups of a run file (``checkpoint``, ``failure``, ...): writing and reading.

A group holds arrays as variables on its own dimensions (``cell`` / ``node`` for arrays of
those lengths, ``dim_N`` otherwise) and scalars and strings as attributes. It carries
``_emuscl_complete`` (0 while being written, 1 after), so a group torn by a kill is
reported as missing, never returned half old, half new (``docs/output.md``, "Groups").
:meth:`~emuscl.output.RunWriter.write_group` validates with :func:`group_content` and
writes with :func:`write_in_place` or :func:`create_group`.
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import h5netcdf
import h5py
import numpy as np

from .dimensions import size_by_scale
from .reader import check_exists, open_error, open_for_reading
from .schema import COMPLETE_ATTR, attr_type, attr_value, check_name, is_complete, python_value

# ``(variables, attributes)``: what must match for a group to be overwritten in place.
Layout = tuple[tuple, tuple]


@dataclass(frozen=True)
class GroupContent:
    """A group's validated entries, ready to write."""

    arrays: dict[str, np.ndarray]
    scalars: dict[str, object]
    dims: dict[str, int]  # dimension name -> size
    var_dims: dict[str, tuple[str, ...]]  # variable -> its dimension names
    units: dict[str, str]

    def layout(self) -> Layout:
        """Names, shapes, dtypes, dimensions and units of the variables; attribute types."""
        variables = tuple(
            (
                k,
                arr.shape,
                "str" if arr.dtype.kind == "U" else arr.dtype.str,
                self.var_dims[k],
                self.units.get(k),
            )
            for k, arr in self.arrays.items()
        )
        return variables, tuple((k, attr_type(v)) for k, v in self.scalars.items())


def _dimension(size: int, n_cells: int) -> str:
    if size == n_cells:
        return "cell"
    if size == n_cells + 1:
        return "node"
    return f"dim_{size}"


def group_content(
    name: str, data: Mapping, units: Mapping[str, str] | None, n_cells: int,
    dims: Mapping[str, tuple[str, ...]] | None = None,
) -> GroupContent:
    """Check and convert the entries of group ``name`` (see ``RunWriter.write_group``);
    ``dims`` optionally names the dimensions of some variables (one name per axis)."""
    given_dims = dict(dims or {})
    units = dict(units or {})
    arrays: dict[str, np.ndarray] = {}
    scalars: dict[str, object] = {}
    for key, value in data.items():
        check_name(f"group {name!r} entry", key)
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
            scalars[key] = attr_value(key, value)
    unknown_units = [k for k in units if k not in arrays]
    if unknown_units:
        raise ValueError(f"units given for unknown group variables: {unknown_units}")
    dims: dict[str, int] = {}
    var_dims: dict[str, tuple[str, ...]] = {}
    unknown_dims = [k for k in given_dims if k not in arrays]
    if unknown_dims:
        raise ValueError(f"dims given for unknown group variables: {unknown_dims}")
    for key, arr in arrays.items():
        dd: list[str] = []
        if key in given_dims:
            dd = [str(d) for d in given_dims[key]]
            if len(dd) != arr.ndim or len(set(dd)) != len(dd):
                raise ValueError(f"group {name!r} entry {key!r}: dims {tuple(dd)} do not "
                                 f"fit its shape {arr.shape}")
        else:
            for s in arr.shape:  # a dimension name may appear only once per variable
                d = _dimension(s, n_cells)
                dd.append(d if d not in dd else f"dim_{s}")
        var_dims[key] = tuple(dd)
        for d, s in zip(dd, arr.shape, strict=True):
            if dims.setdefault(d, s) != s:
                raise ValueError(f"group {name!r}: dimension {d!r} has two sizes "
                                 f"({dims[d]} and {s})")
    clash = sorted(set(dims) & set(arrays))
    if clash:
        raise ValueError(f"group {name!r}: entry names {clash} clash with dimension names")
    return GroupContent(arrays, scalars, dims, var_dims, units)


def file_layout(group) -> Layout:
    """:meth:`GroupContent.layout` of a group in an open h5netcdf file."""
    variables = tuple(
        (
            k,
            var.shape,
            "str" if var.dtype is str else np.dtype(var.dtype).str,
            tuple(var.dimensions),
            var.attrs.get("units"),
        )
        for k, var in group.variables.items()
    )
    h5attrs = group._h5group.attrs
    attrs = tuple(
        (k, attr_type(h5attrs.get_id(k).dtype, stored=True))
        for k in group.attrs
        if k != COMPLETE_ATTR
    )
    return variables, attrs


def _stored(arr: np.ndarray) -> np.ndarray:
    """Unicode arrays go to HDF5 as object arrays of str (variable-length strings)."""
    return arr.astype(object) if arr.dtype.kind == "U" else arr


def write_in_place(group, h5group, content: GroupContent, flush: Callable[[], None]) -> None:
    """Overwrite an existing group of the same :func:`file_layout` as ``content``.

    Three flushes: "incomplete" is on disk before any data changes, and "complete" only
    after all of it (a kill in between is detectable). ``modify`` keeps attribute order
    (assignment would move the key last).
    """
    h5group.attrs.modify(COMPLETE_ATTR, np.int8(0))
    flush()
    for key, arr in content.arrays.items():
        group.variables[key][...] = _stored(arr)
    for key, value in content.scalars.items():
        h5group.attrs.modify(key, value)
    flush()
    h5group.attrs.modify(COMPLETE_ATTR, np.int8(1))
    flush()


def create_group(nc, name: str, content: GroupContent, flush: Callable[[], None]) -> None:
    """Create group ``name`` in the open h5netcdf file ``nc``, marked complete at the end."""
    g = nc.create_group(name)
    g.attrs[COMPLETE_ATTR] = np.int8(0)
    g.dimensions = content.dims
    size_by_scale(g)
    for key, value in content.scalars.items():
        g.attrs[key] = value
    h5group = nc._h5file[name]
    for key, arr in content.arrays.items():
        dtype = h5py.string_dtype() if arr.dtype.kind == "U" else arr.dtype
        var = g.create_variable(key, content.var_dims[key], dtype)
        if key in content.units:
            var.attrs["units"] = str(content.units[key])
        h5group[key][...] = _stored(arr)  # what the variable's own write does, one lookup
    nc.flush()
    flush()
    h5group.attrs.modify(COMPLETE_ATTR, np.int8(1))
    flush()


def read_group(path, name: str) -> dict | None:
    """The contents of group ``name`` as written by :meth:`RunWriter.write_group`.

    Variables come back as numpy arrays (string arrays as ``str`` arrays), attributes as
    Python scalars / strings (bools as 0/1 ints). ``None`` if the group does not exist
    or is incomplete (with a ``RuntimeWarning``).
    """
    path = os.fspath(path)
    check_exists(path)
    try:
        f = open_for_reading(h5netcdf.File, path)
    except Exception as exc:
        raise open_error(path, exc) from exc
    with f:
        if name not in f.groups:
            return None
        g = f.groups[name]
        if not is_complete(g.attrs):
            warnings.warn(
                f"{path}: group {name!r} is incomplete (its writer was killed while writing "
                "it); ignoring it",
                RuntimeWarning,
                stacklevel=2,
            )
            return None
        out: dict = {}
        for k, v in g.attrs.items():
            if k != COMPLETE_ATTR:
                out[k] = python_value(v)
        for k, var in g.variables.items():
            arr = np.asarray(var[...])
            if arr.dtype.kind in "OS":
                arr = np.array(
                    [a.decode() if isinstance(a, bytes) else str(a) for a in arr.ravel()], dtype=str
                ).reshape(arr.shape)
            out[k] = arr
        return out
