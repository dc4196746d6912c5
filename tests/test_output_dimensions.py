"""The dimensions of a file being created are sized by their scales
(:mod:`emuscl.output.dimensions`): the run file's bytes stay those that h5netcdf's own
sizing gives, for the writer's schema and for the canonical copy."""

import hashlib

import numpy as np
import pytest

import emuscl.output.repair as repair
import emuscl.output.writer as writer
from emuscl.output import dimensions
from emuscl.output import RunWriter

N = 5
PROBES = ["front", "back"]


def _static():
    return {"r": np.linspace(0.1, 0.9, N), "dr": np.full(N, 0.2),
            "layer": np.array([0, 0, 0, 1, 1], np.int32),
            "phase": np.array([1, 1, 1, 3, 3], np.int8)}


def _write(path) -> str:
    """A run file with frames, steps, events, a group and a canonical close; its sha256."""
    w = RunWriter(path, n_cells=N, cell_static=_static(), probe_names=PROBES,
                  layer_materials=["steel", "air"],
                  attrs={"title": "dims", "emuscl_version": "0", "order": 2, "cfl": 0.5})
    rng = np.random.default_rng(7)
    for i in range(3):
        cells = {k: rng.random(N) for k in w.cell_vars}
        nodes = {"x_minus": rng.random(N + 1), "x_plus": rng.random(N + 1),
                 "vacuum": np.zeros(N + 1, np.int8), "cracked": np.zeros(N + 1, np.int8),
                 "damage": rng.random(N + 1)}
        w.write_frame(i * 1e-6, cells, nodes)
    rows = np.arange(1.0, 8.0)
    w.write_steps({name: rows * 1e-7 if name == "t_step" else rows + j
                   for j, name in enumerate(w.step_vars)})
    w.write_events(np.array([2e-7]), np.array([3]), np.array([1], np.int8),
                   np.array([0], np.int8))
    w.write_group("extra", {"a": rng.random(N), "b": rng.random(N + 1), "k": 3})
    w.close()
    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_dimensions_sized_by_scale_leave_the_bytes_unchanged(tmp_path, monkeypatch):
    used = []
    real = dimensions.size_by_scale

    def counting(group):
        real(group)
        used.append(all(isinstance(d, dimensions._ScaleSizedDimension)
                        for d in group.dimensions.values()))

    monkeypatch.setattr(writer, "size_by_scale", counting)
    monkeypatch.setattr(repair, "size_by_scale", counting)
    fast = _write(tmp_path / "fast.nc")
    assert used == [True] * 3  # the writer's schema; the copy of the root and of the group

    monkeypatch.setattr(writer, "size_by_scale", lambda group: None)
    monkeypatch.setattr(repair, "size_by_scale", lambda group: None)
    monkeypatch.setattr(repair, "look_up_once", lambda group: None)
    assert _write(tmp_path / "h5netcdf.nc") == fast


def test_a_scale_replaced_by_its_coordinate_variable_is_looked_up_again(tmp_path):
    import h5netcdf

    with h5netcdf.File(tmp_path / "d.nc", "w") as nc:
        nc.dimensions = {"t": None, "n": 3}
        dimensions.size_by_scale(nc)
        dim = nc.dimensions["t"]
        scale = dim._h5ds
        assert dim._h5ds is scale  # opened once
        nc.create_variable("t", ("t",), "f8")
        nc.create_variable("v", ("t", "n"), "f8")
        assert isinstance(nc.variables["v"], dimensions._LookedUpOnceVariable)
        assert dim._h5ds == nc._h5file["t"] != scale
        assert int(dim._h5ds.attrs["_Netcdf4Dimid"]) == int(dim._dimid)


def test_a_copied_files_objects_are_looked_up_once(tmp_path):
    import h5netcdf

    _write(tmp_path / "run.nc")
    with h5netcdf.File(tmp_path / "run.nc", "r") as nc:
        dimensions.look_up_once(nc)
        var = nc.variables["rho"]
        assert var._h5ds is var._h5ds
        assert var.dimensions == ("time", "cell")
        assert nc.dimensions["time"].size == var.shape[0] == 3


@pytest.mark.parametrize("unlimited", [True, False])
def test_a_scale_sized_dimension_answers_as_h5netcdf(tmp_path, unlimited):
    import h5netcdf

    with h5netcdf.File(tmp_path / "d.nc", "w") as nc:
        nc.dimensions = {"d": None if unlimited else 4}
        plain = nc.dimensions["d"]
        expect = (plain.size, plain.isunlimited())
        dimensions.size_by_scale(nc)
        dim = nc.dimensions["d"]
        assert isinstance(dim, dimensions._ScaleSizedDimension)
        assert (dim.size, dim.isunlimited()) == expect
        nc.create_variable("v", ("d",), "f8")
        assert dim.size == nc.variables["v"].shape[0]
