"""The generated deck reference (``docs/deck_reference.md``) and the JSON Schema
(``emuscl deck --schema``, ``docs/deck.schema.json``): both come from the models, so
they cannot drift from what the deck accepts."""

from __future__ import annotations

import math
import types
import typing
from typing import Any, Literal, Union

import annotated_types
from pydantic import BaseModel
from pydantic_core import PydanticUndefined

from .. import materials as mats
from .models import (
    BoundaryModel, BoundarySideModel, CJTaylorProfileModel, DeckModel, DerivedMaterialModel,
    FrameSpacingModel,
    GasMaterialModel, LayerModel, MieGruneisenMaterialModel, ProbeAtModel, ProbeModel, RunModel, SolidMaterialModel,
    StateModel, TableProfileModel, UniformProfileModel, WaterMaterialModel, is_model, unwrap,
)

__all__ = ["deck_json_schema", "deck_reference_markdown"]


def deck_json_schema() -> dict:
    """The JSON Schema of the deck (``emuscl deck --schema``); a field with a unit also
    takes a string, a number with its unit (see the reference's "Units")."""
    schema = DeckModel.model_json_schema()
    schema.setdefault("title", "emuscl deck")
    for model in schema.get("$defs", {}).values():
        for prop in model.get("properties", {}).values():
            if prop.get("unit"):
                _allow_unit_strings(prop)
    return schema


_NUMBER_KEYWORDS = ("type", "minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum")
_UNIT_STRING = {"type": "string", "description": "a number with a unit, e.g. \"5 mm\""}


def _allow_unit_strings(node: dict) -> None:
    """Replace, in place, each ``{"type": "number"}`` in ``node`` by number-or-string."""
    if node.get("type") == "number":
        number = {k: node.pop(k) for k in _NUMBER_KEYWORDS if k in node}
        node["anyOf"] = [number, dict(_UNIT_STRING)]
        return
    for member in node.get("anyOf", []):
        _allow_unit_strings(member)
    if isinstance(node.get("items"), dict):
        _allow_unit_strings(node["items"])


