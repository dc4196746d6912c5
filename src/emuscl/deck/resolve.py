"""Reading a deck: TOML text -> validated models (:mod:`emuscl.deck.models`) -> the frozen
:class:`~emuscl.problem.Problem`.

The second stage gives the models meaning: it resolves materials (built-ins, ``base =``
overrides, explicit ``model =`` tables), checks that consecutive layers touch or, given
in ``x``, leave a gap (an open vacuum at t = 0; an overlap is an error; a layer whose
thickness in the other coordinate is unknown at deck time, a profile, is checked in its
own coordinate only), resolves each layer's state by phase
(:func:`emuscl.states.resolve_state`: water density from the Tait curve, solid shear
within the yield surface) and reads the CSV tables the deck names.
"""

from __future__ import annotations

import json
import math
import warnings
from dataclasses import replace
from pathlib import Path

from pydantic import ValidationError

from .. import materials as mats
from ..errors import InputError, InputWarning
from ..files import UnreadableFile, read_text
from ..problem import (
    PRESCRIBED, Bond, BoundaryKind, BoundarySpec, CJTaylorWave, Coordinate, LayerSpec, ProbeSide,
    GEOMETRY_EXPONENTS, ProbeSpec, Problem, UniformState, layer_row, walk_extents,
)
from .messages import (
    deck_state, fail, fmt, load_toml, not_a_deck, suggest, unknown_material_hint,
    validation_message, validation_messages,
)
from .models import (
    BoundarySideModel, CJTaylorProfileModel, DeckModel, DerivedMaterialModel,
    FrameSpacingModel, RunModel, UniformProfileModel, control_character,
)
from .geometry import check_geometry
from .overrides import apply_override, plain
from .tables import check_increasing, read_csv, resolve_table_profile
from .units import convert_deck_units

__all__ = ["deck_errors", "load_deck", "parse_deck"]


def load_deck(path: str | Path, overrides: dict | None = None) -> Problem:
    """Read, validate and resolve the deck at ``path`` (see :func:`parse_deck`)."""
    source = str(path)
    path = Path(path)
    try:
        text = read_text(path)
    except UnreadableFile as exc:
        raise InputError(f"{source}: {exc}") from None
    return parse_deck(text, source, path.resolve().parent, overrides)


def parse_deck(
    text: str, source_name: str, base_dir: Path | str, overrides: dict | None = None
) -> Problem:
    """Validate and resolve deck ``text``; files it names are relative to ``base_dir``.

    ``overrides`` maps deck paths (``"layers[1].x[1]"``, ``"materials.steel.Y"``,
    ``"run.cfl"``; list indices 0-based) to values applied to the TOML data before
    validation; the key ``"refine"`` multiplies every layer's cell count. A path that
    does not exist in the deck is an :class:`InputError`. Numbers written with a unit
    (``"5 mm"``) are converted to SI first (:mod:`emuscl.deck.units`).
    """
    src = source_name
    base_dir = Path(base_dir)
    raw = load_toml(text, src)
    other = not_a_deck(raw, src)
    if other is not None:
        raise other

    overrides = dict(overrides or {})
    refine = overrides.pop("refine", 1)
    applied = []
    for key, value in overrides.items():
        value = plain(value)
        apply_override(raw, str(key), value, src)
        applied.append((str(key), value))
    convert_deck_units(raw, src)

    try:
        deck = DeckModel.model_validate(raw)
    except ValidationError as exc:
        raise InputError(validation_message(src, exc)) from None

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


def deck_errors(path: str | Path) -> list[str]:
    """Every error of the deck at ``path``, one line each (``emuscl deck --check --all``):
    all the shape errors of its keys (:func:`validation_messages`), else the first error of
    its meaning; ``[]`` for a valid deck."""
    source = str(path)
    try:
        text = read_text(Path(path))
        raw = load_toml(text, source)
        other = not_a_deck(raw, source)
        if other is not None:
            raise other
        try:
            DeckModel.model_validate(raw)
        except ValidationError as exc:
            return validation_messages(source, exc)
        load_deck(path)
    except UnreadableFile as exc:
        return [f"{source}: {exc}"]
    except InputError as exc:
        return [str(exc)]
    return []


