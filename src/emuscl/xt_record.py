"""The x-t record: the node positions, the open vacuums and the cells' p and u sampled
every k steps during a run, so that the x-t diagram is drawn from a dense sampling rather
than from the frames (``docs/output.md``, "The x-t record").

:class:`XtRecorder` holds at most :attr:`XtRecorder.capacity` records (at most
:data:`MAX_RECORDS`, and at most :data:`MAX_NODE_RECORDS` nodes x records, so the group
stays below about 17 MB whatever the mesh). k is chosen from the expected step count so
that the run fills about half the capacity; a run that takes more steps than expected
thins its record (every other record is dropped and k doubled), so the records stay
evenly spaced in steps. The run's compiled loop takes the records
(:func:`emuscl.scheme.run.advance_many`, from :meth:`XtRecorder.kernel_record`) and
returns to Python only when they are full, to be thinned; the run's steps do not depend
on the record.
"""

from __future__ import annotations

import math

import numpy as np

#: The group of the run file that holds the record, and the name of its dimension.
RECORD_GROUP = "xt_record"
RECORD_DIM = "xt_record"

#: At most this many records.
MAX_RECORDS = 1200
#: At most this many node x record entries (float32): about 17 MB for the whole record.
MAX_NODE_RECORDS = 1_000_000
#: A mesh that leaves room for fewer records than this gets no record (the x-t diagram
#: then comes from the frames).
MIN_RECORDS = 16

#: Expected step counts are taken as at most this many (k stays a small integer).
MAX_EXPECTED_STEPS = 1e15

#: Variables of the record: name -> (dimension after ``xt_record``, dtype, units).
RECORD_VARIABLES = {
    "t": (None, np.float64, "s"),
    "step": (None, np.int64, "1"),
    "x_minus": ("node", np.float32, "m"),
    "x_plus": ("node", np.float32, "m"),
    "vacuum": ("node", np.int8, "1"),
    "p": ("cell", np.float32, "Pa"),
    "u": ("cell", np.float32, "m s-1"),
}


class XtRecorder:
    """The growing x-t record of one run (see the module docstring)."""

    def __init__(self, n_cells: int, expected_steps: float | None):
        self.n_cells = int(n_cells)
        n_nodes = self.n_cells + 1
        capacity = min(MAX_RECORDS, MAX_NODE_RECORDS // n_nodes)
        self.capacity = capacity if capacity >= MIN_RECORDS else 0
        expected = (min(float(expected_steps), MAX_EXPECTED_STEPS)
                    if expected_steps and math.isfinite(expected_steps) else 0)
        self.every = max(1, math.ceil(expected / max(self.capacity // 2, 1)))
        self._count = np.zeros(1, dtype=np.int64)  # the compiled loop counts the records it takes
        self._arrays = {}
        if self.capacity:
            for name, (dim, dtype, _) in RECORD_VARIABLES.items():
                shape = (self.capacity,) if dim is None else (
                    self.capacity, n_nodes if dim == "node" else self.n_cells)
                self._arrays[name] = np.zeros(shape, dtype=dtype)

    @property
    def enabled(self) -> bool:
        return self.capacity > 0

    @property
    def count(self) -> int:
        """Records taken."""
        return int(self._count[0])

    @count.setter
    def count(self, value: int) -> None:
        self._count[0] = value

    def kernel_record(self, steps: int) -> tuple | None:
        """The x-t record arguments of :func:`emuscl.scheme.run.advance_many` for a call
        that starts after ``steps`` steps (None when there is no record): it takes the
        records due on the way, as :meth:`add` would."""
        if not self.enabled:
            return None
        a = self._arrays
        return (self.every, steps, self._count, a["t"], a["step"], a["x_minus"], a["x_plus"],
                a["vacuum"], a["p"], a["u"])

    def due(self, steps: int) -> bool:
        """Whether the state after ``steps`` steps is to be recorded."""
        return (self.enabled and steps % self.every == 0
                and (self.count == 0 or self._arrays["step"][self.count - 1] != steps))

    def add(self, steps: int, t: float, cells: dict, nodes: dict, *, last: bool = False):
        """Record the state after ``steps`` steps (``cells``, ``nodes``: the frame arrays of
        :meth:`emuscl.simulation.Simulation.frame_arrays`); ``last``: the run's final
        state, recorded whatever k is."""
        if not self.enabled or (self.count and self._arrays["step"][self.count - 1] == steps):
            return
        if self.count == self.capacity:
            self._thin()
        if not last and steps % self.every != 0:
            return
        i = self.count
        a = self._arrays
        a["t"][i], a["step"][i] = t, steps
        for name in ("x_minus", "x_plus", "vacuum"):
            a[name][i] = nodes[name]
        for name in ("p", "u"):
            a[name][i] = cells[name]
        self.count += 1

    def _thin(self) -> None:
        """Keep the records on multiples of 2k (the first, at step 0, among them)."""
        self.every *= 2
        keep = np.flatnonzero(self._arrays["step"][: self.count] % self.every == 0)
        for arr in self._arrays.values():
            arr[: keep.size] = arr[keep]
        self.count = keep.size

    def content(self) -> tuple[dict, dict, dict]:
        """(data, units, dims) for :meth:`emuscl.output.RunWriter.write_group`."""
        data = {name: arr[: self.count] for name, arr in self._arrays.items()}
        data.update(every=int(self.every), records=int(self.count))
        units = {name: spec[2] for name, spec in RECORD_VARIABLES.items()}
        dims = {name: (RECORD_DIM,) if dim is None else (RECORD_DIM, dim)
                for name, (dim, _, _) in RECORD_VARIABLES.items()}
        return data, units, dims

    def restore(self, group: dict | None, steps: int) -> None:
        """Continue the record read back from a checkpointed file (``read_group``) at
        ``steps`` steps: the records on multiples of k up to there (a file written after
        the checkpoint may hold later ones)."""
        if not self.enabled or group is None or "step" not in group:
            return
        self.every = int(group.get("every", self.every))
        stored = np.asarray(group["step"])
        keep = np.flatnonzero((stored <= steps) & (stored % self.every == 0))[: self.capacity]
        for name, arr in self._arrays.items():
            if name in group:
                arr[: keep.size] = np.asarray(group[name])[keep]
        self.count = keep.size


#: Prefix of the record's variables when they sit in a Dataset (:func:`attach_record`).
ATTACHED_PREFIX = "xt_"


def attach_record(ds, group: dict | None):
    """``ds`` with the record's variables added as ``xt_t``, ``xt_x_minus``, ... on the
    ``xt_record`` dimension (and ``every`` as the attribute ``xt_record_every``): for a
    Dataset held in memory once its file is gone (``Simulation(problem).run()``)."""
    if group is None or "step" not in group:
        return ds
    variables = {}
    for name, (dim, _, units) in RECORD_VARIABLES.items():
        dims = (RECORD_DIM,) if dim is None else (RECORD_DIM, dim)
        variables[ATTACHED_PREFIX + name] = (dims, np.asarray(group[name]), {"units": units})
    ds = ds.assign(variables)
    ds.attrs["xt_record_every"] = int(group.get("every", 1))
    return ds
