"""The typed Problem: everything a run needs, resolved and validated (SI units).

:func:`emuscl.deck.parse_deck` builds a :class:`Problem` from a TOML deck; the setup
(:class:`emuscl.simulation.Setup`), the exact Riemann solution and the views read it.
Every record is a frozen dataclass; every choice among a fixed set is an enum.

A layer starts either from a :class:`UniformState` (``state``) or from a profile
(``profile``): the planar CJ Taylor wave (:class:`CJTaylorWave`, Section 6.3) or a
tabulated profile (:class:`TableProfile`).

Coordinates. A layer gives its extent either in ``x`` (m, at t = 0) or in the mass
coordinate ``r = (1/rho_ref) int rho dx`` (m). Both coordinates are absolute: at the left
end of the first layer, ``x`` is that layer's ``x0`` (or 0 when it is given in ``r``) and
``r`` is its ``r0`` (or 0 when it is given in ``x``). :func:`layer_x_extents` applies this
convention.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from enum import StrEnum
from typing import Any, ClassVar, Union

import numpy as np

from . import materials as mats
from .errors import InputError

__all__ = [
    "Bond",
    "BoundaryKind",
    "BoundarySpec",
    "CJTaylorWave",
    "Coordinate",
    "LayerProfile",
    "LayerSpec",
    "PRESCRIBED",
    "ProbeSide",
    "ProbeSpec",
    "Problem",
    "ProfileKind",
    "TableProfile",
    "UniformState",
    "is_riemann_deck",
    "layer_row",
    "layer_x_extents",
    "riemann_layers",
    "walk_extents",
]


class BoundaryKind(StrEnum):
    """The condition at one end of the domain (DESIGN.md, Section 5)."""

    VACUUM = "vacuum"
    WALL = "wall"
    TRANSMISSIVE = "transmissive"
    VELOCITY = "velocity"
    PRESSURE = "pressure"


#: ``[run] step_rule`` values, in the order of their kernel codes
#: (:data:`emuscl.scheme.timestep.STEP_RULES`).
STEP_RULE_NAMES = ("paper", "godunov")
#: ``[run] limiter`` values (:data:`emuscl.scheme.limiter.LIMITERS`).
LIMITER_NAMES = ("paper", "adaptive")
#: The largest cfl of the Godunov step rule without a warning on a deck with a gas: above
#: it a velocity ripple behind a gas shock (> 1 % on Sod at 0.9, 3-4 % at 1.0) does not
#: shrink with N (docs/performance.md, "Step rule"). Solids and water stay clean to 1.0.
GODUNOV_GAS_CFL = 0.8

#: The boundary kinds that take a prescribed value or table.
PRESCRIBED = (BoundaryKind.VELOCITY, BoundaryKind.PRESSURE)


class ProfileKind(StrEnum):
    """How a layer's initial state is given."""

    UNIFORM = "uniform"
    CJ_TAYLOR_WAVE = "cj_taylor_wave"
    TABLE = "table"


class Coordinate(StrEnum):
    """The coordinate a layer's extent (and a table's first column) is given in."""

    X = "x"
    R = "r"


class Bond(StrEnum):
    """How a layer holds to the layer before it (its ``bond`` key)."""

    BONDED = "bonded"  # the interface carries tension down to the node's threshold (2.11)
    UNBONDED = "unbonded"  # a contact: no tension, opens and closes as a crack has


class ProbeSide(StrEnum):
    """The end of a layer a probe sits at."""

    LEFT = "left"
    RIGHT = "right"


@dataclass(frozen=True, eq=False)
class BoundarySpec:
    """A resolved boundary.

    ``value`` is a constant (m/s or Pa) and ``table`` an ``(n, 2)`` array of (t, value)
    rows; at most one is set, and only for the :data:`PRESCRIBED` kinds.
    """

    kind: BoundaryKind
    value: float | None = None
    table: np.ndarray | None = None


@dataclass(frozen=True)
class UniformState:
    """A uniform state: density (kg/m^3), velocity (m/s), pressure (Pa); ``tau`` (Pa) the
    shear of a Mie-Grueneisen state given with a ``tau`` key (None: tau = 0, p is then
    hydrostatic; :func:`emuscl.states.resolve_state`)."""

    kind: ClassVar[ProfileKind] = ProfileKind.UNIFORM

    rho: float
    u: float
    p: float
    tau: float | None = None
    #: Hydrostatic equilibrium under the problem's gravity (``p`` is then the pressure at
    #: the layer's top face; ``p_surface`` the deck's value of it, None: the layer above
    #: sets it): :func:`emuscl.hydrostatic.hydrostatic_pressures`.
    hydrostatic: bool = False
    p_surface: float | None = None

    def as_dict(self) -> dict[str, float]:
        """``{"rho", "u", "p"}`` (and ``"tau"`` when given), the state argument of
        :func:`emuscl.riemann.solution.solve`."""
        state = {"rho": self.rho, "u": self.u, "p": self.p}
        if self.tau is not None:
            state["tau"] = self.tau
        return state


