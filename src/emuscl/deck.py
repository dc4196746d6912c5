"""The TOML deck: validated models (pydantic v2) and the resolved :class:`Problem`.

Reading a deck has two stages:

1. **Shape** -- :class:`DeckModel` and the models below it declare every key with its
   description, unit, default and range (``extra="forbid"``: unknown keys are errors, with
   a "did you mean" suggestion). Pydantic's errors become one line
   ``FILE: dotted.path[idx].field: message``.
2. **Meaning** -- :func:`parse_deck` resolves materials (built-ins, ``base =`` overrides,
   explicit ``model =`` tables), checks that layers touch, resolves each layer's state by
   phase (water density from the Tait curve, solid shear within the yield surface), reads
   the CSV tables a deck names, and returns a frozen :class:`Problem`.

State by phase (DESIGN.md): solid ``rho, u, p`` (shear ``tau = 3/4 (p - w(V))``, (2.3a),
must satisfy ``|tau| <= Y/2`` (2.3c); up to 0.1 % of ``Y/2`` beyond, the state is put on
the yield line keeping ``p`` with a warning); water ``u, p`` (rho from the Tait curve
(2.7)) or ``rho, u``; gas ``rho, u, p``.

Coordinates. A layer gives its extent either in ``x`` (m, at t = 0) or in the mass
coordinate ``r = (1/rho_ref) int rho dx`` (m). Both coordinates are absolute: at the left
end of the first layer, ``x`` is that layer's ``x0`` (or 0 when it is given in ``r``) and
``r`` is its ``r0`` (or 0 when it is given in ``x``). :func:`layer_x_extents` applies this
convention. Consecutive layers must touch; a layer whose thickness in the other
coordinate is unknown at deck time (a profile) is checked in its own coordinate only.

The deck reference (:func:`deck_reference_markdown`) and the JSON Schema
(:func:`deck_json_schema`) are generated from the models, so they cannot drift.
"""

from __future__ import annotations

import difflib
import math
import re
import tomllib
import types
import typing
import warnings
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Annotated, Any, Literal, Optional, Union

import annotated_types
import numpy as np
from pydantic import (
    BaseModel,
    ConfigDict,
    Discriminator,
    Field,
    Tag,
    ValidationError,
)
from pydantic_core import PydanticUndefined

from . import materials as mats
from .errors import InputError, InputWarning

__all__ = [
    "BoundarySpec",
    "DeckModel",
    "LayerSpec",
    "ProbeSpec",
    "Problem",
    "deck_json_schema",
    "deck_reference_markdown",
    "is_riemann_deck",
    "layer_x_extents",
    "load_deck",
    "parse_deck",
    "riemann_layers",
]

#: Relative margin beyond |tau| = Y/2 within which a solid state is snapped to yield.
YIELD_MARGIN = 1.0e-3

BOUNDARY_TYPES = ("vacuum", "wall", "transmissive", "velocity", "pressure")


# --------------------------------------------------------------------------------------
# Stage 1: the shape of the deck
# --------------------------------------------------------------------------------------


def _f(default: Any = ..., *, description: str, unit: str = "", **kw) -> Any:
    """A pydantic Field with a description and a ``unit`` in its JSON schema."""
    extra = {"unit": unit} if unit else None
    if "default_factory" in kw:
        return Field(description=description, json_schema_extra=extra, **kw)
    return Field(default, description=description, json_schema_extra=extra, **kw)


class _Model(BaseModel):
    # strict: no silent string-to-number coercion; TOML integers are accepted for floats.
    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)


class RunModel(_Model):
    """Time integration."""

    t_end: float = _f(description="end time of the run", unit="s", gt=0, allow_inf_nan=False)
    cfl: float = _f(
        1.0,
        description="Courant number of the time step restrictions (5.10)-(5.12)",
        gt=0,
        le=1,
        allow_inf_nan=False,
    )
    order: Literal[1, 2] = _f(
        2, description="2 = E-MUSCL (second order), 1 = first-order Godunov (all slopes zero)"
    )
    frames: list[float] = _f(
        default_factory=list,
        description="extra output times in (0, t_end); t = 0 and t_end are always written",
        unit="s",
    )
    ref_density: float = _f(
        1.0,
        description="rho_ref of the mass coordinate r = (1/rho_ref) int rho dx",
        unit="kg/m^3",
        gt=0,
        allow_inf_nan=False,
    )
    vacuum_epsilon: float = _f(
        1e-9,
        description="vacuums narrower than this are ignored (Section 5)",
        unit="m",
        gt=0,
        allow_inf_nan=False,
    )


class BoundarySideModel(_Model):
    """One end of the domain."""

    type: Literal["vacuum", "wall", "transmissive", "velocity", "pressure"] = _f(
        "transmissive",
        description=(
            "vacuum: free surface (p = 0); wall: rigid (u = 0); transmissive: waves leave; "
            "velocity / pressure: prescribed u(t) or p(t)"
        ),
    )
    value: Optional[float] = _f(
        None,
        description="constant boundary velocity (m/s) or pressure (Pa); velocity/pressure only",
        unit="m/s or Pa",
        allow_inf_nan=False,
    )
    table: Optional[str] = _f(
        None,
        description=(
            "CSV file with header t,value (s; m/s or Pa), relative to the deck; linear "
            "between rows, held constant beyond the ends; velocity/pressure only"
        ),
    )


class BoundaryModel(_Model):
    """Boundary conditions at both ends."""

    left: BoundarySideModel = _f(
        default_factory=BoundarySideModel, description="condition at the left end"
    )
    right: BoundarySideModel = _f(
        default_factory=BoundarySideModel, description="condition at the right end"
    )


_SOURCE_DOC = "where the parameters come from (free text, shown by `emuscl materials`)"


class SolidMaterialModel(_Model):
    """Hydro-elasto-plastic solid (2.3)-(2.5), fracture (2.9), Tuler-Butcher (2.10)."""

    model: Literal["solid"] = _f(description="phase model")
    rho_a: float = _f(
        description="ambient density of the Murnaghan curve (2.3b)",
        unit="kg/m^3",
        gt=0,
        allow_inf_nan=False,
    )
    m: float = _f(
        description="stiffness m of the Murnaghan curve (2.3b)",
        unit="Pa",
        gt=0,
        allow_inf_nan=False,
    )
    beta: float = _f(
        description="Murnaghan exponent (2.3b); 1 = elastic-perfectly plastic (2.6)",
        ge=1,
        allow_inf_nan=False,
    )
    G: float = _f(description="shear modulus (2.3d)", unit="Pa", gt=0, allow_inf_nan=False)
    Y: float = _f(
        description="Huber-Mises yield stress: |tau| <= Y/2 (2.3c)",
        unit="Pa",
        ge=0,
        allow_inf_nan=False,
    )
    p_v: float = _f(
        description="fracture threshold: the solid cracks below this pressure (2.9)",
        unit="Pa",
        lt=0,
        allow_inf_nan=False,
    )
    p_a: float = _f(
        mats.P_ATM,
        description="ambient pressure of the Murnaghan curve (2.3b)",
        unit="Pa",
        allow_inf_nan=False,
    )
    p_f: float = _f(
        -math.inf,
        description="Tuler-Butcher threshold p_f (2.10); -inf disables the criterion",
        unit="Pa",
        allow_inf_nan=True,
    )
    tb_lambda: float = _f(
        1.0, description="Tuler-Butcher exponent lambda (2.10)", gt=0, allow_inf_nan=False
    )
    K: float = _f(
        math.inf,
        description="Tuler-Butcher damage constant K (2.10); inf disables the criterion",
        unit="s",
        gt=0,
        allow_inf_nan=True,
    )
    source: str = _f("", description=_SOURCE_DOC)