def _type_name(ann: Any) -> str:
    ann = unwrap(ann)
    origin = typing.get_origin(ann)
    if ann is float:
        return "float"
    if ann is int:
        return "integer"
    if ann is str:
        return "string"
    if ann is bool:
        return "boolean"
    if origin is Literal:
        return " \\| ".join(f'"{a}"' if isinstance(a, str) else str(a)
                            for a in typing.get_args(ann))
    if origin in (list, tuple):
        args = typing.get_args(ann)
        if args and (is_model(unwrap(args[0]))):
            return "list of tables"
        return f"list of {_type_name(args[0])}" if args else "list"
    if origin is dict:
        return "table of tables"
    if origin in (Union, types.UnionType):
        names = dict.fromkeys(_type_name(a) for a in typing.get_args(ann))
        return " or ".join(names)
    if is_model(ann):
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
    if isinstance(value, bool):
        return "`true`" if value else "`false`"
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
    ("`[run]`", RunModel,
     "Before a run, emuscl estimates its first step, the steps to `t_end`, its memory and "
     "its output, and refuses or warns beyond their limits; `max_steps` and `max_wall` stop "
     "it (see [Resource limits](limits.md)).\n\n"
     "`step_rule` picks the wave-speed bound of every step. `\"paper\"` (the default) is "
     "the paper's (5.10), dt <= CFL dr / (2 max(W_i+, W_(i+1)-)) with W the Lagrangian "
     "wave speeds (the mass flux through a wave, rho c for a sound wave) of the two node Riemann problems at a slab's ends: no wave from "
     "one end meets one from the other within the step. `\"godunov\"` is "
     "dt <= CFL dr / max(|W_i+|, |W_(i+1)-|): no wave crosses the whole slab, which keeps "
     "the time-averaged node values (5.1d,e) exact; it takes about half the paper's "
     "steps at equal `cfl` (godunov at `cfl` c is the paper's rule at 2c). (5.11) and (5.12) hold "
     "under both. Measured (docs/performance.md, \"Step rule\"): up to `cfl = 0.8` the "
     "Godunov rule is as accurate as the paper's; above it a velocity ripple of 1 % or more "
     "behind a gas shock does not shrink with N, and a deck with a gas layer is warned "
     "about; solids and water stay clean to 1.0.\n\n"
     "`limiter` picks the slope limiter. `\"paper\"` (the default) is van Leer's "
     "monotonicity algorithm (5.8) on u, P and (gas cells) V: the raw slope (5.2c) from the "
     "time-averaged node values, at most twice the difference to either neighbour. "
     "`\"adaptive\"` changes the bounds of a gas cell only: a cell whose raw velocity "
     "slope compresses it bounds its u slope by the differences themselves, one that "
     "expands bounds u, P and V by four times them. On Sod (Godunov rule at cfl 0.8) it "
     "lowers L1(rho) by 18-23 % at 1,000-2,800 cells (docs/theory.md, \"The adaptive "
     "limiter\"); solid and water cells keep the paper's limiter.\n\n"
     "`geometry` sets the symmetry. `\"planar\"` (the default) is the paper's slab geometry. "
     "In `\"cylindrical\"` and `\"spherical\"` symmetry x is the radius, the area is "
     "A(x) = x^n with n = 1 (cylindrical) or n = 2 (spherical), and the domain starts at "
     "x >= 0; a first layer starting at x = 0 has the centre there and needs "
     "`left = { type = \"wall\" }` (u = 0, zero area). The mass coordinate is the mass per "
     "unit area (planar), per radian and metre of length (cylindrical) or per steradian "
     "(spherical), dm = rho x^n dx, and in every geometry the deck's `r` is that mass over "
     "`ref_density`: r = m / rho_ref, in m^(n+1) (m, m^2, m^3). A layer given in `r` has cells "
     "of equal mass, its x following from x_(j+1)^(n+1) = x_j^(n+1) + (n+1) dm / rho (a "
     "first layer in `r` starts at the centre, r0 = 0); a layer given in `x` has cells of "
     "equal width in x. Solids run in every geometry, with radial and hoop stresses "
     "(docs/theory.md, \"Solids in cylindrical and spherical symmetry\"). Off planar "
     "emuscl refuses (exit 2) `gravity`, gaps between layers at t = 0, `cj_taylor_wave` (the planar Taylor wave, initiated at a free "
     "face; the cylindrical or spherical one is initiated at the centre and has no closed "
     "form: give it as a table) and tables in `r`. A `table` in `x` is read with x the "
     "radius: its cells keep the planar widths (equal int rho dx, as planar), their masses "
     "are the exact int rho x^n dx of the table's piecewise-linear rho, and they hold the "
     "mass averages of u, p and (gases) E in that mass, so a uniform table gives the "
     "uniform layer. The output's `geometry` attribute records "
     "it (docs/theory.md, \"Cylindrical and spherical symmetry\")."),
    ("`run.frames` as a table", FrameSpacingModel,
     "Written inline: `frames = { count = 40 }` writes t = 0 and 40 frames t_end/40 apart "
     "(41 in all); `frames = { every = 1e-6 }` writes t = 0, 1e-6, 2e-6, ... and t_end. "
     "A multiple of `every` within 1e-9 (relative) of t_end is t_end itself; at most "
     "10^6 spaced frames."),
    ("`[boundary]`", BoundaryModel, ""),
    ("`[boundary].left` / `[boundary].right`", BoundarySideModel,
     "Written inline: `left = { type = \"pressure\", value = 1e5 }`. Off planar a "
     "`transmissive` end is not non-reflecting (no geometric source; a diverging wave is "
     "not a simple wave): a diverging acoustic pulse of width w returns about 1.3 w/R of "
     "its amplitude from a spherical end at radius R, 0.5 w/R from a cylindrical one, "
     "whatever the mesh (docs/theory.md, section 7 \"Boundaries\"); put the end far out."),
    ("`[materials.NAME]` with `model = \"solid\"`", SolidMaterialModel, ""),
    ("`[materials.NAME]` with `model = \"water\"`", WaterMaterialModel, ""),
    ("`[materials.NAME]` with `model = \"gas\"`", GasMaterialModel, ""),
    ("`[materials.NAME]` with `model = \"mie_gruneisen\"`", MieGruneisenMaterialModel,
     "Strength and fracture as the paper's solid; the solid carries energy (e = E - u^2/2 "
     "includes the shear work). Refused: a Hugoniot denominator that vanishes below "
     f"mu = {mats.MG_MIN_MU_MAX:g}, a > gamma0, and p_v below the lowest cold pressure "
     "-rho0 c0^2 - 2Y/3."),
    ("`[materials.NAME]` with `base = \"...\"`", DerivedMaterialModel,
     "Starts from a built-in (`emuscl materials` lists them) and replaces the given fields; "
     "only fields of the base's model may be given. A deck material may take a built-in's "
     "name, and then replaces it in that deck."),
    ("`[[layers]]`", LayerModel,
     "Layers are listed left to right. A layer starts where the one before ends or, "
     "given in `x`, further right: the gap between them is an open vacuum at t = 0 that "
     "closes when the faces meet, as any vacuum does; the closed faces of two solids are "
     "then an unbonded contact (threshold 0: any tension opens them again). Overlapping "
     "layers are an error, and so is a gap before a layer given in `r` (a gap has no mass). "
     "Give exactly one of `x` and `r`, and exactly one of `state` and `profile`."),
    ("`layers.state`", StateModel,
     "Solid: `rho, u, p`, with the shear `tau = 3/4 (p - w(V))` within `|tau| <= Y/2` (a "
     "state up to 0.1 % of `Y/2` beyond is put on the yield line keeping `p`, with a "
     "warning). Water: `u, p` (rho from the Tait equation) or `rho, u`, or all three when "
     "rho and p agree with the Tait equation to 1e-6 relative in rho (p is kept). Gas: "
     "`rho, u, p`. Mie-Grueneisen solid: `rho, u, p`, below the Hugoniot limit; `tau = 0` "
     "unless `tau` is given (`p` is then hydrostatic), with `tau` `p` is the longitudinal "
     "stress `p_h + 4/3 tau` and `|tau| <= Y/2` is required; e follows from the EOS. Only "
     "this model takes `tau`."),
    ("`layers.profile` with `kind = \"uniform\"`", UniformProfileModel, ""),
    ("`layers.profile` with `kind = \"cj_taylor_wave\"`", CJTaylorProfileModel, ""),
    ("`layers.profile` with `kind = \"table\"`", TableProfileModel, ""),
    ("`[[probes]]`", ProbeModel, ""),
    ("`probes.at`", ProbeAtModel, "Either `{ layer = i, side = \"left\" | \"right\" }` or "
     "`{ x = ... }`. A layer end that touches another layer is an interface: "
     "`{ layer = 1, side = \"right\" }` with a window as layer 2 records the "
     "sample-window interface velocity a PDV measures through the window "
     "(`emuscl spall` then reports no spall strength: docs/plate_impact.md). An `x` in a "
     "gap between layers is an error."),
]