@dataclass(frozen=True)
class CJTaylorWave:
    """Detonation products behind a CJ front (Section 6.3, :func:`emuscl.profiles.cj_taylor_wave`):
    unreacted density ``rho0`` (kg/m^3), detonation speed ``D`` (m/s), the gas's ``gamma``."""

    kind: ClassVar[ProfileKind] = ProfileKind.CJ_TAYLOR_WAVE

    rho0: float
    D: float
    gamma: float


@dataclass(frozen=True, eq=False)
class TableProfile:
    """A tabulated profile: node ``coords`` in ``coord`` (m) and ``rho, u, p`` per node
    (water rows resolved on the Tait curve (2.7)); ``file`` is the absolute CSV path."""

    kind: ClassVar[ProfileKind] = ProfileKind.TABLE

    file: str
    coord: Coordinate
    coords: np.ndarray
    rho: np.ndarray
    u: np.ndarray
    p: np.ndarray

    def columns(self) -> dict[str, np.ndarray]:
        """The columns :func:`emuscl.profiles.table_profile` reads, by name."""
        return {self.coord: self.coords, "rho": self.rho, "u": self.u, "p": self.p}


#: The non-uniform initial profiles of a layer.
LayerProfile = Union[CJTaylorWave, TableProfile]


@dataclass(frozen=True, eq=False)
class LayerSpec:
    """A resolved layer: exactly one of ``x`` and ``r`` (its extent) and exactly one of
    ``state`` and ``profile`` (a deck's ``profile = {kind = "uniform"}`` is a state).
    ``gap_before`` (m, >= 0) is the width of the vacuum between the layer before and this
    one at t = 0 (0: they touch; only layers given in ``x`` leave a gap); ``bond``: how it
    holds to the layer before it (unbonded only between two solids)."""

    material: str
    x: tuple[float, float] | None
    r: tuple[float, float] | None
    cells: int
    grading: float = 1.0
    state: UniformState | None = None
    profile: LayerProfile | None = None
    bond: Bond = Bond.BONDED
    gap_before: float = 0.0


@dataclass(frozen=True)
class ProbeSpec:
    """A probe at ``layer``'s ``side`` end, or at the material point initially at ``x``."""

    name: str
    layer: int | None = None
    side: ProbeSide | None = None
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
    max_steps: int | None = None  # the deck's run.max_steps (emuscl.budget.Limits)
    max_wall: float | None = None  # the deck's run.max_wall, s
    gravity: float = 0.0  # the deck's run.gravity, m/s^2 along x
    step_rule: str = "paper"  # the deck's run.step_rule: a key of STEP_RULE_NAMES
    limiter: str = "paper"  # the deck's run.limiter: one of LIMITER_NAMES
    geometry: str = "planar"  # the deck's run.geometry: a key of GEOMETRY_EXPONENTS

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

    def step_rule_warning(self) -> str | None:
        """The one-line warning for the Godunov step rule above GODUNOV_GAS_CFL on a deck
        with a gas layer, else None."""
        if self.step_rule != "godunov" or not self.cfl > GODUNOV_GAS_CFL:
            return None
        if all(mats.phase_code(self.material_of(k)) != mats.GAS for k in range(len(self.layers))):
            return None
        return (f"{self.deck_path or 'deck'}: run.cfl: {self.cfl:g} with step_rule = "
                f"\"godunov\" above {GODUNOV_GAS_CFL:g} leaves a velocity ripple of 1 % or "
                "more behind gas shocks that does not shrink with N (docs/performance.md)")

    def with_run(self, order: int | None = None, cfl: float | None = None,
                 step_rule: str | None = None, limiter: str | None = None) -> "Problem":
        """A copy with the order, CFL number, step rule and/or limiter replaced
        (``--order``, ``--cfl``, ``--step-rule``, ``--limiter``)."""
        changes: dict[str, Any] = {}
        if limiter is not None:
            if limiter not in LIMITER_NAMES:
                raise InputError(f"{self.deck_path or 'deck'}: run.limiter: must be one of "
                                 f"{', '.join(LIMITER_NAMES)} (got {limiter!r})")
            changes["limiter"] = limiter
        if step_rule is not None:
            if step_rule not in STEP_RULE_NAMES:
                raise InputError(f"{self.deck_path or 'deck'}: run.step_rule: must be one of "
                                 f"{', '.join(STEP_RULE_NAMES)} (got {step_rule!r})")
            changes["step_rule"] = step_rule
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
# Layer geometry and Riemann decks
# --------------------------------------------------------------------------------------