def _resolve_materials(deck: DeckModel, src: str) -> dict[str, mats.Material]:
    """The deck's ``[materials]`` as validated records, by name."""
    resolved: dict[str, mats.Material] = {}
    for name, entry in deck.materials.items():
        where = f"materials.{name}"
        if not name or mats.MATERIAL_SEPARATOR in name or control_character(name):
            raise fail(src, f"materials.{json.dumps(name)}", "a material name must be "
                       f"non-empty, without '{mats.MATERIAL_SEPARATOR}' (it separates the "
                       "layers' material names in the output file) and without control "
                       "characters")
        if isinstance(entry, DerivedMaterialModel):
            if entry.base not in mats.LIBRARY:
                raise fail(src, f"{where}.base",
                           f"unknown built-in material '{entry.base}'"
                           f"{suggest(entry.base, mats.LIBRARY)} (built-ins: "
                           f"{', '.join(mats.LIBRARY)})")
            base = mats.LIBRARY[entry.base]
            allowed = mats.settable_fields(base.model)
            changes = {}
            for key in sorted(entry.model_fields_set - {"base"}):
                if key not in allowed:
                    raise fail(src, where,
                               f"'{key}' is not a field of a {base.model} (base "
                               f"'{entry.base}'){suggest(key, allowed)}")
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
            raise fail(src, path, message) from None
        resolved[name] = record
    return resolved


def _material_for(name: str, deck_materials: dict, src: str, where: str) -> mats.Material:
    """The record a layer's ``material = name`` means: the deck's, else the built-in."""
    if name in deck_materials:
        return deck_materials[name]
    if name in mats.LIBRARY:
        return mats.LIBRARY[name]
    known = list(deck_materials) + [n for n in mats.LIBRARY if n not in deck_materials]
    raise fail(src, where, f"unknown material '{name}'{suggest(name, known)} "
               f"(known: {', '.join(known)}); {unknown_material_hint(name)}")


def _resolve_boundary(side: BoundarySideModel, name: str, src: str,
                      base_dir: Path) -> BoundarySpec:
    """The boundary at end ``name`` (``left`` or ``right``)."""
    where = f"boundary.{name}"
    kind = BoundaryKind(side.type)
    if kind in PRESCRIBED:
        if side.value is None and side.table is None:
            raise fail(src, where, f"type '{side.type}' needs value = ... or "
                       "table = \"file.csv\"")
        if side.value is not None and side.table is not None:
            raise fail(src, where, "give value or table, not both")
        if side.table is None:
            return BoundarySpec(kind, value=float(side.value))
        path, header, data = read_csv(side.table, base_dir, src, f"{where}.table")
        if header != ["t", "value"]:
            missing = [c for c in ("t", "value") if c not in header]
            what = (f"missing column{'s' if len(missing) > 1 else ''} "
                    f"{', '.join(repr(c) for c in missing)}" if missing else
                    "columns must be exactly t, value")
            raise fail(src, f"{where}.table", f"'{side.table}': {what} (header: "
                       f"{', '.join(header)})")
        check_increasing(data[:, 0], side.table, "t", src, f"{where}.table")
        return BoundarySpec(kind, table=data)
    for key in ("value", "table"):
        if getattr(side, key) is not None:
            raise fail(src, f"{where}.{key}", f"not used by type '{side.type}' (only "
                       "velocity and pressure take a value or table)")
    return BoundarySpec(kind)