#: Decks whose one wrong value each illustrates a message of the Units section.
_UNIT_ERROR_EXAMPLES = (
    {"layers": [{"x": ["0 mm", "5 kg"]}]},
    {"layers": [{"state": {"u": "1.8 km"}}]},
    {"run": {"t_end": "5"}},
    {"run": {"cfl": "0.9 s"}},
    {"boundary": {"right": {"type": "velocity", "value": "1 GPa"}}},
    {"run": {"t_end": "fast"}},
)


def _units_section() -> list[str]:
    """The "Units" section: syntax, what is accepted, and messages made by the converter
    itself (:mod:`emuscl.deck.units`), so they cannot drift."""
    from ..errors import InputError
    from .units import convert_deck_units

    messages = []
    for raw in _UNIT_ERROR_EXAMPLES:
        try:
            convert_deck_units(raw, "deck.toml")
        except InputError as exc:
            messages.append(str(exc))
    return [
        "## Units", "",
        "A number of a field with a unit in the tables below may be written as a string: the "
        "number, then its unit, converted to the table's SI unit before the deck is read "
        "(with [pint](https://pint.readthedocs.io)). Plain numbers are SI, as always.", "",
        "```toml",
        "[run]",
        't_end = "8 us"',
        'frames = ["1 us", "2.5 us"]',
        "[materials.target]",
        'base = "steel"',
        'p_f = "-2.2 GPa"',
        "[[layers]]",
        'material = "steel"',
        'x = ["0 mm", "10 mm"]          # strings and numbers may mix: [0.0, "10 mm"]',
        "cells = 80",
        'state = { rho = "7.80001 g/cm^3", u = "1.8 km/s", p = "1 atm" }',
        "[[probes]]",
        'name = "mid"',
        'at = { x = "5 mm" }',
        "```", "",
        "- **Syntax**: a decimal number (`5`, `-2.2`, `1.5e3`, `inf`; an exponent of at most "
        "three digits), optional spaces, a "
        "unit: names with SI prefixes (`mm`, `um` or `µm`, `km/s`, `mm/us`, `GPa`, `MPa`, "
        "`kbar`, `Mbar`, `g/cm^3`, `g/cc`, `ns`, `us`), other units pint knows (`in`, `atm`, "
        "`psi`), joined by `*`, `/`, a space (a product) and integer powers `^2` or `**2` "
        "(at most two digits, not raised again; `kg m^-3`). No other number may stand in the "
        "unit.",
        "- **Exact**: the conversion is done in rational arithmetic and rounded once, so "
        "`\"1.8 km/s\"` is the float `1800.0` and `\"5 us\"` is `5e-06`, exactly as if "
        "written in SI (`examples/flyer_plate_units.toml` is `examples/flyer_plate_spall."
        "toml` number for number).",
        "- **Dimension**: the unit must measure what the field's unit does. "
        "`boundary.*.value` (m/s or Pa) takes the unit its `type` names (velocity or "
        "pressure).",
        "- **Fields without a unit** (`cfl`, `gamma`, `s1`, counts such as `cells`) take only "
        "dimensionless strings (`\"0.9\"`, `\"90 %\"`); a count must come out an integer. "
        "Text fields (`title`, `material`, file names) are never read as numbers.",
        "- **Not accepted**: offset units (`degC`, `degF`; no deck field is a temperature), "
        "expressions (`\"2 * 3 mm\"`), a unit without a number.",
        "- **Sweep and fit files** take units in the same places: a sweep's `values` and the "
        "ends of `linspace`/`logspace`, a fit's `bounds` (in the unit of the deck path "
        "they set), and the fit's `target.window` and `target.shift` (times).",
        "- **The run file** stores the deck text as written, units and all.", "",
        "A wrong value is an error (exit code 2) of one line naming the file and the field:",
        "",
        "```text",
        *messages,
        "```", "",
    ]


def deck_reference_markdown() -> str:
    """A Markdown reference of every deck key, generated from the models."""
    out = ["# Deck reference", "",
           "Generated from the deck models in `emuscl.deck` "
           "(`emuscl.deck.deck_reference_markdown()`); do not edit by hand.", "",
           "All quantities are SI. Unknown keys are errors. Files named in a deck are "
           "relative to the deck's directory.", "",
           "The deck and the CSV tables it names must be regular files (not a FIFO, a "
           "device or a directory) of UTF-8 text; a leading byte-order mark is ignored. In "
           "a table, blank lines and lines starting with `#` are skipped, the first other "
           "line is the header (column names: letters, digits and `_`), and the rest are "
           "rows of numbers; messages about a table name the line and column, never its "
           "text. Free text (`title`, `source`) may not hold control characters other than "
           "tab and newline, a file name none at all. A material's name (a key of "
           "`[materials]`) must be non-empty, without `,` and without control characters.",
           "", "Numbers may also be written with a unit, `\"5 mm\"` (see [Units](#units)).", ""]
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
    out.extend(_units_section())
    return "\n".join(out)