def layer_row(layer: LayerSpec) -> tuple[Coordinate, float, float, float | None]:
    """(coordinate, start, end, uniform density or None) of a layer's extent."""
    coord, (a, b) = (Coordinate.X, layer.x) if layer.x is not None else (Coordinate.R, layer.r)
    rho = layer.state.rho if layer.state is not None else None
    return coord, a, b, rho


def thickness_in_other(coord, a, b, rho: float, rho_ref: float, start: float,
                       exponent: int = 0) -> float:
    """Where a uniform layer spanning [a, b] in ``coord`` ends in the other coordinate,
    starting at ``start`` there. With the area exponent n (``GEOMETRY_EXPONENTS``) the
    mass per unit area, radian and metre, or steradian is dm = rho x^n dx and r = m/rho_ref:
    r1 - r0 = (rho/rho_ref) (x1^(n+1) - x0^(n+1))/(n+1)."""
    if exponent == 0:
        return start + (b - a) * (rho / rho_ref if coord == Coordinate.X else rho_ref / rho)
    k = exponent + 1.0
    if coord == Coordinate.X:
        return start + rho / rho_ref * (b ** k - a ** k) / k
    return (start ** k + k * (b - a) * rho_ref / rho) ** (1.0 / k)


#: ``[run] geometry`` names and their area exponents n (A(x) = x^n).
GEOMETRY_EXPONENTS = {"planar": 0, "cylindrical": 1, "spherical": 2}


def walk_extents(rows, rho_ref: float,
                 exponent: int = 0) -> list[tuple[tuple[float, float] | None, float | None]]:
    """Per layer row of :func:`layer_row`: (x extent or None, where the layer before ends
    in the row's own coordinate, or None when unknown); ``exponent`` the geometry's area
    exponent (:func:`thickness_in_other`)."""
    x_cur: float | None = None
    r_cur: float | None = None
    out = []
    for i, (coord, a, b, rho) in enumerate(rows):
        if i == 0:
            x_cur, r_cur = (a, 0.0) if coord == Coordinate.X else (0.0, a)
        own_cur = x_cur if coord == Coordinate.X else r_cur
        other_start = r_cur if coord == Coordinate.X else x_cur
        if rho is not None and other_start is not None:
            other_end = thickness_in_other(coord, a, b, rho, rho_ref, other_start, exponent)
        else:
            other_end = None
        if coord == Coordinate.X:
            ext = (a, b)
            x_cur, r_cur = b, other_end
        else:
            ext = (other_start, other_end) if other_end is not None else None
            x_cur, r_cur = other_end, b
        out.append((ext, own_cur))
    return out


def layer_x_extents(problem: Problem) -> list[tuple[float, float] | None]:
    """Each layer's extent in x at t = 0 where it is known from the deck alone.

    Layers given in ``x`` are returned as given; layers given in ``r`` with a uniform
    state are converted (thickness ``(r1 - r0) rho_ref / rho``), starting from the end of
    the layer before (or from x = 0 for the first layer). ``None`` where it is not known
    (profiles in ``r``, or after such a layer).
    """
    rows = [layer_row(layer) for layer in problem.layers]
    exponent = GEOMETRY_EXPONENTS[problem.geometry]
    return [ext for ext, _ in walk_extents(rows, problem.ref_density, exponent)]


def is_riemann_deck(problem: Problem) -> bool:
    """True for a deck of exactly two touching layers with uniform states."""
    return (len(problem.layers) == 2 and all(lay.state is not None for lay in problem.layers)
            and problem.layers[1].gap_before == 0.0)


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
                             f"(this layer has a '{layer.profile.kind}' profile)")
    if problem.layers[1].gap_before > 0.0:
        raise InputError(f"{src}: layers[1].x: a Riemann deck's layers must touch (this "
                         f"one leaves a gap of {problem.layers[1].gap_before:g} m)")
    left, right = problem.layers
    return (
        (problem.materials[left.material], left.state.as_dict()),
        (problem.materials[right.material], right.state.as_dict()),
    )
