"""Run output: one NetCDF-4 file per run, written through h5netcdf, read through xarray.

The file format, how the file stays valid at every moment, how a torn file is repaired
and the canonical rewrite are described in ``docs/output.md``.

* :mod:`.schema` -- dimensions, variables, units, attributes, chunking, name checks;
* :mod:`.writer` -- :class:`RunWriter`: frames, steps, events, truncation, closing;
* :mod:`.groups` -- named groups (``checkpoint``, ``failure``): writing, :func:`read_group`;
* :mod:`.reader` -- :func:`open_run` of a live or torn file, and its errors;
* :mod:`.repair` -- :func:`repair_run` and the canonical rewrite.
"""

from .groups import read_group
from .reader import open_run
from .repair import repair_run
from .schema import (
    CELL_VARS,
    EVENT_VARS,
    NODE_VARS,
    STEP_VARS,
    layer_materials,
    probe_variables,
)
from .writer import RunWriter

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