def _check_unbonded(i: int, name: str, material: mats.Material, before: list[LayerSpec],
                    used: dict[str, mats.Material], src: str) -> None:
    """InputError unless layer ``i`` (``bond = "unbonded"``) and the layer before it are
    both solids: an interface touching water or gas already carries no more than the
    water's cavitation threshold (2.11)."""
    where = f"layers[{i}].bond"
    if i == 0:
        raise fail(src, where, "'unbonded' is the interface with the layer before; "
                   "layers[0] has none (its left end is the boundary)")
    prev = before[-1].material
    for label, layer_name, record in (("this layer", name, material),
                                      (f"layers[{i - 1}]", prev, used[prev])):
        if mats.phase_code(record) != mats.SOLID:
            raise fail(src, where, f"'unbonded' needs two solids, but {label} is "
                       f"'{layer_name}', a {record.model}: an interface touching water or "
                       "gas carries no more than the water's cavitation threshold anyway "
                       "(remove bond)")


def _check_contiguity(rows, rho_ref, src, exponent=0):
    """InputError unless each layer touches the one before or, given in ``x``, leaves a gap
    after it (an open vacuum at t = 0); an overlap is an error. Returns the x extents (or
    None) and each layer's gap before it (m)."""
    walked = walk_extents(rows, rho_ref, exponent)
    gaps = [0.0] * len(rows)
    for i in range(1, len(rows)):
        coord, a, b, _ = rows[i]
        cur = walked[i][1]
        if cur is None:
            continue
        scale = max(abs(a), abs(cur), abs(b - a), abs(rows[i - 1][2] - rows[i - 1][1]))
        if abs(a - cur) <= 1e-9 * scale:
            continue
        gap = a - cur
        if gap > 0 and coord == Coordinate.X:
            gaps[i] = gap
            continue
        kind = "a gap" if gap > 0 else "an overlap"
        rule = ("a gap has no mass: give the layer after it in x" if gap > 0 else
                "layers may leave a gap between them but not overlap")
        raise fail(src, f"layers[{i}].{coord}",
                   f"layers[{i}] starts at {coord} = {fmt(a)} m but layers[{i - 1}] ends at "
                   f"{coord} = {fmt(cur)} m ({kind} of {fmt(abs(gap))} m); {rule}")
    return [ext for ext, _ in walked], gaps


def _uniform_state(lay):
    """The layer's uniform state model (``state``, or a uniform profile), else None."""
    if lay.state is not None:
        return lay.state, "state"
    if isinstance(lay.profile, UniformProfileModel):
        return lay.profile, "profile"
    return None, ""


def _hydrostatic_top_pressures(deck: DeckModel, src: str) -> list:
    """The pressure at the top face of each hydrostatic layer (None for the others), for
    resolving its state: its ``p_surface``, else the nearest such pressure above it (the
    Setup adds the weight of the layers between, :func:`emuscl.simulation.
    hydrostatic_pressures`). Checks the hydrostatic keys."""
    g = float(deck.run.gravity)
    n = len(deck.layers)
    tops: list = [None] * n
    carry = None
    order = range(n) if g > 0.0 else range(n - 1, -1, -1)  # from the top down
    for i in order:
        state, key = _uniform_state(deck.layers[i])
        where = f"layers[{i}].{key}"
        if state is None:
            carry = None
            continue
        if not state.hydrostatic:
            if state.p_surface is not None:
                raise fail(src, f"{where}.p_surface", "only with hydrostatic = true (the "
                           "pressure at a hydrostatic layer's top face)")
            carry = state.p
            continue
        if g == 0.0:
            raise fail(src, f"{where}.hydrostatic", "needs run.gravity (m/s^2, nonzero)")
        if state.p is not None:
            raise fail(src, f"{where}.p", "give p_surface (the pressure at the layer's top "
                       "face) with hydrostatic = true, not p")
        top = state.p_surface if state.p_surface is not None else carry
        if top is None:
            side = "left" if g > 0.0 else "right"
            raise fail(src, f"{where}.p_surface", f"required: no uniform layer above this "
                       f"one (on its {side}, against run.gravity) sets its top pressure")
        tops[i] = float(top)
        carry = tops[i]
    return tops


