"""What a deck off planar geometry may hold (``[run] geometry``): the checks of
docs/theory.md, "Cylindrical and spherical symmetry", each a one-line InputError naming
the deck and the field."""

from __future__ import annotations

from ..problem import BoundaryKind, CJTaylorWave, Coordinate, TableProfile
from .messages import fail, fmt


def check_geometry(geometry: str, layers, extents, gaps, left, used, gravity: float,
                   src: str) -> None:
    """Refuse what the cylindrical and spherical scheme does not support: a domain
    starting below x = 0, a centre (a first layer starting at x = 0) without a left
    wall, gravity, gaps between layers at t = 0, the planar CJ Taylor wave and tables
    given in r (a table in x, the radius, is allowed:
    :func:`emuscl.profiles.radial_table_profile`). Solids are
    admitted: their deviator has radial and hoop components off planar (docs/theory.md,
    "Solids in cylindrical and spherical symmetry")."""
    if geometry == "planar":
        return
    if gravity != 0.0:
        raise fail(src, "run.gravity", f"gravity is planar only (run.geometry = "
                   f"\"{geometry}\")")
    for i, layer in enumerate(layers):
        if isinstance(layer.profile, CJTaylorWave):
            raise fail(src, f"layers[{i}].profile", f"cj_taylor_wave is the planar Taylor "
                       f"wave (initiated at a free face); the {geometry} one, initiated at "
                       "the centre, has no closed form (give it as a table in x)")
        if isinstance(layer.profile, TableProfile) and (layer.profile.coord != Coordinate.X
                                                        or layer.x is None):
            raise fail(src, f"layers[{i}].profile", f"a table in {geometry} geometry is "
                       "given in x (the radius) over a layer given in x")
        if gaps[i] > 0.0:
            raise fail(src, f"layers[{i}].x", f"a gap before a layer is planar only "
                       f"(run.geometry = \"{geometry}\")")
    first = layers[0]
    x0 = first.x[0] if first.x is not None else 0.0
    where = "layers[0].x" if first.x is not None else "layers[0].r"
    if first.r is not None and first.r[0] != 0.0:
        raise fail(src, where, f"in {geometry} geometry a first layer given in r starts at "
                   f"the centre, r = 0 (got {fmt(first.r[0])}); give it in x")
    if x0 < 0.0:
        raise fail(src, where, f"x is the radius in {geometry} geometry: the domain starts "
                   f"at x >= 0 (got {fmt(x0)} m)")
    if x0 == 0.0 and left.kind != BoundaryKind.WALL:
        raise fail(src, "boundary.left.type", f"the domain starts at the centre x = 0 "
                   f"({geometry} geometry): the left boundary must be \"wall\" (got "
                   f"\"{left.kind}\")")