class WaterMaterialModel(_Model):
    """Tait water (2.7)."""

    model: Literal["water"] = _f(description="phase model")
    rho_a: float = _f(
        1000.0, description="ambient density of the Tait curve (2.7)", unit="kg/m^3", gt=0,
        allow_inf_nan=False,
    )
    p_a: float = _f(
        mats.P_ATM, description="ambient pressure of the Tait curve (2.7)", unit="Pa", gt=0,
        allow_inf_nan=False,
    )
    k: float = _f(3045.0, description="Tait constant k (2.7)", gt=0, allow_inf_nan=False)
    alpha: float = _f(7.15, description="Tait exponent alpha (2.7)", gt=1, allow_inf_nan=False)
    p_v: float = _f(
        0.0,
        description="cavitation threshold: the water cavitates below this pressure",
        unit="Pa",
        le=0,
        allow_inf_nan=False,
    )
    source: str = _f("", description=_SOURCE_DOC)


class GasMaterialModel(_Model):
    """Ideal gas p = (gamma - 1) rho e (2.8)."""

    model: Literal["gas"] = _f(description="phase model")
    gamma: float = _f(description="ratio of specific heats (2.8)", gt=1, allow_inf_nan=False)
    source: str = _f("", description=_SOURCE_DOC)


_OVERRIDE_DOC = "replaces the base material's value (see the solid/water/gas tables)"


class DerivedMaterialModel(_Model):
    """A built-in material with some fields replaced; only fields of the base's model."""

    base: str = _f(description="name of the built-in material to start from")
    rho_a: Optional[float] = _f(None, description=_OVERRIDE_DOC, unit="kg/m^3", gt=0,
                                allow_inf_nan=False)
    p_a: Optional[float] = _f(None, description=_OVERRIDE_DOC, unit="Pa", allow_inf_nan=False)
    p_v: Optional[float] = _f(None, description=_OVERRIDE_DOC, unit="Pa", allow_inf_nan=False)
    m: Optional[float] = _f(None, description=_OVERRIDE_DOC, unit="Pa", gt=0,
                            allow_inf_nan=False)
    beta: Optional[float] = _f(None, description=_OVERRIDE_DOC, ge=1, allow_inf_nan=False)
    G: Optional[float] = _f(None, description=_OVERRIDE_DOC, unit="Pa", gt=0,
                            allow_inf_nan=False)
    Y: Optional[float] = _f(None, description=_OVERRIDE_DOC, unit="Pa", ge=0,
                            allow_inf_nan=False)
    p_f: Optional[float] = _f(None, description=_OVERRIDE_DOC, unit="Pa", allow_inf_nan=True)
    tb_lambda: Optional[float] = _f(None, description=_OVERRIDE_DOC, gt=0, allow_inf_nan=False)
    K: Optional[float] = _f(None, description=_OVERRIDE_DOC, unit="s", gt=0,
                            allow_inf_nan=True)
    k: Optional[float] = _f(None, description=_OVERRIDE_DOC, gt=0, allow_inf_nan=False)
    alpha: Optional[float] = _f(None, description=_OVERRIDE_DOC, gt=1, allow_inf_nan=False)
    gamma: Optional[float] = _f(None, description=_OVERRIDE_DOC, gt=1, allow_inf_nan=False)
    source: Optional[str] = _f(None, description=_SOURCE_DOC)


def _material_tag(value: Any) -> str | None:
    if isinstance(value, dict):
        if "base" in value:
            return "base"
        model = value.get("model")
        return model if isinstance(model, str) else None
    if isinstance(value, DerivedMaterialModel):
        return "base"
    return getattr(value, "model", None)


MaterialEntry = Annotated[
    Union[
        Annotated[SolidMaterialModel, Tag("solid")],
        Annotated[WaterMaterialModel, Tag("water")],
        Annotated[GasMaterialModel, Tag("gas")],
        Annotated[DerivedMaterialModel, Tag("base")],
    ],
    Discriminator(
        _material_tag,
        custom_error_type="material_kind",
        custom_error_message='give base = "<built-in>" or model = "solid" | "water" | "gas"',
    ),
]


class StateModel(_Model):
    """A uniform initial state; which keys a layer needs depends on its phase."""

    rho: Optional[float] = _f(None, description="density (solid, gas; or water instead of p)",
                              unit="kg/m^3", gt=0, allow_inf_nan=False)
    u: Optional[float] = _f(None, description="velocity (all phases)", unit="m/s",
                            allow_inf_nan=False)
    p: Optional[float] = _f(None, description="pressure (solid, gas; or water instead of rho)",
                            unit="Pa", allow_inf_nan=False)


class UniformProfileModel(StateModel):
    """The same as `state = {...}`."""

    kind: Literal["uniform"] = _f(description="profile kind")


class CJTaylorProfileModel(_Model):
    """Detonation products behind a Chapman-Jouguet front: the Taylor wave (Section 6.3).

    The layer must be a gas; its gamma is used. The explosive was initiated at the
    layer's left end (a free face) and the CJ front has just reached its right end.
    """

    kind: Literal["cj_taylor_wave"] = _f(description="profile kind")
    rho0: float = _f(description="density of the unreacted explosive", unit="kg/m^3", gt=0,
                     allow_inf_nan=False)
    D: float = _f(description="detonation (CJ) speed", unit="m/s", gt=0, allow_inf_nan=False)


class TableProfileModel(_Model):
    """A tabulated initial profile, interpolated linearly."""

    kind: Literal["table"] = _f(description="profile kind")
    file: str = _f(
        description=(
            "CSV relative to the deck; header: x or r (m), then rho, u, p (water: u and "
            "one of p, rho); the table must cover the layer's extent"
        )
    )


Profile = Annotated[
    Union[UniformProfileModel, CJTaylorProfileModel, TableProfileModel],
    Field(discriminator="kind"),
]


class LayerModel(_Model):
    """One material layer, listed left to right."""

    material: str = _f(description="a built-in material or a name from [materials]")
    x: Optional[list[float]] = _f(
        None, description="[x0, x1], extent at t = 0 (give x or r)", unit="m",
        min_length=2, max_length=2,
    )
    r: Optional[list[float]] = _f(
        None, description="[r0, r1] in the mass coordinate, r = (1/rho_ref) int rho dx "
        "(give x or r)", unit="m", min_length=2, max_length=2,
    )
    cells: int = _f(description="number of cells", ge=1)
    grading: float = _f(
        1.0,
        description="ratio of the last cell's mass width to the first's (geometric)",
        gt=0,
        allow_inf_nan=False,
    )
    state: Optional[StateModel] = _f(None, description="uniform initial state (or profile)")
    profile: Optional[Profile] = _f(None, description="initial profile (or state)")


class ProbeAtModel(_Model):
    """Where a probe sits: a layer end, or the material point initially at x."""

    layer: Optional[int] = _f(None, description="0-based layer index (with side)", ge=0)
    side: Optional[Literal["left", "right"]] = _f(None, description="end of that layer")
    x: Optional[float] = _f(None, description="initial position of the material point",
                            unit="m", allow_inf_nan=False)


class ProbeModel(_Model):
    """A time history of u, p and x at a material point."""

    name: str = _f(description="identifier (letters, digits, _) used in the output names",
                   pattern=r"^[A-Za-z_][A-Za-z0-9_]*$")
    at: ProbeAtModel = _f(description="{layer = i, side = 'left'|'right'} or {x = ...}")


class DeckModel(_Model):
    """An emuscl deck."""

    title: str = _f("", description="free text; defaults to the deck's file name")
    run: RunModel = _f(description="time integration")
    boundary: BoundaryModel = _f(default_factory=BoundaryModel,
                                 description="boundary conditions")
    materials: dict[str, MaterialEntry] = _f(
        default_factory=dict,
        description="deck materials by name (built-ins need no table)",
    )
    layers: list[LayerModel] = _f(description="material layers, left to right", min_length=1)
    probes: list[ProbeModel] = _f(default_factory=list, description="time-history probes")


