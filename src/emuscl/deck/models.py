"""The shape of a deck: pydantic v2 models of every key with its description, unit,
default and range (``extra="forbid"``: unknown keys are errors).

The material fields take their ranges from :data:`emuscl.materials.BOUNDS`, the table
the material records validate against. The deck reference
(:mod:`emuscl.deck.reference`) and the JSON Schema are generated from these models.
"""

from __future__ import annotations

import math
import types
import typing
from typing import Annotated, Any, Literal, Optional, Union

from pydantic import (
    AfterValidator, BaseModel, BeforeValidator, ConfigDict, Discriminator, Field, Tag,
    model_validator,
)
from pydantic_core import PydanticCustomError

from .. import materials as mats

__all__ = [
    "BoundaryModel",
    "BoundarySideModel",
    "CJTaylorProfileModel",
    "DeckModel",
    "DerivedMaterialModel",
    "FileName",
    "FrameSpacingModel",
    "GasMaterialModel",
    "LayerModel",
    "MaterialEntry",
    "MieGruneisenMaterialModel",
    "Profile",
    "ProbeAtModel",
    "ProbeModel",
    "RunModel",
    "SolidMaterialModel",
    "StateModel",
    "TableProfileModel",
    "Text",
    "UniformProfileModel",
    "WaterMaterialModel",
    "control_character",
]


def _f(default: Any = ..., *, description: str, unit: str = "", **kw) -> Any:
    """A pydantic Field with a description and a ``unit`` in its JSON schema."""
    extra = {"unit": unit} if unit else None
    if "default_factory" in kw:
        return Field(description=description, json_schema_extra=extra, **kw)
    return Field(default, description=description, json_schema_extra=extra, **kw)


def control_character(text: str, allowed: str = "") -> str | None:
    """The first control character of ``text`` not in ``allowed`` (as ``repr``), or None."""
    for char in text:
        if (ord(char) < 32 or 127 <= ord(char) < 160) and char not in allowed:
            return repr(char)
    return None


def _checker(allowed: str, what: str):
    def check(text: str) -> str:
        bad = control_character(text, allowed)
        if bad is not None:
            raise PydanticCustomError("control_character", "must not contain control "
                                      "characters{what} (found {bad})",
                                      {"what": what, "bad": bad})
        return text
    return check


#: Free text stored in the output (a NUL cannot be stored there): tabs and newlines only.
Text = Annotated[str, AfterValidator(_checker("\t\n", " other than tab and newline"))]
#: A file name: no control character at all.
FileName = Annotated[str, AfterValidator(_checker("", ""))]


class _Model(BaseModel):
    # strict: no silent string-to-number coercion; TOML integers are accepted for floats.
    # defer_build: the validators are built on a model's first use, so that a deck's
    # first validation builds DeckModel's alone (its members inline) instead of one for
    # every model at import.
    model_config = ConfigDict(extra="forbid", strict=True, frozen=True, defer_build=True)


class FrameSpacingModel(_Model):
    """Evenly spaced output times: exactly one of `every` and `count`."""

    every: Optional[float] = _f(
        None,
        description="an output time every DT: DT, 2 DT, ... below t_end",
        unit="s",
        gt=0,
        allow_inf_nan=False,
    )
    count: Optional[int] = _f(
        None,
        description="N output times k t_end / N, k = 1..N (with t = 0: N + 1 frames)",
        ge=1,
    )

    @model_validator(mode="after")
    def _one_of(self):
        if (self.every is None) == (self.count is None):
            raise PydanticCustomError(
                "frames_spacing", "give exactly one of every = DT and count = N")
        return self


def _frames_tag(value: Any) -> str | None:
    if isinstance(value, (list, tuple)):
        return "list"
    if isinstance(value, (dict, FrameSpacingModel)):
        return "spacing"
    return None


