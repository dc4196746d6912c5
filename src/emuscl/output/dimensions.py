"""h5netcdf objects of the run files emuscl creates and copies, sized and looked up once.

h5netcdf sizes an unlimited dimension as the longest variable attached to its scale: it
reads the scale's list of references and opens every attached dataset, each time a
variable on that dimension is created, which makes laying out a run file's schema
quadratic in its number of variables. In a file emuscl creates, every variable on an
unlimited dimension is created at the scale's length and grown together with it
(:class:`~emuscl.output.RunWriter` and the canonical copy resize the scale and its
variables in one go; a named group, :func:`emuscl.output.groups.create_group`, is
written whole), so the scale's own length is the same answer;
:func:`size_by_scale` makes a group's dimensions answer so.

h5netcdf also opens a variable's or a dimension's HDF5 dataset again at every use (its
attributes, its scales, its shape): several times per variable while a schema is laid
out or copied. The dimensions :func:`size_by_scale` sets, the variables then created in
the group, and the variables and dimensions of a file being copied
(:func:`look_up_once`) open their dataset once, while the file is open. A dimension's
scale that h5netcdf replaces (by the coordinate variable of the same name) is opened
again after h5netcdf has detached it.

The file's bytes do not change: only what h5netcdf reads to find the sizes and how often
it opens the same datasets do (``tests/test_output_dimensions.py``).
"""

from __future__ import annotations

from h5netcdf.core import Variable
from h5netcdf.dimensions import Dimension

#: Where an object keeps the HDF5 dataset it opened once.
_DATASET = "_emuscl_h5ds"


def _dataset_once(obj, lookup):
    """``obj``'s HDF5 dataset, opened by ``lookup`` (h5netcdf's own property) once."""
    dataset = obj.__dict__.get(_DATASET)
    if dataset is None:
        dataset = obj.__dict__[_DATASET] = lookup.fget(obj)
    return dataset


class _LookedUpOnceDimension(Dimension):
    """A dimension that opens its scale once."""

    @property
    def _h5ds(self):
        if self._phony:
            return None
        return _dataset_once(self, Dimension._h5ds)

    def _detach_scale(self):
        # h5netcdf deletes the scale next, to put a coordinate variable in its place
        Dimension._detach_scale(self)
        self.__dict__.pop(_DATASET, None)


class _ScaleSizedDimension(_LookedUpOnceDimension):
    """A dimension whose size is its scale's length (unlimited) or the size it was
    created with (fixed), and whose unlimitedness and netCDF id (fixed when it was
    created) are read from the file once."""

    def isunlimited(self):
        unlimited = self.__dict__.get("_emuscl_unlimited")
        if unlimited is None:
            unlimited = self.__dict__["_emuscl_unlimited"] = Dimension.isunlimited(self)
        return unlimited

    @property
    def _dimid(self):
        # the scale's _Netcdf4Dimid, written once when the scale is made (and with the same
        # value when a coordinate variable takes the scale's place)
        dimid = self.__dict__.get("_emuscl_dimid")
        if dimid is None:
            dimid = self.__dict__["_emuscl_dimid"] = Dimension._dimid.fget(self)
        return dimid

    @property
    def size(self):
        return len(self) if self.isunlimited() else self._size


class _LookedUpOnceVariable(Variable):
    """A variable that opens its dataset once."""

    @property
    def _h5ds(self):
        return _dataset_once(self, Variable._h5ds)


def size_by_scale(group) -> None:
    """Size the dimensions ``group`` (an h5netcdf group being created by emuscl) has now
    by their scales' lengths (the module's docstring says when that is right), and have
    them and the variables created in ``group`` from now on open their dataset once."""
    for dim in group.dimensions.values():
        if type(dim) in (Dimension, _LookedUpOnceDimension):
            dim.__class__ = _ScaleSizedDimension
    if group._variable_cls is Variable:
        group._variable_cls = _LookedUpOnceVariable


def look_up_once(group) -> None:
    """Have the dimensions and variables ``group`` (an h5netcdf group of a file open for
    reading) has now open their dataset once."""
    for dim in group.dimensions.values():
        if type(dim) is Dimension:
            dim.__class__ = _LookedUpOnceDimension
    for var in group.variables.values():
        if type(var) is Variable:
            var.__class__ = _LookedUpOnceVariable