# --------------------------------------------------------------------------------------
# The resolved problem
# --------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class BoundarySpec:
    """A resolved boundary: ``kind`` is one of :data:`BOUNDARY_TYPES`.

    ``value`` is a constant (m/s or Pa) and ``table`` an ``(n, 2)`` array of (t, value)
    rows; at most one is set, and only for ``velocity`` and ``pressure``.
    """

    kind: str
    value: float | None = None
    table: np.ndarray | None = None


@dataclass(frozen=True, eq=False)
class LayerSpec:
    """A resolved layer.

    ``state`` is ``{"rho", "u", "p"}`` (SI) for a uniform layer (``profile = {kind =
    "uniform"}`` is resolved to a state). ``profile`` is a dict for the other kinds:
    ``cj_taylor_wave``: ``kind, rho0, D, gamma``; ``table``: ``kind, file``
    (absolute path), ``coord`` (``"x"`` or ``"r"``), and numpy arrays under that name and
    ``rho, u, p`` (water rows resolved on the Tait curve).
    """

    material: str
    x: tuple[float, float] | None
    r: tuple[float, float] | None
    cells: int
    grading: float = 1.0
    state: dict | None = None
    profile: dict | None = None


@dataclass(frozen=True)
class ProbeSpec:
    """A probe at ``layer``'s ``side`` end, or at the material point initially at ``x``."""

    name: str
    layer: int | None = None
    side: str | None = None
    x: float | None = None


@dataclass(frozen=True, eq=False)
class Problem:
    """Everything a run needs, resolved and validated (SI units)."""

    title: str
    t_end: float
    cfl: float
    order: int
    frames: tuple[float, ...]
    ref_density: float
    vacuum_epsilon: float
    boundary_left: BoundarySpec
    boundary_right: BoundarySpec
    materials: dict[str, mats.Material]
    layers: tuple[LayerSpec, ...]
    probes: tuple[ProbeSpec, ...] = ()
    deck_text: str = ""
    deck_path: str = ""
    overrides: tuple[tuple[str, Any], ...] = ()

    @property
    def total_cells(self) -> int:
        return sum(layer.cells for layer in self.layers)

    def material_of(self, layer: int) -> mats.Material:
        """The material record of layer ``layer``."""
        return self.materials[self.layers[layer].material]

    def with_refine(self, k: int) -> "Problem":
        """A copy with every layer's cell count multiplied by ``k`` (``--refine K``)."""
        if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 1:
            raise InputError(f"{self.deck_path or 'deck'}: refine: must be an integer >= 1 "
                             f"(got {k!r})")
        k = int(k)
        if k == 1:
            return self
        layers = tuple(replace(layer, cells=layer.cells * k) for layer in self.layers)
        return replace(self, layers=layers)

    def with_run(self, order: int | None = None, cfl: float | None = None) -> "Problem":
        """A copy with the order and/or CFL number replaced (``--order``, ``--cfl``)."""
        changes: dict[str, Any] = {}
        if order is not None:
            if order not in (1, 2) or isinstance(order, bool):
                raise InputError(f"{self.deck_path or 'deck'}: run.order: must be 1 or 2 "
                                 f"(got {order!r})")
            changes["order"] = int(order)
        if cfl is not None:
            if not (isinstance(cfl, (int, float)) and 0.0 < cfl <= 1.0):
                raise InputError(f"{self.deck_path or 'deck'}: run.cfl: must satisfy "
                                 f"0 < cfl <= 1 (got {cfl!r})")
            changes["cfl"] = float(cfl)
        return replace(self, **changes) if changes else self


# --------------------------------------------------------------------------------------
# Public entry points
# --------------------------------------------------------------------------------------


def load_deck(path: str | Path, overrides: dict | None = None) -> Problem:
    """Read, validate and resolve the deck at ``path`` (see :func:`parse_deck`)."""
    source = str(path)
    path = Path(path)
    if not path.exists():
        raise InputError(f"{source}: no such file")
    if not path.is_file():
        raise InputError(f"{source}: not a file")
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise InputError(f"{source}: not UTF-8 text ({exc.reason} at byte {exc.start})")
    except OSError as exc:
        raise InputError(f"{source}: cannot read: {exc.strerror or exc}") from None
    return parse_deck(text, source, path.resolve().parent, overrides)


def parse_deck(
    text: str, source_name: str, base_dir: Path | str, overrides: dict | None = None
) -> Problem:
    """Validate and resolve deck ``text``; files it names are relative to ``base_dir``.

    ``overrides`` maps deck paths (``"layers[1].x[1]"``, ``"materials.steel.Y"``,
    ``"run.cfl"``; list indices 0-based) to values applied to the TOML data before
    validation; the key ``"refine"`` multiplies every layer's cell count. A path that
    does not exist in the deck is an :class:`InputError`.
    """
    src = source_name
    base_dir = Path(base_dir)
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(_toml_error_message(src, text, exc)) from None

    overrides = dict(overrides or {})
    refine = overrides.pop("refine", 1)
    applied = []
    for key, value in overrides.items():
        value = _plain(value)
        _apply_override(raw, str(key), value, src)
        applied.append((str(key), value))

    try:
        deck = DeckModel.model_validate(raw)
    except ValidationError as exc:
        raise InputError(_validation_message(src, exc)) from None

    deck_text = text
    if applied or refine != 1:
        lines = [f"# {k} = {v!r}" for k, v in applied]
        if refine != 1:
            lines.append(f"# refine = {refine!r}")
        deck_text = (text.rstrip("\n") + "\n\n# emuscl overrides, applied before "
                     "validation:\n" + "\n".join(lines) + "\n")
    problem = _resolve(deck, src, base_dir, deck_text)
    if applied:
        problem = replace(problem, overrides=tuple(applied))
    if refine != 1:
        try:
            problem = problem.with_refine(refine)
        except InputError:
            raise InputError(f"{src}: override 'refine': must be an integer >= 1 "
                             f"(got {refine!r})") from None
        problem = replace(problem, overrides=problem.overrides + (("refine", refine),))
    return problem


def is_riemann_deck(problem: Problem) -> bool:
    """True for a deck of exactly two (touching) layers with uniform states."""
    return len(problem.layers) == 2 and all(lay.state is not None for lay in problem.layers)


def riemann_layers(
    problem: Problem,
) -> tuple[tuple[mats.Material, dict], tuple[mats.Material, dict]]:
    """``((left material, left state), (right material, right state))`` of a Riemann deck.

    States are ``{"rho", "u", "p"}`` in SI. Raises :class:`InputError` for any other deck.
    """
    src = problem.deck_path or "deck"
    if len(problem.layers) != 2:
        raise InputError(f"{src}: layers: a Riemann deck has exactly two layers "
                         f"(this one has {len(problem.layers)})")
    for i, layer in enumerate(problem.layers):
        if layer.state is None:
            raise InputError(f"{src}: layers[{i}]: a Riemann deck needs uniform states "
                             f"(this layer has a '{layer.profile['kind']}' profile)")
    left, right = problem.layers
    return (
        (problem.materials[left.material], dict(left.state)),
        (problem.materials[right.material], dict(right.state)),
    )


def layer_x_extents(problem: Problem) -> list[tuple[float, float] | None]:
    """Each layer's extent in x at t = 0 where it is known from the deck alone.

    Layers given in ``x`` are returned as given; layers given in ``r`` with a uniform
    state are converted (thickness ``(r1 - r0) rho_ref / rho``), starting from the end of
    the layer before (or from x = 0 for the first layer). ``None`` where it is not known
    (profiles in ``r``, or after such a layer).
    """
    rows = [_layer_row(layer) for layer in problem.layers]
    return [ext for ext, _ in _walk_extents(rows, problem.ref_density)]


def deck_json_schema() -> dict:
    """The JSON Schema of the deck (``emuscl deck --schema``)."""
    schema = DeckModel.model_json_schema()
    schema.setdefault("title", "emuscl deck")
    return schema