def _check_frames_type(value: Any) -> Any:
    """A clear message for a value that is neither a list nor a table (``frames = 40``)."""
    if _frames_tag(value) is not None:
        return value
    hint = ""
    if isinstance(value, int) and not isinstance(value, bool) and value >= 1:
        hint = f"; for {value} evenly spaced frames write frames = {{ count = {value} }}"
    raise PydanticCustomError(
        "frames_type",
        "must be a list of times, {every} or {count} (got {got}){hint}",
        {"every": "{ every = DT }", "count": "{ count = N }", "got": repr(value)[:40],
         "hint": hint})


#: ``[run] frames``: a list of times, or ``{ every = DT }`` / ``{ count = N }``.
Frames = Annotated[
    Union[
        Annotated[list[float], Tag("list")],
        Annotated[FrameSpacingModel, Tag("spacing")],
    ],
    Discriminator(_frames_tag),
    BeforeValidator(_check_frames_type),
]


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
    step_rule: Literal["paper", "godunov"] = _f(
        "paper",
        description="the wave-speed bound of the step: \"paper\" = (5.10), "
        "dt <= cfl dr / (2 max W); \"godunov\" = dt <= cfl dr / max(|W_i+|, |W_(i+1)-|), "
        "no wave crosses a whole slab within the step (below)",
    )
    limiter: Literal["paper", "adaptive"] = _f(
        "paper",
        description="the slope limiter: \"paper\" = van Leer's (5.8) on u, P and a gas's V; "
        "\"adaptive\" = in a gas cell the bounds 2|dR| of (5.8) become |dR| for u where the "
        "raw velocity slope (5.2c) compresses the cell and 4|dR| for u, P and V where it "
        "expands it (below)",
    )
    geometry: Literal["planar", "cylindrical", "spherical"] = _f(
        "planar",
        description="the symmetry: planar (slabs), cylindrical or spherical (x is the "
        "radius, the domain starts at x >= 0; a layer starting at x = 0 has the centre "
        "there, with a left wall); fluids only off planar (docs/theory.md, \"Cylindrical "
        "and spherical symmetry\")",
    )
    frames: Frames = _f(
        default_factory=list,
        description="extra output times in (0, t_end): a list, `{ every = DT }` or "
        "`{ count = N }` (evenly spaced; below); t = 0 and t_end are always written",
        unit="s",
    )
    ref_density: float = _f(
        1.0,
        description="rho_ref of the mass coordinate r = m/rho_ref, m = int rho x^n dx the "
        "mass per unit area (planar, n = 0), per radian and metre of length (cylindrical, "
        "n = 1) or per steradian (spherical, n = 2); r is in m^(n+1)",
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
    max_steps: Optional[int] = _f(
        None,
        description=(
            "the run stops after this many steps (exit 3, frames kept); a deck expected to "
            "need more steps (t_end over the first step) is warned about. Unset: 1e8, and a "
            "deck expected to need more is refused (docs/limits.md)"
        ),
        ge=1,
    )
    max_wall: Optional[float] = _f(
        None,
        description="the run stops after this much wall time (exit 3, frames kept); unset: "
        "no limit (docs/limits.md)",
        unit="s",
        gt=0,
        allow_inf_nan=False,
    )
    gravity: float = _f(
        0.0,
        description="body force per unit mass along x (signed: -9.81 with the water's "
        "surface at the right end); a source in the momentum and energy updates, with "
        "the hydrostatic reconstruction that keeps a column at rest (docs/theory.md, "
        "\"Gravity\")",
        unit="m/s^2",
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
    table: Optional[FileName] = _f(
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


def _solid(name: str) -> dict:
    return mats.field_constraint("solid", name)


def _water(name: str) -> dict:
    return mats.field_constraint("water", name)


class SolidMaterialModel(_Model):
    """Hydro-elasto-plastic solid (2.3)-(2.5), fracture (2.9), Tuler-Butcher (2.10)."""

    model: Literal["solid"] = _f(description="phase model")
    rho_a: float = _f(
        description="ambient density of the Murnaghan curve (2.3b)",
        unit="kg/m^3",
        allow_inf_nan=False,
        **_solid("rho_a"),
    )
    m: float = _f(
        description="stiffness m of the Murnaghan curve (2.3b)",
        unit="Pa",
        allow_inf_nan=False,
        **_solid("m"),
    )
    beta: float = _f(
        description="Murnaghan exponent (2.3b); 1 = elastic-perfectly plastic (2.6)",
        allow_inf_nan=False,
        **_solid("beta"),
    )
    G: float = _f(description="shear modulus (2.3d)", unit="Pa", allow_inf_nan=False,
                  **_solid("G"))
    Y: float = _f(
        description="Huber-Mises yield stress: |tau| <= Y/2 (2.3c)",
        unit="Pa",
        allow_inf_nan=False,
        **_solid("Y"),
    )
    p_v: float = _f(
        description="fracture threshold: the solid cracks below this pressure (2.9)",
        unit="Pa",
        allow_inf_nan=False,
        **_solid("p_v"),
    )
    p_a: float = _f(
        mats.P_ATM,
        description="ambient pressure of the Murnaghan curve (2.3b)",
        unit="Pa",
        allow_inf_nan=False,
        **_solid("p_a"),
    )
    p_f: float = _f(
        -math.inf,
        description="Tuler-Butcher threshold p_f (2.10); -inf disables the criterion",
        unit="Pa",
        allow_inf_nan=True,
        **_solid("p_f"),
    )
    tb_lambda: float = _f(
        1.0, description="Tuler-Butcher exponent lambda (2.10)", allow_inf_nan=False,
        **_solid("tb_lambda"),
    )
    K: float = _f(
        math.inf,
        description="Tuler-Butcher damage constant K (2.10); inf disables the criterion",
        unit="s",
        allow_inf_nan=True,
        **_solid("K"),
    )
    source: Text = _f("", description=_SOURCE_DOC)


class WaterMaterialModel(_Model):
    """Tait water (2.7)."""

    model: Literal["water"] = _f(description="phase model")
    rho_a: float = _f(
        1000.0, description="ambient density of the Tait curve (2.7)", unit="kg/m^3",
        allow_inf_nan=False, **_water("rho_a"),
    )
    p_a: float = _f(
        mats.P_ATM, description="ambient pressure of the Tait curve (2.7)", unit="Pa",
        allow_inf_nan=False, **_water("p_a"),
    )
    k: float = _f(3045.0, description="Tait constant k (2.7)", allow_inf_nan=False,
                  **_water("k"))
    alpha: float = _f(7.15, description="Tait exponent alpha (2.7)", allow_inf_nan=False,
                      **_water("alpha"))
    p_v: float = _f(
        0.0,
        description="cavitation threshold: the water cavitates below this pressure",
        unit="Pa",
        allow_inf_nan=False,
        **_water("p_v"),
    )
    source: Text = _f("", description=_SOURCE_DOC)


class GasMaterialModel(_Model):
    """Ideal gas p = (gamma - 1) rho e (2.8)."""

    model: Literal["gas"] = _f(description="phase model")
    gamma: float = _f(description="ratio of specific heats (2.8)", allow_inf_nan=False,
                      **mats.field_constraint("gas", "gamma"))
    source: Text = _f("", description=_SOURCE_DOC)


def _mg(name: str) -> dict:
    return mats.field_constraint("mie_gruneisen", name)


class MieGruneisenMaterialModel(_Model):
    """Mie-Grueneisen solid referenced to the Hugoniot Us = c0 + s1 up (+ s2, s3), with the
    paper's strength (2.3c,d) and fracture (2.9), (2.10); the reference state is rho0 at
    p = 0, e = 0. Hydrostatic pressure (mu = rho/rho0 - 1, E = rho0 e): for mu > 0
    rho0 c0^2 mu [1 + (1 - gamma0/2) mu - (a/2) mu^2] / [1 - (s1 - 1) mu - s2 mu^2/(mu + 1)
    - s3 mu^3/(mu + 1)^2]^2 + (gamma0 + a mu) E; for mu <= 0 rho0 c0^2 mu + (gamma0 + a mu) E."""

    model: Literal["mie_gruneisen"] = _f(description="phase model")
    rho0: float = _f(description="reference density (p = 0, e = 0)", unit="kg/m^3",
                     allow_inf_nan=False, **_mg("rho0"))
    c0: float = _f(description="bulk sound speed: intercept of the Hugoniot Us = c0 + s1 up",
                   unit="m/s", allow_inf_nan=False, **_mg("c0"))
    s1: float = _f(description="slope s1 of the Hugoniot Us = c0 + s1 up",
                   allow_inf_nan=False, **_mg("s1"))
    s2: float = _f(0.0, description="Steinberg's quadratic Hugoniot coefficient s2",
                   allow_inf_nan=False)
    s3: float = _f(0.0, description="Steinberg's cubic Hugoniot coefficient s3",
                   allow_inf_nan=False)
    gamma0: float = _f(description="Grueneisen coefficient Gamma_0", allow_inf_nan=False,
                       **_mg("gamma0"))
    a: float = _f(0.0, description="first-order volume correction of Gamma: Gamma_0 + a mu "
                  "(a = gamma0: constant Gamma; a = 0: rho Gamma constant)",
                  allow_inf_nan=False)
    G: float = _f(description="shear modulus (2.3d); 0 with Y = 0: a hydrodynamic solid",
                  unit="Pa", allow_inf_nan=False, **_mg("G"))
    Y: float = _f(description="Huber-Mises yield stress: |tau| <= Y/2 (2.3c)", unit="Pa",
                  allow_inf_nan=False, **_mg("Y"))
    p_v: float = _f(description="fracture (spall) threshold: the solid cracks below this "
                    "stress (2.9)", unit="Pa", allow_inf_nan=False, **_mg("p_v"))
    p_f: float = _f(-math.inf, description="Tuler-Butcher threshold p_f (2.10); -inf "
                    "disables the criterion", unit="Pa", allow_inf_nan=True)
    tb_lambda: float = _f(1.0, description="Tuler-Butcher exponent lambda (2.10)",
                          allow_inf_nan=False, **_mg("tb_lambda"))
    K: float = _f(math.inf, description="Tuler-Butcher damage constant K (2.10); inf "
                  "disables the criterion", unit="s", allow_inf_nan=True, **_mg("K"))
    source: str = _f("", description=_SOURCE_DOC)


_OVERRIDE_DOC = ("replaces the base material's value (see the solid/water/gas/"
                 "mie_gruneisen tables)")


def _override(unit: str = "", allow_inf_nan: bool = False, *, name: str) -> Any:
    """An optional override field with the range every model having ``name`` shares."""
    return _f(None, description=_OVERRIDE_DOC, unit=unit, allow_inf_nan=allow_inf_nan,
              **mats.shared_constraint(name))


class DerivedMaterialModel(_Model):
    """A built-in material with some fields replaced; only fields of the base's model."""

    base: str = _f(description="name of the built-in material to start from")
    rho_a: Optional[float] = _override("kg/m^3", name="rho_a")
    p_a: Optional[float] = _override("Pa", name="p_a")
    p_v: Optional[float] = _override("Pa", name="p_v")
    m: Optional[float] = _override("Pa", name="m")
    beta: Optional[float] = _override(name="beta")
    G: Optional[float] = _override("Pa", name="G")
    Y: Optional[float] = _override("Pa", name="Y")
    p_f: Optional[float] = _override("Pa", allow_inf_nan=True, name="p_f")
    tb_lambda: Optional[float] = _override(name="tb_lambda")
    K: Optional[float] = _override("s", allow_inf_nan=True, name="K")
    k: Optional[float] = _override(name="k")
    alpha: Optional[float] = _override(name="alpha")
    gamma: Optional[float] = _override(name="gamma")
    rho0: Optional[float] = _override("kg/m^3", name="rho0")
    c0: Optional[float] = _override("m/s", name="c0")
    s1: Optional[float] = _override(name="s1")
    s2: Optional[float] = _override(name="s2")
    s3: Optional[float] = _override(name="s3")
    gamma0: Optional[float] = _override(name="gamma0")
    a: Optional[float] = _override(name="a")
    source: Optional[Text] = _f(None, description=_SOURCE_DOC)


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
        Annotated[MieGruneisenMaterialModel, Tag("mie_gruneisen")],
        Annotated[DerivedMaterialModel, Tag("base")],
    ],
    Discriminator(
        _material_tag,
        custom_error_type="material_kind",
        custom_error_message=('give base = "<built-in>" or model = "solid" | "water" | "gas" '
                              '| "mie_gruneisen"'),
    ),
]


class StateModel(_Model):
    """A uniform initial state; which keys a layer needs depends on its phase."""

    rho: Optional[float] = _f(None, description="density (solid, gas; or water instead of p)",
                              unit="kg/m^3", gt=0, allow_inf_nan=False)
    u: Optional[float] = _f(None, description="velocity (all phases)", unit="m/s",
                            allow_inf_nan=False)
    p: Optional[float] = _f(None, description="pressure (solid, gas; or water instead of "
                            "rho); for a solid the longitudinal stress P = p + 4/3 tau",
                            unit="Pa", allow_inf_nan=False)
    tau: Optional[float] = _f(None, description="shear stress of a mie_gruneisen state, "
                              "|tau| <= Y/2 (default 0: p is then hydrostatic)",
                              unit="Pa", allow_inf_nan=False)
    hydrostatic: bool = _f(False, description="start in hydrostatic equilibrium under "
                           "run.gravity: p(m) = p_top + g (m - m_top) in the mass coordinate "
                           "from the layer's top face (the end g points away from); water's "
                           "density follows from p, the other phases keep rho; give "
                           "p_surface instead of p")
    p_surface: Optional[float] = _f(None, description="pressure at the top face of a "
                                    "hydrostatic layer; omitted: the pressure at the bottom "
                                    "of the layer above it (that layer's weight included)",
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
    file: FileName = _f(
        description=(
            "CSV relative to the deck; header: x or r (m), then rho, u, p (water: u and "
            "p or rho, or all three when rho and p agree with the Tait equation to 1e-6 "
            "relative in rho); the table must cover the layer's extent"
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
        None, description="[x0, x1], extent at t = 0, the radius off planar (give x or r)",
        unit="m",
        min_length=2, max_length=2,
    )
    r: Optional[list[float]] = _f(
        None, description="[r0, r1] in the mass coordinate, r = m/rho_ref with m = int rho "
        "x^n dx (n = 0 planar: r = (1/rho_ref) int rho dx; off planar r is in m^(n+1), below) "
        "(give x or r)", unit="m", min_length=2, max_length=2,
    )
    cells: int = _f(description="number of cells", ge=1)
    grading: float = _f(
        1.0,
        description="ratio of the last cell's mass width to the first's (geometric); "
        "at most 1e6 either way, and the smallest cell at least 1e-12 of its position "
        "(docs/limits.md)",
        gt=0,
        allow_inf_nan=False,
    )
    state: Optional[StateModel] = _f(None, description="uniform initial state (or profile)")
    profile: Optional[Profile] = _f(None, description="initial profile (or state)")
    bond: Literal["bonded", "unbonded"] = _f(
        "bonded",
        description="the interface with the layer before: bonded carries tension down to "
        "the fracture threshold p_v (2.11); unbonded (two solids only) is a contact that "
        "carries no tension, opens when its pressure would go negative and closes on "
        "impact (a flyer that may bounce off its target; docs/plate_impact.md)",
    )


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

    title: Text = _f("", description="free text; defaults to the deck's file name")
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
# Reading the models' annotations (messages, overrides, the reference)
# --------------------------------------------------------------------------------------


def unwrap(ann: Any) -> Any:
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


def union_members(ann: Any) -> dict[str, Any]:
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


def is_model(ann: Any) -> bool:
    return isinstance(ann, type) and issubclass(ann, BaseModel)

