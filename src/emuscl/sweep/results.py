"""The sweep result ``DIR/sweep.nc`` (h5netcdf).

Grid mode has one dimension per parameter, named by it, with the values as its
coordinate; zip mode has a ``case`` dimension with the parameters as variables. A float
variable per metric (NaN where the case is not ``"ok"``), ``status`` (``"ok"``,
``"failed"``, ``"skipped"``), ``error`` (text), ``case_index`` (grid mode), and the
attributes ``sweep`` (the sweep file text), ``deck`` (the base deck text), ``mode``,
``metrics`` and ``parameters`` (JSON). ``--keep-runs DIR`` also keeps each case's full run
file as ``DIR/case_NNNN.nc`` (a failed case keeps the frames written before it failed).
"""

from __future__ import annotations

import json
import os
import re
from pathlib import Path

import numpy as np

from ..errors import package_version
from .spec import Sweep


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
        "emuscl_version": package_version(),
    }
    return xr.Dataset(data, coords=coords, attrs=attrs)


def parameter_units(path: str) -> str:
    """The unit of the deck field at ``path`` (from the deck models' metadata), or ``""``."""
    import typing

    from pydantic import BaseModel

    from ..deck import DeckModel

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
