"""Run output: one NetCDF-4 file per run, written through h5netcdf, read through xarray.

The file format, how the file stays valid at every moment, how a torn file is repaired
and the canonical rewrite are described in ``docs/output.md``.

* :mod:`.schema` -- dimensions, variables, units, attributes, chunking, name checks;
* :mod:`.writer` -- :class:`RunWriter`: frames, steps, events, truncation, closing;
* :mod:`.groups` -- named groups (``checkpoint``, ``failure``): writing, :func:`read_group`;
* :mod:`.reader` -- :func:`open_run` of a live or torn file, and its errors;
* :mod:`.repair` -- :func:`repair_run` and the canonical rewrite.
* :mod:`.dimensions` -- the dimensions of a file being created, sized by their scales.
"""

from __future__ import annotations

import importlib

#: name -> the submodule that defines it; imported on first use (the writer needs h5netcdf,
#: the reader xarray, and a command that only estimates the file's size needs neither)
_HOMES = {"RunWriter": "writer", "open_run": "reader", "read_group": "groups",
          "repair_run": "repair", "layer_materials": "schema", "probe_variables": "schema",
          "CELL_VARS": "schema", "NODE_VARS": "schema", "STEP_VARS": "schema",
          "EVENT_VARS": "schema"}

__all__ = list(_HOMES)


def __getattr__(name):
    if name not in _HOMES:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(f".{_HOMES[name]}", __name__), name)