#: The most frames ``{ every = DT }`` or ``{ count = N }`` may ask for (docs/limits.md).
MAX_SPACED_FRAMES = 1_000_000
#: ``k DT`` this close to t_end (relative) is t_end itself, written anyway.
FRAME_END_TOLERANCE = 1e-9


def _frame_times(run: RunModel, src: str) -> tuple[float, ...]:
    """The deck's output times in (0, t_end), sorted: the list, or the evenly spaced
    times of ``{ every = DT }`` (DT, 2 DT, ... below t_end) or ``{ count = N }``
    (k t_end / N, k = 1..N-1; t_end is always written)."""
    spec = run.frames
    if isinstance(spec, FrameSpacingModel):
        if spec.count is not None:
            n, step, key = spec.count, run.t_end / spec.count, "count"
        else:
            n, step, key = math.ceil(run.t_end / spec.every), spec.every, "every"
        if n > MAX_SPACED_FRAMES:
            raise fail(src, f"run.frames.{key}", f"asks for {n:,} frames; at most "
                       f"{MAX_SPACED_FRAMES:,} (give a larger every or a smaller count)")
        times = (k * step for k in range(1, n))
        limit = run.t_end * (1.0 - FRAME_END_TOLERANCE)
        return tuple(t for t in times if t < limit)
    frames = []
    for i, t in enumerate(spec):
        if not (0.0 < t < run.t_end):
            raise fail(src, f"run.frames[{i}]", f"must lie in (0, t_end = {fmt(run.t_end)}) "
                       f"s (got {fmt(t)}); t = 0 and t_end are always written")
        frames.append(float(t))
    return tuple(sorted(set(frames)))