# --------------------------------------------------------------------------------------
# TOML and pydantic error messages
# --------------------------------------------------------------------------------------


def _toml_error_message(src: str, text: str, exc: tomllib.TOMLDecodeError) -> str:
    msg = str(exc)
    match = re.match(r"^(.*?)\s*\(at line (\d+), column (\d+)\)$", msg)
    if match:
        what, line, col = match.group(1), int(match.group(2)), int(match.group(3))
    else:
        what = re.sub(r"\s*\(at end of document\)$", "", msg)
        lines = text.splitlines() or [""]
        line, col = len(lines), len(lines[-1]) + 1
        what += " (at end of document)"
    return f"{src}: TOML syntax error at line {line}, column {col}: {what}"


def _unwrap(ann: Any) -> Any:
    """Strip Optional[...] and Annotated[...] (keeping tagged unions as unions)."""
    while True:
        origin = typing.get_origin(ann)
        if origin is Annotated:
            inner = typing.get_args(ann)[0]
            if typing.get_origin(inner) in (Union, types.UnionType):
                return inner
            ann = inner
            continue
        if origin in (Union, types.UnionType):
            args = [a for a in typing.get_args(ann) if a is not type(None)]
            if len(args) == 1:
                ann = args[0]
                continue
        return ann


def _union_members(ann: Any) -> dict[str, Any]:
    """Tag -> member model of a tagged union (Tag(...) or a Literal kind/model field)."""
    members = {}
    for arg in typing.get_args(ann):
        tag = None
        if typing.get_origin(arg) is Annotated:
            inner, *meta = typing.get_args(arg)
            for item in meta:
                if isinstance(item, Tag):
                    tag = item.tag
            arg = inner
        if tag is None and isinstance(arg, type) and issubclass(arg, BaseModel):
            for name in ("kind", "model"):
                fld = arg.model_fields.get(name)
                if fld is not None and typing.get_origin(fld.annotation) is Literal:
                    tag = typing.get_args(fld.annotation)[0]
        if tag is not None:
            members[tag] = arg
    return members


def _is_model(ann: Any) -> bool:
    return isinstance(ann, type) and issubclass(ann, BaseModel)


def _walk_loc(loc: tuple) -> tuple[str, str, Any, Any]:
    """(path, parent path, model containing the last key, annotation at the end)."""
    path = ""
    parent = ""
    container = None
    current: Any = DeckModel
    for el in loc:
        ann = _unwrap(current)
        if _is_model(ann):
            parent, container = path, ann
            path = f"{path}.{el}" if path else str(el)
            fld = ann.model_fields.get(el)
            current = fld.annotation if fld is not None else None
            continue
        origin = typing.get_origin(ann)
        if origin in (Union, types.UnionType):
            members = _union_members(ann)
            if el in members:
                current = members[el]
                continue
        if origin in (list, tuple) and isinstance(el, int):
            parent = path
            path = f"{path}[{el}]"
            args = typing.get_args(ann)
            current = args[0] if args else None
            continue
        if origin is dict:
            parent = path
            path = f"{path}.{el}" if path else str(el)
            current = typing.get_args(ann)[1]
            continue
        parent = path
        path = f"{path}[{el}]" if isinstance(el, int) else (f"{path}.{el}" if path else str(el))
        current = None
    return path, parent, container, _unwrap(current) if current is not None else None


def _suggest(word: str, candidates) -> str:
    """``"; did you mean 'x'?"`` for the closest candidate (case-insensitive), or ``""``."""
    names = [str(c) for c in candidates]
    by_lower = {}
    for name in names:
        by_lower.setdefault(name.lower(), name)
    close = difflib.get_close_matches(str(word).lower(), list(by_lower), n=1, cutoff=0.6)
    return f"; did you mean '{by_lower[close[0]]}'?" if close else ""


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


_RANGE_WORDS = {
    "greater_than": ("gt", ">"),
    "greater_than_equal": ("ge", ">="),
    "less_than": ("lt", "<"),
    "less_than_equal": ("le", "<="),
}


def _error_text(err: dict, container: Any, final_ann: Any) -> str:
    kind = err["type"]
    ctx = err.get("ctx") or {}
    value = err.get("input")
    if kind in _RANGE_WORDS:
        key, op = _RANGE_WORDS[kind]
        bound = ctx.get(key)
        bound = f"{bound:g}" if isinstance(bound, (int, float)) else bound
        return f"must be {op} {bound} (got {_short(value)})"
    if kind == "missing":
        return "required key is missing"
    if kind == "literal_error":
        expected = ctx.get("expected", "")
        text = f"must be {expected} (got {_short(value)})"
        if typing.get_origin(final_ann) is Literal:
            text += _suggest(value, typing.get_args(final_ann))
        return text
    if kind in ("float_type", "float_parsing"):
        return f"must be a number (got {_short(value)})"
    if kind in ("int_type", "int_parsing", "int_from_float"):
        return f"must be an integer (got {_short(value)})"
    if kind == "string_type":
        return f"must be a string (got {_short(value)})"
    if kind == "finite_number":
        return f"must be a finite number (got {_short(value)})"
    if kind in ("list_type", "tuple_type"):
        return f"must be a list (got {_short(value)})"
    if kind in ("too_short", "too_long"):
        lo, hi = ctx.get("min_length"), ctx.get("max_length")
        if container is LayerModel and err["loc"][-1] in ("x", "r"):
            return f"must be a pair [{err['loc'][-1]}0, {err['loc'][-1]}1] (got {_short(value)})"
        if kind == "too_short":
            return f"needs at least {lo} entr{'y' if lo == 1 else 'ies'}"
        return f"takes at most {hi} entries (got {_short(value)})"
    if kind == "model_type" or kind == "dict_type":
        return f"must be a table (got {_short(value)})"
    if kind == "string_pattern_mismatch":
        return (f"must be an identifier (letters, digits and _, not starting with a digit; "
                f"got {_short(value)})")
    if kind == "bool_type":
        return f"must be true or false (got {_short(value)})"
    msg = err["msg"]
    msg = re.sub(r"^Input should be", "must be", msg)
    return msg[0].lower() + msg[1:] if msg else kind


def _validation_message(src: str, exc: ValidationError) -> str:
    errors = exc.errors(include_url=False)
    # A misspelt key also makes the intended key "missing": report the unknown key first.
    errors.sort(key=lambda e: e["type"] != "extra_forbidden")
    err = errors[0]
    # ... and do not count the "missing" errors it causes next to it
    n_more = sum(1 for e in errors[1:] if not (
        err["type"] == "extra_forbidden" and e["type"] == "missing"
        and tuple(e["loc"][:-1]) == tuple(err["loc"][:-1])))
    tail = f" (and {n_more} more error{'s' if n_more > 1 else ''})" if n_more else ""
    loc = tuple(err["loc"])
    kind = err["type"]
    if kind == "extra_forbidden":
        path, parent, container, _ = _walk_loc(loc)
        key = loc[-1]
        where = f"in {parent}" if parent else "at the top level"
        candidates = list(container.model_fields) if container is not None else []
        if container is DerivedMaterialModel and key == "model":
            return f"{src}: {parent}: give either base or model, not both{tail}"
        return f"{src}: unknown key '{key}' {where}{_suggest(key, candidates)}{tail}"
    if kind in ("material_kind", "union_tag_not_found", "union_tag_invalid"):
        path, _, _, ann = _walk_loc(loc)
        value = err.get("input")
        if loc and loc[0] == "materials":
            if isinstance(value, dict) and "model" in value:
                model = value["model"]
                return (f"{src}: {path}.model: unknown model {_short(model)}; must be "
                        f"'solid', 'water' or 'gas'{_suggest(model, mats.MODELS)}{tail}")
            return (f"{src}: {path}: give base = \"<built-in>\" or model = \"solid\" | "
                    f"\"water\" | \"gas\"{tail}")
        # the profile union: a missing or unknown kind
        kinds = tuple(_union_members(_unwrap(Profile)))
        if isinstance(value, dict) and "kind" in value:
            return (f"{src}: {path}.kind: unknown profile kind {_short(value['kind'])}; must "
                    f"be one of {', '.join(repr(k) for k in kinds)}"
                    f"{_suggest(value['kind'], kinds)}{tail}")
        return f"{src}: {path}.kind: required key is missing{tail}"
    path, _, container, final_ann = _walk_loc(loc)
    where = f"{path}: " if path else ""
    return f"{src}: {where}{_error_text(err, container, final_ann)}{tail}"


