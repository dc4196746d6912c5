"""Dimensions of a netCDF group being created, sized without h5netcdf's lookups.

h5netcdf sizes an unlimited dimension as the longest variable attached to its scale: it
reads the scale's list of references and opens every attached dataset, each time a
variable on that dimension is created, which makes laying out a run file's schema
quadratic in its number of variables. In a file emuscl creates, every variable on an
unlimited dimension is created at the scale's length and grown together with it
(:class:`~emuscl.output.RunWriter` and the canonical copy resize the scale and its
variables in one go; a named group, :func:`emuscl.output.groups.create_group`, is
written whole), so the scale's own length is the same answer;
:func:`size_by_scale` makes a group's dimensions answer so. The file's bytes do not
change: only what h5netcdf reads to find the sizes does.
"""

from __future__ import annotations

from h5netcdf.dimensions import Dimension


class _ScaleSizedDimension(Dimension):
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


def size_by_scale(group) -> None:
    """Size the dimensions ``group`` (an h5netcdf group being created by emuscl) has now
    by their scales' lengths (the module's docstring says when that is right)."""
    for dim in group.dimensions.values():
        if type(dim) is Dimension:
            dim.__class__ = _ScaleSizedDimension