def _resolve(deck: DeckModel, src: str, base_dir: Path, deck_text: str) -> Problem:
    """Stage 2: the Problem of a validated deck (module docstring)."""
    run = deck.run
    frames = _frame_times(run, src)

    left = _resolve_boundary(deck.boundary.left, "left", src, base_dir)
    right = _resolve_boundary(deck.boundary.right, "right", src, base_dir)

    deck_materials = _resolve_materials(deck, src)
    messages: list[str] = []  # warnings, issued only once the whole deck is valid
    used: dict[str, mats.Material] = dict(deck_materials)
    layers: list[LayerSpec] = []
    top_pressures = _hydrostatic_top_pressures(deck, src)
    for i, lay in enumerate(deck.layers):
        where = f"layers[{i}]"
        material = _material_for(lay.material, deck_materials, src, f"{where}.material")
        used.setdefault(lay.material, material)
        if (lay.x is None) == (lay.r is None):
            raise fail(src, where, "give exactly one of x = [x0, x1] or r = [r0, r1]"
                       + (" (both given)" if lay.x is not None else ""))
        coord = Coordinate.X if lay.x is not None else Coordinate.R
        a, b = (lay.x if lay.x is not None else lay.r)
        if not b > a:
            raise fail(src, f"{where}.{coord}", f"must have {coord}0 < {coord}1 (got "
                       f"[{fmt(a)}, {fmt(b)}])")
        if (lay.state is None) == (lay.profile is None):
            raise fail(src, where, "give exactly one of state = {...} or profile = {...}"
                       + (" (both given)" if lay.state is not None else ""))
        state = profile = None
        uniform = lay.state if lay.state is not None else (
            lay.profile if isinstance(lay.profile, UniformProfileModel) else None)
        if uniform is not None:
            swhere = f"{where}.state" if lay.state is not None else f"{where}.profile"
            p = top_pressures[i] if uniform.hydrostatic else uniform.p
            resolved = deck_state(material, uniform.rho, uniform.u, p, src, swhere,
                                  tau=uniform.tau)
            if resolved.note:
                messages.append(f"{src}: {swhere}: {resolved.note}")
            state = UniformState(resolved.rho, resolved.u, resolved.p,
                                 resolved.tau if uniform.tau is not None else None,
                                 hydrostatic=uniform.hydrostatic, p_surface=uniform.p_surface)
        elif isinstance(lay.profile, CJTaylorProfileModel):
            if material.model != "gas":
                raise fail(src, f"{where}.profile", f"a cj_taylor_wave profile needs a gas "
                           f"material ('{lay.material}' is a {material.model})")
            profile = CJTaylorWave(rho0=lay.profile.rho0, D=lay.profile.D,
                                   gamma=material.gamma)
        else:
            profile = resolve_table_profile(lay.profile, material, coord, (a, b), src,
                                            f"{where}.profile", base_dir, messages)
        bond = Bond(lay.bond)
        if bond == Bond.UNBONDED:
            _check_unbonded(i, lay.material, material, layers, used, src)
        layers.append(LayerSpec(
            material=lay.material,
            x=(float(a), float(b)) if coord == Coordinate.X else None,
            r=(float(a), float(b)) if coord == Coordinate.R else None,
            cells=lay.cells,
            grading=lay.grading,
            state=state,
            profile=profile,
            bond=bond,
        ))

    exponent = GEOMETRY_EXPONENTS[str(run.geometry)]
    extents, gaps = _check_contiguity([layer_row(layer) for layer in layers],
                                      run.ref_density, src, exponent)
    check_geometry(str(run.geometry), layers, extents, gaps, left, used, float(run.gravity),
                   src)
    layers = [replace(layer, gap_before=gap) if gap > 0 else layer
              for layer, gap in zip(layers, gaps)]

    probes = []
    seen = set()
    for i, pr in enumerate(deck.probes):
        where = f"probes[{i}]"
        if pr.name in seen:
            raise fail(src, f"{where}.name", f"probe name '{pr.name}' is used twice")
        seen.add(pr.name)
        at = pr.at
        if at.x is not None:
            if at.layer is not None or at.side is not None:
                raise fail(src, f"{where}.at", "give either {layer, side} or {x}, not both")
            if all(ext is not None for ext in extents):
                lo, hi = extents[0][0], extents[-1][1]
                if not (lo <= at.x <= hi):
                    raise fail(src, f"{where}.at.x", f"x = {fmt(at.x)} m lies outside the "
                               f"layers ({fmt(lo)} .. {fmt(hi)} m)")
                for k in range(1, len(extents)):
                    if extents[k - 1][1] < at.x < extents[k][0]:
                        raise fail(src, f"{where}.at.x", f"x = {fmt(at.x)} m lies in the "
                                   f"gap between layers[{k - 1}] and layers[{k}] (no "
                                   "material there)")
            probes.append(ProbeSpec(pr.name, x=float(at.x)))
        else:
            if at.layer is None or at.side is None:
                raise fail(src, f"{where}.at", "give {layer = i, side = \"left\"|\"right\"} "
                           "or {x = ...}")
            if at.layer >= len(layers):
                raise fail(src, f"{where}.at.layer", f"no layer {at.layer} (the deck has "
                           f"{len(layers)} layers, indices 0..{len(layers) - 1})")
            probes.append(ProbeSpec(pr.name, layer=at.layer, side=ProbeSide(at.side)))

    for message in messages:
        warnings.warn(message, InputWarning, stacklevel=4)
    return Problem(
        title=deck.title or Path(src).stem,
        t_end=float(run.t_end),
        cfl=float(run.cfl),
        order=int(run.order),
        step_rule=str(run.step_rule),
        limiter=str(run.limiter),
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
        max_steps=run.max_steps,
        max_wall=run.max_wall,
        gravity=float(run.gravity),
        geometry=str(run.geometry),
    )
