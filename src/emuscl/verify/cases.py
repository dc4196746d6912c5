"""The problems of the verification suite: the Riemann case table, the Toro tests'
published star states, where the example decks are, and loading them.
"""

from __future__ import annotations

import os
import warnings
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..deck import load_deck, parse_deck
from ..errors import InputError

#: This file's depth below the source tree's root (src/emuscl/verify/cases.py).
_SOURCE_ROOT_DEPTH = 3


def examples_dir() -> Path:
    """The directory of the example decks: ``$EMUSCL_EXAMPLES``, the source tree's
    ``examples/`` next to ``src/``, or ``./examples``."""
    candidates = []
    if os.environ.get("EMUSCL_EXAMPLES"):
        candidates.append(Path(os.environ["EMUSCL_EXAMPLES"]))
    source_root = Path(__file__).resolve().parents[_SOURCE_ROOT_DEPTH]
    candidates += [source_root / "examples", Path.cwd() / "examples"]
    for candidate in candidates:
        if (candidate / "riemann_I.toml").is_file():
            return candidate
    raise InputError("emuscl verify: the example decks were not found (looked for "
                     "examples/riemann_I.toml in " + ", ".join(str(c) for c in candidates)
                     + "); run from the source tree or set EMUSCL_EXAMPLES")


@dataclass(frozen=True)
class RiemannCase:
    """A Riemann problem of the test set: a two-layer deck under ``examples/``."""

    key: str  # figure and anchor names
    deck: str  # relative to examples/
    label: str  # short name for tables
    materials: str  # e.g. "steel | water"
    structure: str  # the exact wave pattern in words
    quick: bool = False  # part of ``--quick``
    #: Published exact star state: (p*, u*, tolerance of p*, tolerance of u*, source).
    published: tuple | None = None
    #: The paper's figures of this problem: (order 2, order 1, 3x the cells); a paper
    #: problem gets all three figures in the full report.
    paper: tuple = ()
    note: str = ""  # what to look at in this problem (Markdown)
    #: The region study of :mod:`emuscl.verify.regions` ("near_vacuum", "shocks" or "").
    regions: str = ""


_TORO = "Toro (2009), Table 4.2"