# --------------------------------------------------------------------------------------
# Overrides
# --------------------------------------------------------------------------------------

_TOKEN = re.compile(r"(?:^|\.)([A-Za-z_][A-Za-z0-9_-]*)|\[(\d+)\]")


def _parse_path(path: str, src: str) -> list:
    tokens: list = []
    pos = 0
    while pos < len(path):
        match = _TOKEN.match(path, pos)
        if not match or (pos > 0 and match.group(1) and path[pos] != "."):
            raise InputError(f"{src}: override '{path}': not a deck path (expected names and "
                             "[index] joined by dots, e.g. layers[1].x[1])")
        tokens.append(match.group(1) if match.group(1) is not None else int(match.group(2)))
        pos = match.end()
    if not tokens or not isinstance(tokens[0], str):
        raise InputError(f"{src}: override '{path}': not a deck path")
    return tokens


def _plain(value: Any) -> Any:
    """numpy scalars/arrays -> Python values (TOML data is plain Python)."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, tuple):
        return list(value)
    return value


def _schema_child(ann: Any, token: Any, raw_node: Any) -> tuple[bool, Any, list]:
    """(ok, child annotation, candidate names) for one step of an override path."""
    ann = _unwrap(ann)
    if _is_model(ann):
        fields_ = list(ann.model_fields)
        if token in ann.model_fields:
            return True, ann.model_fields[token].annotation, fields_
        return False, None, fields_
    origin = typing.get_origin(ann)
    if origin in (Union, types.UnionType):
        members = _union_members(ann)
        # pick the member the raw data selects, else any member having the key
        tag = None
        if isinstance(raw_node, dict):
            tag = raw_node.get("kind") or ("base" if "base" in raw_node else raw_node.get("model"))
        chosen = [members[tag]] if tag in members else list(members.values())
        names: list = []
        for member in chosen:
            ok, child, cands = _schema_child(member, token, raw_node)
            if ok:
                return True, child, cands
            names += cands
        return False, None, sorted(set(names))
    if origin in (list, tuple):
        if isinstance(token, int):
            args = typing.get_args(ann)
            return True, args[0] if args else Any, []
        return False, None, []
    if origin is dict:
        if isinstance(token, str):
            return True, typing.get_args(ann)[1], []
        return False, None, []
    return False, None, []


def _apply_override(raw: dict, path: str, value: Any, src: str) -> None:
    tokens = _parse_path(path, src)
    ann: Any = DeckModel
    node: Any = raw
    shown = ""
    for i, token in enumerate(tokens):
        last = i == len(tokens) - 1
        ok, child_ann, candidates = _schema_child(ann, token, node)
        label = f"{shown}[{token}]" if isinstance(token, int) else (
            f"{shown}.{token}" if shown else token)
        if not ok:
            hint = _suggest(token, candidates) if isinstance(token, str) else ""
            where = f"'{shown}'" if shown else "the deck"
            raise InputError(f"{src}: override '{path}': {where} has no key "
                             f"'{token}'{hint}")
        if isinstance(token, int):
            if not isinstance(node, list) or token >= len(node):
                size = len(node) if isinstance(node, list) else 0
                raise InputError(f"{src}: override '{path}': no {label} in the deck "
                                 f"('{shown}' has {size} entr{'y' if size == 1 else 'ies'})")
            if last:
                node[token] = value
                return
            node = node[token]
        else:
            if not isinstance(node, dict):
                raise InputError(f"{src}: override '{path}': '{shown}' is not a table")
            if last:
                node[token] = value
                return
            if token not in node:
                nxt = tokens[i + 1]
                if isinstance(nxt, int):
                    raise InputError(f"{src}: override '{path}': no {label} in the deck")
                if shown == "materials" and token in mats.LIBRARY:
                    node[token] = {"base": token}  # override a built-in in place
                elif shown == "materials" or shown.startswith(("layers", "probes")):
                    raise InputError(f"{src}: override '{path}': no {label} in the deck")
                else:
                    node[token] = {}
            node = node[token]
        ann = child_ann
        shown = label


# --------------------------------------------------------------------------------------
# Stage 2: meaning
# --------------------------------------------------------------------------------------


def _fail(src: str, path: str, message: str) -> InputError:
    return InputError(f"{src}: {path}: {message}" if path else f"{src}: {message}")


def _resolve_materials(deck: DeckModel, src: str) -> dict[str, mats.Material]:
    resolved: dict[str, mats.Material] = {}
    for name, entry in deck.materials.items():
        where = f"materials.{name}"
        if isinstance(entry, DerivedMaterialModel):
            if entry.base not in mats.LIBRARY:
                raise _fail(src, f"{where}.base",
                            f"unknown built-in material '{entry.base}'"
                            f"{_suggest(entry.base, mats.LIBRARY)} (built-ins: "
                            f"{', '.join(mats.LIBRARY)})")
            base = mats.LIBRARY[entry.base]
            allowed = mats.settable_fields(base.model)
            changes = {}
            for key in sorted(entry.model_fields_set - {"base"}):
                if key not in allowed:
                    raise _fail(src, where,
                                f"'{key}' is not a field of a {base.model} (base "
                                f"'{entry.base}'){_suggest(key, allowed)}")
                changes[key] = getattr(entry, key)
            if "source" not in changes:
                changed = ", ".join(k for k in changes) or "no fields"
                changes["source"] = (f"deck: built-in '{entry.base}' with {changed} "
                                     f"changed; {base.source}")
            record = mats.derive(base, **changes)
        else:
            data = entry.model_dump()
            model = data.pop("model")
            record = mats.MODELS[model](**data)
        try:
            record.validate()
        except ValueError as exc:
            message = str(exc)
            first = message.split(" ", 1)[0]
            path = f"{where}.{first}" if first in mats.settable_fields(record.model) else where
            raise _fail(src, path, message) from None
        resolved[name] = record
    return resolved


def _material_for(name: str, deck_materials: dict, src: str, where: str) -> mats.Material:
    if name in deck_materials:
        return deck_materials[name]
    if name in mats.LIBRARY:
        return mats.LIBRARY[name]
    known = list(deck_materials) + [n for n in mats.LIBRARY if n not in deck_materials]
    raise _fail(src, where, f"unknown material '{name}'{_suggest(name, known)} "
                f"(known: {', '.join(known)})")


def _eos():
    from . import eos  # the Numba kernels; imported on first use

    return eos


def _fmt(x: float) -> str:
    return f"{x:.6g}"


def _solid_rho(material: mats.Solid, rho: float, p: float, where: str, src: str,
               row: str = "") -> tuple[float, str | None]:
    """rho of a solid state (rho, p), put on the yield line within the margin.

    Returns (rho, warning text or None). Raises InputError beyond the margin.
    """
    eos = _eos()
    params = mats.pack([material])
    tau = float(eos.solid_tau(params, 0, 1.0 / rho, p))
    half_y = 0.5 * material.Y
    excess = abs(tau) - half_y
    if excess <= 0.0:
        return rho, None
    margin = YIELD_MARGIN * half_y if half_y > 0 else 1e-9 * max(abs(p), material.m)
    if not math.isfinite(tau) or excess > margin:
        raise _fail(src, where,
                    f"shear tau = 3/4 (p - w(V)) = {_fmt(tau)} Pa lies beyond the yield "
                    f"surface |tau| <= Y/2 = {_fmt(half_y)} Pa (rho = {_fmt(rho)} kg/m^3, "
                    f"p = {_fmt(p)} Pa{row}); adjust rho or p")
    # w(V) = p - (2/3) Y sign(tau): invert the Murnaghan curve (2.3b) at that pressure.
    w_target = p - math.copysign(2.0 * material.Y / 3.0, tau)
    volume = float(eos.water_volume(params, 0, w_target))
    if not (math.isfinite(volume) and volume > 0.0):  # pragma: no cover - margin is tiny
        raise _fail(src, where, f"cannot put the state (rho = {_fmt(rho)}, p = {_fmt(p)}) "
                    "on the yield line")
    new_rho = 1.0 / volume
    pct = 100.0 * excess / half_y if half_y > 0 else 0.0
    text = (f"{src}: {where}: shear tau = {_fmt(tau)} Pa exceeds Y/2 = {_fmt(half_y)} Pa by "
            f"{pct:.3g} %; put on the yield line keeping p = {_fmt(p)} Pa: rho "
            f"{rho!r} -> {new_rho:.8g} kg/m^3")
    return new_rho, text


def _check_threshold(material: mats.Material, p: float, src: str, where: str,
                     row: str = "") -> None:
    if material.model == "gas":
        if not p > 0.0:
            raise _fail(src, where, f"gas pressure must be > 0 (got {_fmt(p)} Pa{row}); a gas "
                        "at p = 0 is vacuum: use a vacuum boundary")
        return
    if p < material.p_v:
        what = "fracture" if material.model == "solid" else "cavitation"
        raise _fail(src, where, f"p = {_fmt(p)} Pa{row} lies below the {what} threshold "
                    f"p_v = {_fmt(material.p_v)} Pa")


def _resolve_state(material: mats.Material, rho, u, p, src: str, where: str,
                   row: str = "") -> tuple[float, float, float, str | None]:
    """(rho, u, p, warning or None) of one state by phase.

    ``where`` is the deck path of the state; ``row`` names a table row in messages.
    """
    given = {k for k, v in (("rho", rho), ("u", u), ("p", p)) if v is not None}
    model = material.model
    if model in ("solid", "gas"):
        for key in ("rho", "u", "p"):
            if key not in given:
                raise _fail(src, f"{where}.{key}", f"required for a {model} layer (a {model} "
                            "state is rho, u, p)")
        _check_threshold(material, p, src, where, row)
        note = None
        if model == "solid":
            rho, note = _solid_rho(material, rho, p, where, src, row)
        return float(rho), float(u), float(p), note
    # water: u and exactly one of p, rho (2.7)
    if "u" not in given:
        raise _fail(src, f"{where}.u", "required for a water layer (a water state is u and "
                    "p, or u and rho)")
    if "rho" in given and "p" in given:
        raise _fail(src, where, "give either p or rho for water, not both (the other follows "
                    "from the Tait equation)")
    if "rho" not in given and "p" not in given:
        raise _fail(src, where, "a water state needs p or rho besides u")
    eos = _eos()
    params = mats.pack([material])
    if "p" in given:
        p_min = material.p_a * (1.0 - material.k)
        if not p > p_min:
            raise _fail(src, f"{where}.p" if not row else where,
                        f"p = {_fmt(p)} Pa{row} is below the lowest Tait pressure "
                        f"p_a (1 - k) = {_fmt(p_min)} Pa")
        rho = 1.0 / float(eos.water_volume(params, 0, p))
    else:
        p = float(eos.water_pressure(params, 0, 1.0 / rho))
    _check_threshold(material, p, src, where, row)
    return float(rho), float(u), float(p), None


def _read_csv(file: str, base_dir: Path, src: str, where: str,
              min_rows: int = 1) -> tuple[Path, list[str], np.ndarray]:
    path = (base_dir / file).resolve() if not Path(file).is_absolute() else Path(file)
    if not path.is_file():
        raise _fail(src, where, f"cannot read '{file}': no such file (looked in {path})")
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise _fail(src, where, f"cannot read '{file}': {exc}") from None
    rows = [(n + 1, line) for n, line in enumerate(lines)
            if line.strip() and not line.lstrip().startswith("#")]
    if not rows:
        raise _fail(src, where, f"'{file}' is empty")
    header = [h.strip() for h in rows[0][1].split(",")]
    data = []
    for lineno, line in rows[1:]:
        cells = [c.strip() for c in line.split(",")]
        if len(cells) != len(header):
            raise _fail(src, where, f"'{file}' line {lineno}: {len(cells)} values, the "
                        f"header has {len(header)} columns")
        try:
            values = [float(c) for c in cells]
        except ValueError:
            raise _fail(src, where, f"'{file}' line {lineno}: not a number in "
                        f"{line.strip()!r}") from None
        if not all(math.isfinite(v) for v in values):
            raise _fail(src, where, f"'{file}' line {lineno}: non-finite value")
        data.append(values)
    if len(data) < min_rows:
        raise _fail(src, where, f"'{file}' needs at least {min_rows} data "
                    f"row{'s' if min_rows > 1 else ''} (has {len(data)})")
    return path, header, np.asarray(data, dtype=float)


def _check_increasing(values: np.ndarray, file: str, column: str, src: str, where: str):
    if values.size > 1 and not np.all(np.diff(values) > 0):
        bad = int(np.argmax(np.diff(values) <= 0)) + 1
        raise _fail(src, where, f"'{file}': column {column} must increase strictly (row "
                    f"{bad + 1} of the data)")


def _resolve_boundary(side: BoundarySideModel, name: str, src: str,
                      base_dir: Path) -> BoundarySpec:
    where = f"boundary.{name}"
    if side.type in ("velocity", "pressure"):
        if side.value is None and side.table is None:
            raise _fail(src, where, f"type '{side.type}' needs value = ... or "
                        "table = \"file.csv\"")
        if side.value is not None and side.table is not None:
            raise _fail(src, where, "give value or table, not both")
        if side.table is None:
            return BoundarySpec(side.type, value=float(side.value))
        path, header, data = _read_csv(side.table, base_dir, src, f"{where}.table")
        if header != ["t", "value"]:
            missing = [c for c in ("t", "value") if c not in header]
            what = (f"missing column{'s' if len(missing) > 1 else ''} "
                    f"{', '.join(repr(c) for c in missing)}" if missing else
                    "columns must be exactly t, value")
            raise _fail(src, f"{where}.table", f"'{side.table}': {what} (header: "
                        f"{', '.join(header)})")
        _check_increasing(data[:, 0], side.table, "t", src, f"{where}.table")
        return BoundarySpec(side.type, table=data)
    for key in ("value", "table"):
        if getattr(side, key) is not None:
            raise _fail(src, f"{where}.{key}", f"not used by type '{side.type}' (only "
                        "velocity and pressure take a value or table)")
    return BoundarySpec(side.type)


def _resolve_table_profile(prof: TableProfileModel, material: mats.Material, coord: str,
                           extent: tuple[float, float], src: str, where: str,
                           base_dir: Path, messages: list[str]) -> dict:
    fwhere = f"{where}.file"
    path, header, data = _read_csv(prof.file, base_dir, src, fwhere, min_rows=2)
    file = prof.file
    first = header[0]
    if first not in ("x", "r"):
        raise _fail(src, fwhere, f"'{file}': the first column must be x or r (got "
                    f"'{first}')")
    if first != coord:
        raise _fail(src, fwhere, f"'{file}': the first column is {first} but the layer is "
                    f"given in {coord}")
    rest = header[1:]
    for col in rest:
        if col not in ("rho", "u", "p"):
            raise _fail(src, fwhere, f"'{file}': unknown column '{col}'"
                        f"{_suggest(col, ('rho', 'u', 'p'))} (columns: {first}, rho, u, p)")
    if len(set(header)) != len(header):
        raise _fail(src, fwhere, f"'{file}': repeated column in the header")
    needed = ["u"] + (["rho", "p"] if material.model != "water" else [])
    missing = [c for c in needed if c not in rest]
    if material.model == "water" and "rho" not in rest and "p" not in rest:
        missing.append("p")
    if missing:
        raise _fail(src, fwhere, f"'{file}': missing column"
                    f"{'s' if len(missing) > 1 else ''} {', '.join(repr(c) for c in missing)}"
                    f" (header: {', '.join(header)}; a {material.model} table has "
                    f"{first}, " + ("rho, u, p)" if material.model != "water" else
                                    "u and p or rho)"))
    col = {name: data[:, i] for i, name in enumerate(header)}
    coords = col[first]
    _check_increasing(coords, file, first, src, fwhere)
    a, b = extent
    tol = 1e-9 * max(abs(a), abs(b), b - a)
    if coords[0] > a + tol or coords[-1] < b - tol:
        raise _fail(src, fwhere, f"'{file}': the table covers {first} = {_fmt(coords[0])} .. "
                    f"{_fmt(coords[-1])} m but the layer spans {_fmt(a)} .. {_fmt(b)} m")
    if "rho" in col and not np.all(col["rho"] > 0):
        row = int(np.argmax(~(col["rho"] > 0))) + 1
        raise _fail(src, fwhere, f"'{file}': rho must be > 0 (data row {row})")
    if material.model == "water" and "rho" in col and "p" in col:
        raise _fail(src, fwhere, f"'{file}': give a p or a rho column for water, not both "
                    "(the other follows from the Tait equation)")
    n = coords.size
    rho_out, u_out, p_out = np.empty(n), np.empty(n), np.empty(n)
    notes = []
    for i in range(n):
        rho_i = float(col["rho"][i]) if "rho" in col else None
        p_i = float(col["p"][i]) if "p" in col else None
        rho_out[i], u_out[i], p_out[i], note = _resolve_state(
            material, rho_i, float(col["u"][i]), p_i, src, fwhere,
            row=f" in '{file}' data row {i + 1}")
        if note:
            notes.append(i + 1)
    if notes:
        messages.append(f"{src}: {fwhere}: '{file}': {len(notes)} solid row(s) (first: data "
                        f"row {notes[0]}) put on the yield line keeping p, rho adjusted")
    return {"kind": "table", "file": str(path), "coord": first, first: coords.copy(),
            "rho": rho_out, "u": u_out, "p": p_out}


def _layer_row(layer: LayerSpec) -> tuple[str, float, float, float | None]:
    coord, (a, b) = ("x", layer.x) if layer.x is not None else ("r", layer.r)
    rho = layer.state["rho"] if layer.state is not None else None
    return coord, a, b, rho


def _walk_extents(rows, rho_ref):
    """Yield (x extent or None, (start in own coord, cursor in own coord or None))."""
    x_cur: float | None = None
    r_cur: float | None = None
    out = []
    for i, (coord, a, b, rho) in enumerate(rows):
        if i == 0:
            x_cur, r_cur = (a, 0.0) if coord == "x" else (0.0, a)
        own_cur = x_cur if coord == "x" else r_cur
        other_start = r_cur if coord == "x" else x_cur
        if rho is not None and other_start is not None:
            thick = (b - a) * (rho / rho_ref if coord == "x" else rho_ref / rho)
            other_end = other_start + thick
        else:
            other_end = None
        if coord == "x":
            ext = (a, b)
            x_cur, r_cur = b, other_end
        else:
            ext = (other_start, other_end) if other_end is not None else None
            x_cur, r_cur = other_end, b
        out.append((ext, own_cur))
    return out


def _check_contiguity(rows, rho_ref, src):
    walked = _walk_extents(rows, rho_ref)
    for i in range(1, len(rows)):
        coord, a, b, _ = rows[i]
        cur = walked[i][1]
        if cur is None:
            continue
        scale = max(abs(a), abs(cur), abs(b - a), abs(rows[i - 1][2] - rows[i - 1][1]))
        if abs(a - cur) <= 1e-9 * scale:
            continue
        gap = a - cur
        kind = "a gap" if gap > 0 else "an overlap"
        raise _fail(src, f"layers[{i}].{coord}",
                    f"layers[{i}] starts at {coord} = {_fmt(a)} m but layers[{i - 1}] ends at "
                    f"{coord} = {_fmt(cur)} m ({kind} of {_fmt(abs(gap))} m); consecutive "
                    "layers must touch")
    return [ext for ext, _ in walked]


def _resolve(deck: DeckModel, src: str, base_dir: Path, deck_text: str) -> Problem:
    run = deck.run
    frames = []
    for i, t in enumerate(run.frames):
        if not (0.0 < t < run.t_end):
            raise _fail(src, f"run.frames[{i}]", f"must lie in (0, t_end = {_fmt(run.t_end)}) "
                        f"s (got {_fmt(t)}); t = 0 and t_end are always written")
        frames.append(float(t))
    frames = tuple(sorted(set(frames)))

    left = _resolve_boundary(deck.boundary.left, "left", src, base_dir)
    right = _resolve_boundary(deck.boundary.right, "right", src, base_dir)

    deck_materials = _resolve_materials(deck, src)
    messages: list[str] = []  # warnings, issued only once the whole deck is valid
    used: dict[str, mats.Material] = dict(deck_materials)
    layers: list[LayerSpec] = []
    for i, lay in enumerate(deck.layers):
        where = f"layers[{i}]"
        material = _material_for(lay.material, deck_materials, src, f"{where}.material")
        used.setdefault(lay.material, material)
        if (lay.x is None) == (lay.r is None):
            raise _fail(src, where, "give exactly one of x = [x0, x1] or r = [r0, r1]"
                        + (" (both given)" if lay.x is not None else ""))
        coord = "x" if lay.x is not None else "r"
        a, b = (lay.x if lay.x is not None else lay.r)
        if not b > a:
            raise _fail(src, f"{where}.{coord}", f"must have {coord}0 < {coord}1 (got "
                        f"[{_fmt(a)}, {_fmt(b)}])")
        if (lay.state is None) == (lay.profile is None):
            raise _fail(src, where, "give exactly one of state = {...} or profile = {...}"
                        + (" (both given)" if lay.state is not None else ""))
        state = profile = None
        uniform = lay.state if lay.state is not None else (
            lay.profile if isinstance(lay.profile, UniformProfileModel) else None)
        if uniform is not None:
            swhere = f"{where}.state" if lay.state is not None else f"{where}.profile"
            rho, u, p, note = _resolve_state(material, uniform.rho, uniform.u, uniform.p,
                                             src, swhere)
            if note:
                messages.append(note)
            state = {"rho": rho, "u": u, "p": p}
        elif isinstance(lay.profile, CJTaylorProfileModel):
            if material.model != "gas":
                raise _fail(src, f"{where}.profile", f"a cj_taylor_wave profile needs a gas "
                            f"material ('{lay.material}' is a {material.model})")
            profile = {"kind": "cj_taylor_wave", "rho0": lay.profile.rho0, "D": lay.profile.D,
                       "gamma": material.gamma}
        else:
            profile = _resolve_table_profile(lay.profile, material, coord, (a, b), src,
                                             f"{where}.profile", base_dir, messages)
        layers.append(LayerSpec(
            material=lay.material,
            x=(float(a), float(b)) if coord == "x" else None,
            r=(float(a), float(b)) if coord == "r" else None,
            cells=lay.cells,
            grading=lay.grading,
            state=state,
            profile=profile,
        ))

    extents = _check_contiguity([_layer_row(layer) for layer in layers], run.ref_density, src)

    probes = []
    seen = set()
    for i, pr in enumerate(deck.probes):
        where = f"probes[{i}]"
        if pr.name in seen:
            raise _fail(src, f"{where}.name", f"probe name '{pr.name}' is used twice")
        seen.add(pr.name)
        at = pr.at
        if at.x is not None:
            if at.layer is not None or at.side is not None:
                raise _fail(src, f"{where}.at", "give either {layer, side} or {x}, not both")
            if all(ext is not None for ext in extents):
                lo, hi = extents[0][0], extents[-1][1]
                if not (lo <= at.x <= hi):
                    raise _fail(src, f"{where}.at.x", f"x = {_fmt(at.x)} m lies outside the "
                                f"layers ({_fmt(lo)} .. {_fmt(hi)} m)")
            probes.append(ProbeSpec(pr.name, x=float(at.x)))
        else:
            if at.layer is None or at.side is None:
                raise _fail(src, f"{where}.at", "give {layer = i, side = \"left\"|\"right\"} "
                            "or {x = ...}")
            if at.layer >= len(layers):
                raise _fail(src, f"{where}.at.layer", f"no layer {at.layer} (the deck has "
                            f"{len(layers)} layers, indices 0..{len(layers) - 1})")
            probes.append(ProbeSpec(pr.name, layer=at.layer, side=at.side))

    for message in messages:
        warnings.warn(message, InputWarning, stacklevel=4)
    return Problem(
        title=deck.title or Path(src).stem,
        t_end=float(run.t_end),
        cfl=float(run.cfl),
        order=int(run.order),
        frames=frames,
        ref_density=float(run.ref_density),
        vacuum_epsilon=float(run.vacuum_epsilon),
        boundary_left=left,
        boundary_right=right,
        materials=used,
        layers=tuple(layers),
        probes=tuple(probes),
        deck_text=deck_text,
        deck_path=src,
    )


# --------------------------------------------------------------------------------------
# The generated reference
# --------------------------------------------------------------------------------------


def _type_name(ann: Any) -> str:
    ann = _unwrap(ann)
    origin = typing.get_origin(ann)
    if ann is float:
        return "float"
    if ann is int:
        return "integer"
    if ann is str:
        return "string"
    if origin is Literal:
        return " \\| ".join(f'"{a}"' if isinstance(a, str) else str(a)
                            for a in typing.get_args(ann))
    if origin in (list, tuple):
        args = typing.get_args(ann)
        if args and (_is_model(_unwrap(args[0]))):
            return "list of tables"
        return f"list of {_type_name(args[0])}" if args else "list"
    if origin is dict:
        return "table of tables"
    if _is_model(ann) or origin in (Union, types.UnionType):
        return "table"
    return str(ann)


def _default_text(info) -> str:
    if info.default_factory is not None:
        value = info.default_factory()
        if isinstance(value, BaseModel):
            return "see below"
        return "`[]`" if value == [] else ("`{}`" if value == {} else f"`{value!r}`")
    if info.default is PydanticUndefined or info.is_required():
        return "**required**"
    value = info.default
    if value is None:
        return "—"
    if isinstance(value, float):
        if math.isinf(value):
            return "`inf`" if value > 0 else "`-inf`"
        return f"`{value:g}`"
    if isinstance(value, str):
        return f'`"{value}"`'
    return f"`{value!r}`"


def _range_text(info) -> str:
    parts = []
    lengths = {}
    for item in info.metadata:
        if isinstance(item, annotated_types.Gt):
            parts.append(f"> {item.gt:g}")
        elif isinstance(item, annotated_types.Ge):
            parts.append(f">= {item.ge:g}")
        elif isinstance(item, annotated_types.Lt):
            parts.append(f"< {item.lt:g}")
        elif isinstance(item, annotated_types.Le):
            parts.append(f"<= {item.le:g}")
        elif isinstance(item, annotated_types.MinLen):
            lengths["min"] = item.min_length
        elif isinstance(item, annotated_types.MaxLen):
            lengths["max"] = item.max_length
        elif getattr(item, "allow_inf_nan", None) is False:
            parts.append("finite")
        elif getattr(item, "pattern", None):
            parts.append(f"matches `{item.pattern}`")
    if lengths:
        if lengths.get("min") == lengths.get("max"):
            parts.insert(0, f"exactly {lengths['min']} entries")
        else:
            if "min" in lengths:
                n = lengths["min"]
                parts.insert(0, f"at least {n} entr{'y' if n == 1 else 'ies'}")
            if "max" in lengths:
                parts.insert(0, f"at most {lengths['max']} entries")
    return ", ".join(parts) or "—"


def _model_table(model: type[BaseModel]) -> list[str]:
    lines = ["| key | type | unit | default | range | description |",
             "|---|---|---|---|---|---|"]
    for name, info in model.model_fields.items():
        extra = info.json_schema_extra if isinstance(info.json_schema_extra, dict) else {}
        unit = extra.get("unit", "") or "—"
        desc = (info.description or "").replace("|", "\\|")
        lines.append(f"| `{name}` | {_type_name(info.annotation)} | {unit} | "
                     f"{_default_text(info)} | {_range_text(info)} | {desc} |")
    return lines


_REFERENCE_SECTIONS: list[tuple[str, type[BaseModel], str]] = [
    ("Top level", DeckModel, ""),
    ("`[run]`", RunModel, ""),
    ("`[boundary]`", BoundaryModel, ""),
    ("`[boundary].left` / `[boundary].right`", BoundarySideModel,
     "Written inline: `left = { type = \"pressure\", value = 1e5 }`."),
    ("`[materials.NAME]` with `model = \"solid\"`", SolidMaterialModel, ""),
    ("`[materials.NAME]` with `model = \"water\"`", WaterMaterialModel, ""),
    ("`[materials.NAME]` with `model = \"gas\"`", GasMaterialModel, ""),
    ("`[materials.NAME]` with `base = \"...\"`", DerivedMaterialModel,
     "Starts from a built-in (`emuscl materials` lists them) and replaces the given fields; "
     "only fields of the base's model may be given. A deck material may take a built-in's "
     "name, and then replaces it in that deck."),
    ("`[[layers]]`", LayerModel,
     "Layers are listed left to right and must touch. Give exactly one of `x` and `r`, "
     "and exactly one of `state` and `profile`."),
    ("`layers.state`", StateModel,
     "Solid: `rho, u, p`, with the shear `tau = 3/4 (p - w(V))` within `|tau| <= Y/2` (a "
     "state up to 0.1 % of `Y/2` beyond is put on the yield line keeping `p`, with a "
     "warning). Water: `u, p` (rho from the Tait equation) or `rho, u`. Gas: `rho, u, p`."),
    ("`layers.profile` with `kind = \"uniform\"`", UniformProfileModel, ""),
    ("`layers.profile` with `kind = \"cj_taylor_wave\"`", CJTaylorProfileModel, ""),
    ("`layers.profile` with `kind = \"table\"`", TableProfileModel, ""),
    ("`[[probes]]`", ProbeModel, ""),
    ("`probes.at`", ProbeAtModel, "Either `{ layer = i, side = \"left\" | \"right\" }` or "
     "`{ x = ... }`."),
]


def deck_reference_markdown() -> str:
    """A Markdown reference of every deck key, generated from the models."""
    out = ["# Deck reference", "",
           "Generated from the deck models in `emuscl.deck` "
           "(`emuscl.deck.deck_reference_markdown()`); do not edit by hand.", "",
           "All quantities are SI. Unknown keys are errors. Files named in a deck are "
           "relative to the deck's directory.", ""]
    for title, model, intro in _REFERENCE_SECTIONS:
        out.append(f"## {title}")
        out.append("")
        doc = (model.__doc__ or "").strip().splitlines()
        if doc:
            out.append(" ".join(line.strip() for line in doc if line.strip()))
            out.append("")
        if intro:
            out.append(intro)
            out.append("")
        out.extend(_model_table(model))
        out.append("")
    return "\n".join(out)