#: The Riemann problems of the report, in report order.
RIEMANN_CASES: tuple[RiemannCase, ...] = (
    RiemannCase("riemann_I", "riemann_I.toml", "Paper (I)", "steel | steel",
                "elastic + plastic rarefaction, vacuum (spall), elastic shock",
                quick=True, paper=("Fig. 2", "Fig. 5a", "Fig. 6a")),
    RiemannCase("riemann_II", "riemann_II.toml", "Paper (II)", "steel | water",
                "elastic precursor + plastic shock, water shock", quick=True,
                paper=("Fig. 3", "Fig. 5b", "Fig. 6b")),
    RiemannCase("riemann_III", "riemann_III.toml", "Paper (III)", "steel | gas",
                "elastic shock, gas shock", quick=True,
                paper=("Fig. 4", "Fig. 5c", "Fig. 6c")),
    RiemannCase("toro_1", "verification/toro_1.toml", "Toro 1 (Sod)", "gas | gas",
                "rarefaction, contact, shock", quick=True,
                published=(0.30313, 0.92745, 5e-6, 5e-6, _TORO)),
    RiemannCase("toro_2", "verification/toro_2.toml", "Toro 2 (123)", "gas | gas",
                "two strong rarefactions, near-vacuum centre",
                published=(0.00189, 0.0, 5e-6, 5e-6, _TORO),
                note="The density at the centre is 0.0219, 2 % of the initial one; the "
                     "largest errors sit in the cells next to the contact there. Why the "
                     "order-2 L1(ρ) order drops on the finest meshes: see 'Where the error "
                     "sits' below.",
                regions="near_vacuum"),
    RiemannCase("toro_3", "verification/toro_3.toml", "Toro 3", "gas | gas",
                "rarefaction, contact, strong shock",
                published=(460.894, 19.5975, 5e-4, 5e-5, _TORO),
                note="A pressure ratio of 1e5. The contact is a node of the Lagrangian mesh "
                     "and stays sharp; the cells next to it carry the start-up (entropy) "
                     "error of the strong shock, reported as the density excursion below."),
    RiemannCase("toro_4", "verification/toro_4.toml", "Toro 4", "gas | gas",
                "strong shock, contact, rarefaction",
                published=(46.0950, -6.19633, 5e-5, 5e-6, _TORO),
                note="The mirror image of test 3 at a lower pressure level; the same "
                     "start-up error next to the contact."),
    RiemannCase("toro_5", "verification/toro_5.toml", "Toro 5", "gas | gas",
                "two colliding strong shocks, contact",
                published=(1691.64, 8.68975, 5e-3, 5e-6, _TORO),
                note="The right shock has a pressure ratio of 37: compare the order-2 "
                     "density behind it with the exact plateau (31.04 kg/m³) in the figure, "
                     "and the order-2 L1(ρ) orders on the finest meshes; 'Where the error "
                     "sits' below says why they drop.",
                regions="shocks"),
    RiemannCase("gas_vacuum", "verification/gas_vacuum.toml", "Gas vacuum", "gas | gas",
                "two rarefactions into a vacuum",
                note="The exact solution has a vacuum between x = 0.5 ∓ 0.258 t, with "
                     "rho = p = 0 at its borders; the vacuum checks test whether the scheme "
                     "keeps it open and its borders, in metres, converge to the exact "
                     "ones. The cells next to a gas-vacuum border are read as a uniform "
                     "part and a centred fan into the vacuum (the docs' theory page, "
                     "'Deviation: a gas border facing a vacuum')."),
    RiemannCase("water_water", "verification/water_water.toml", "Water shock tube",
                "water | water", "rarefaction, shock", quick=True),
    RiemannCase("rock_rock", "verification/rock_rock.toml", "Rock impact", "rock | rock",
                "elastic precursor + plastic shock on both sides", quick=True),
    RiemannCase("air_rock", "verification/air_rock.toml", "Air | rock", "air | rock",
                "rarefaction, plastic shock + elastic precursor"),
    RiemannCase("water_steel", "verification/water_steel.toml", "Water | steel",
                "water | steel", "rarefaction, elastic shock"),
)


def case_title(case: RiemannCase) -> str:
    if case.label.lower() == case.materials.lower():
        return case.label
    return f"{case.label}: {case.materials}"


def load_quietly(path) -> tuple:
    """load_deck with the InputWarnings collected instead of shown: (problem, notes)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        problem = load_deck(path)
    notes = [str(w.message) for w in caught if issubclass(w.category, Warning)]
    return problem, notes


_SOD_DECK = """
title = "Sod shock tube (t = 0.2), {left} | {right} ends"
[run]
t_end = 0.2
cfl = 0.9
[boundary]
left = {{ type = "{left}" }}
right = {{ type = "{right}" }}
[[layers]]
material = "air"
x = [0.0, 0.5]
cells = 100
state = {{ rho = 1.0, u = 0.0, p = 1.0 }}
[[layers]]
material = "air"
x = [0.5, 1.0]
cells = 100
state = {{ rho = 0.125, u = 0.0, p = 0.1 }}
"""


def sod_problem(left: str, right: str):
    """Sod's shock tube with the boundary types ``left`` and ``right``."""
    return parse_deck(_SOD_DECK.format(left=left, right=right), "sod (emuscl.verify)", Path.cwd())


def with_frames(problem, n: int):
    """The problem with n evenly spaced extra frames (for x-t diagrams)."""
    extra = np.linspace(0.0, problem.t_end, n + 2)[1:-1]
    frames = set(problem.frames) | {float(t) for t in extra}
    return replace(problem, frames=tuple(sorted(frames)))
